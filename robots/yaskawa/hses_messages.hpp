// The typed HSES robot-control messages (reference: shared/reference/hses.md §3) and their
// conversion to and from frames, in both directions so that a client and a controller emulator
// share one codec:
//
//   client:      to_request(message) → encode() … decode_reply() → parse_reply(message, reply)
//   controller:  decode_request() → check_request() → parse_request<T>() … to_reply() → encode()
//
// Moves (0x8A, 0x8B) are in hses_move.hpp, the plural commands (0x300-0x307) in hses_plural.hpp.
// to_request() checks the message against the same rules as parse_request(), so what a client
// sends a controller accepts. Write and command replies carry no data: a controller answers them
// with reply_to(request.header), and parse_reply() returns a Status for them.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "hses_datagram.hpp"
#include "hses_position.hpp"

namespace seamtrack::yaskawa {

// ---- 0x72 status ----

// Data1 and Data2 (instance 1, attribute 0, Get_Attribute_All).
struct StatusRead {};

// The status bits of hses.md §3.1. Bits the tables leave undefined are dropped when decoding and
// written 0.
struct RobotStatus {
  // Data1
  bool step = false;            // bit 0
  bool one_cycle = false;       // bit 1
  bool continuous = false;      // bit 2: automatic and continuous
  bool running = false;         // bit 3
  bool safe_operation = false;  // bit 4: in-guard safe operation (speed-limited)
  bool teach = false;           // bit 5
  bool play = false;            // bit 6
  bool remote = false;          // bit 7: command remote
  // Data2
  bool hold_pendant = false;   // bit 1
  bool hold_external = false;  // bit 2
  bool hold_command = false;   // bit 3
  bool alarm = false;          // bit 4
  bool error = false;          // bit 5
  bool servo_on = false;       // bit 6

  [[nodiscard]] bool held() const { return hold_pendant || hold_external || hold_command; }
  bool operator==(const RobotStatus&) const = default;
};

// ---- 0x70 active alarm, 0x71 alarm history ----

// An active alarm: index 1-4, latest first (attribute 0: every field).
struct AlarmRead {
  std::uint16_t index = 1;
};

// Alarm-history instances: kind + index, index 1-100.
enum class AlarmHistoryKind : std::uint16_t {
  major = 0,           // 1-100
  minor = 1000,        // 1001-1100 (monitor)
  user_system = 2000,  // 2001-2100
  user_user = 3000,    // 3001-3100
  offline = 4000,      // 4001-4100
};

struct AlarmHistoryRead {
  AlarmHistoryKind kind = AlarmHistoryKind::major;
  std::uint16_t index = 1;
};

// The 60-byte alarm block. All zeros (code 0) when there is no alarm. The strings are NUL-padded on
// the wire and kept in the pendant's encoding (Shift-JIS on a Japanese pendant).
struct Alarm {
  std::uint32_t code = 0;  // alarm number
  std::uint32_t data = 0;  // sub-code (alarm data)
  std::uint32_t type = 0;
  std::string time;  // at most 16 bytes, e.g. "2011/10/10 15:49"
  std::string name;  // at most 32 bytes

  [[nodiscard]] bool present() const { return code != 0; }
  bool operator==(const Alarm&) const = default;
};

// ---- 0x75 robot position ----

enum class ControlGroup : std::uint8_t { robot, base, station };
enum class PositionKind : std::uint8_t { pulse, cartesian };

// Instances: robot pulse 1-8 (R1-R8), base 11-18 (B1-B8), station 21-44 (S1-S24), robot
// Cartesian 101-108 (the base frame only). The reply is a position block of 44-52 bytes.
struct PositionRead {
  ControlGroup group = ControlGroup::robot;
  std::uint8_t number = 1;                      // R1-R8, B1-B8, S1-S24
  PositionKind kind = PositionKind::cartesian;  // Cartesian only for robots
};

// ---- 0x7A-0x7D B, I, D, R variables ----

enum class VariableType : std::uint8_t { b, i, d, r };  // commands 0x7A + type
// The alternative's index is the VariableType: B u8, I i16, D i32, R float32.
using VariableValue = std::variant<std::uint8_t, std::int16_t, std::int32_t, float>;

struct VariableRead {
  VariableType type = VariableType::b;
  std::uint16_t index = 0;  // 0-99 standard, more with extended variables
};

// Sent with attribute 1, Set_Attribute_Single and the value's exact size. A controller also
// accepts attribute 0, Set_Attribute_All and values padded to 4 bytes (hses.md §3.3).
struct VariableWrite {
  std::uint16_t index = 0;
  VariableValue value = std::uint8_t{0};  // its type selects the command
};

// ---- 0x7F P (position) variables ----

struct PositionVariableRead {
  std::uint16_t index = 0;  // 0-127 standard
};

struct PositionVariableWrite {
  std::uint16_t index = 0;
  Position position;  // always a 52-byte block
};

// ---- 0x82 alarm reset, 0x83 hold / servo / HLOCK, 0x86 job start, 0x87 job select ----

enum class AlarmResetAction : std::uint16_t { reset_alarm = 1, cancel_error = 2 };
struct AlarmReset {
  AlarmResetAction action = AlarmResetAction::reset_alarm;
};

enum class Switch : std::uint16_t { hold = 1, servo = 2, hlock = 3 };
struct SwitchCommand {
  Switch target = Switch::servo;
  bool on = true;
};

// Starts the selected job (the controller needs remote, play and servo ON; hses.md §4).
struct JobStart {};

struct JobSelect {
  // None: the executing job (instance 1); 0-5: that task's master job (instances 10-15).
  std::optional<std::uint8_t> master_of_task;
  std::string name;        // 1-32 bytes, without ".JBI"
  std::uint32_t line = 0;  // 0-9999
};

// ---- frames ⟷ messages ----

// Fails for a message that breaks the protocol's rules (the message says which field and rule).
// The request ID is left 0: the client sets it.
Result<Request> to_request(const StatusRead& message);
Result<Request> to_request(const AlarmRead& message);
Result<Request> to_request(const AlarmHistoryRead& message);
Result<Request> to_request(const PositionRead& message);
Result<Request> to_request(const VariableRead& message);
Result<Request> to_request(const VariableWrite& message);
Result<Request> to_request(const PositionVariableRead& message);
Result<Request> to_request(const PositionVariableWrite& message);
Result<Request> to_request(const AlarmReset& message);
Result<Request> to_request(const SwitchCommand& message);
Result<Request> to_request(const JobStart& message);
Result<Request> to_request(const JobSelect& message);

// Why a controller refuses `request`, or nullopt when it is a valid request of a command the codec
// knows (including moves and plural commands). After the header (hses_datagram.hpp) the rules come
// in this order: division 1 (E4A3); command known (status 0x08); service (0x08); instance (A001);
// attribute (A002); data-part size (B003); the values (B004, B008, B009, B00B-B00E, A001 for a
// write outside the writable range). Ranges that depend on the controller's configuration (how many
// variables, which jobs exist) are the controller's to check.
std::optional<Refusal> check_request(const Request& request);

// The message in `request`, or check_request()'s refusal as an Error (also when the request is a
// valid request of another message).
template <class T>
Result<T> parse_request(const Request& request);
template <>
Result<StatusRead> parse_request(const Request&);
template <>
Result<AlarmRead> parse_request(const Request&);
template <>
Result<AlarmHistoryRead> parse_request(const Request&);
template <>
Result<PositionRead> parse_request(const Request&);
template <>
Result<VariableRead> parse_request(const Request&);
template <>
Result<VariableWrite> parse_request(const Request&);
template <>
Result<PositionVariableRead> parse_request(const Request&);
template <>
Result<PositionVariableWrite> parse_request(const Request&);
template <>
Result<AlarmReset> parse_request(const Request&);
template <>
Result<SwitchCommand> parse_request(const Request&);
template <>
Result<JobStart> parse_request(const Request&);
template <>
Result<JobSelect> parse_request(const Request&);

// Replies with data, from a controller to `request`.
Result<Reply> to_reply(const RequestHeader& request, const RobotStatus& status);
Result<Reply> to_reply(const RequestHeader& request, const Alarm& alarm);
// `block_size` 44, 48 or 52 for 0x75 (a real YRC1000 sends 44 for a 6-axis robot); 52 for 0x7F.
Result<Reply> to_reply(const RequestHeader& request, const Position& position,
                       std::size_t block_size = kPositionBlockSize);
Result<Reply> to_reply(const RequestHeader& request, const VariableValue& value);

// The reply's content for the message that was sent. A refusal (status not 0) gives the Error of
// reply_status(); then the data part's size and content are checked. The reply is assumed to match
// the request (check_reply_matches()).
Result<RobotStatus> parse_reply(const StatusRead& request, const Reply& reply);
Result<Alarm> parse_reply(const AlarmRead& request, const Reply& reply);
Result<Alarm> parse_reply(const AlarmHistoryRead& request, const Reply& reply);
// 44 to 52 bytes (6 to 8 axes); a PulsePosition for a pulse read, a CartesianPosition (base frame)
// for a Cartesian one.
Result<Position> parse_reply(const PositionRead& request, const Reply& reply);
Result<VariableValue> parse_reply(const VariableRead& request, const Reply& reply);
Result<Position> parse_reply(const PositionVariableRead& request, const Reply& reply);
Status parse_reply(const VariableWrite& request, const Reply& reply);
Status parse_reply(const PositionVariableWrite& request, const Reply& reply);
Status parse_reply(const AlarmReset& request, const Reply& reply);
Status parse_reply(const SwitchCommand& request, const Reply& reply);
Status parse_reply(const JobStart& request, const Reply& reply);
Status parse_reply(const JobSelect& request, const Reply& reply);

}  // namespace seamtrack::yaskawa
