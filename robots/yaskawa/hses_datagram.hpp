// HSES datagrams: the 32-byte header and the data part (reference: shared/reference/hses.md §1,
// §2).
//
//   bytes  ⟷  Request / Reply (header + data part)   encode(), decode_request(), decode_reply()
//
// The typed messages (hses_messages.hpp) sit on top. Everything is little-endian and packed field
// by field; decoders never read outside their input and refuse anything the tables do not allow.
//
// Validation order (a controller's, and the emulator's): decode_request() and decode_reply() check
//   1. frame size: not empty (E49F), at most 511 bytes (E49E);
//   2. identifier: bytes 0-3 are "YERC" (E4A6);
//   3. header size: the datagram holds 32 header bytes and bytes 4-5 say 32 (E4A5);
//   4. data size: bytes 6-7 equal the datagram length - 32 (E4A7);
//   5. division: 1 robot control or 2 file control (E4A3);
//   6. ACK: 0 in a request, 1 in a reply (E4A2);
//   7. block number, division 1 only: 0 in a request, 0x80000000 in a reply (E4A1);
//   8. replies only: added-status size 0, 1 or 2.
// check_request() (hses_messages.hpp) continues with the command's own rules. The reserved fields
// (byte 8 = 3, bytes 16-23 = "99999999") are written as the tables say and not checked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hses_codes.hpp"
#include "seamtrack/error.hpp"

namespace seamtrack::yaskawa {

inline constexpr std::uint16_t kRobotControlPort = 10040;
inline constexpr std::uint16_t kFileControlPort = 10041;
inline constexpr std::size_t kHeaderSize = 32;
inline constexpr std::size_t kMaxDataSize = 479;
inline constexpr std::size_t kMaxDatagramSize = kHeaderSize + kMaxDataSize;  // 511
inline constexpr std::uint32_t kSingleReplyBlock = 0x80000000;

using Datagram = std::vector<std::uint8_t>;

enum class Division : std::uint8_t { robot_control = 1, file_control = 2 };

// The commands this codec knows (hses.md §3). Other values travel through the header unchanged.
enum class Command : std::uint16_t {
  alarm = 0x70,          // active alarm
  alarm_history = 0x71,  //
  status = 0x72,         //
  position = 0x75,       // robot position (pulse or Cartesian)
  b_variable = 0x7A,     // u8
  i_variable = 0x7B,     // i16
  d_variable = 0x7C,     // i32
  r_variable = 0x7D,     // float32
  p_variable = 0x7F,     // position variable
  alarm_reset = 0x82,    // alarm reset / error cancel
  hold_servo = 0x83,     // hold / servo power / HLOCK
  job_start = 0x86,
  job_select = 0x87,
  move_cartesian = 0x8A,
  move_pulse = 0x8B,
  plural_io = 0x300,
  plural_m_register = 0x301,
  plural_b = 0x302,
  plural_i = 0x303,
  plural_d = 0x304,
  plural_r = 0x305,
  plural_s = 0x306,
  plural_p = 0x307,
};

// "status (0x72)"; "command 0x1234" for one the codec does not know.
std::string to_string(Command command);

enum class Service : std::uint8_t {
  get_attribute_all = 0x01,
  set_attribute_all = 0x02,
  get_attribute_single = 0x0E,
  set_attribute_single = 0x10,
  read_plural = 0x33,
  write_plural = 0x34,
};

// The service byte of a reply: the request's service + 0x80.
constexpr std::uint8_t reply_service(Service request) {
  return static_cast<std::uint8_t>(static_cast<std::uint8_t>(request) | 0x80);
}

struct RequestHeader {
  Division division = Division::robot_control;
  std::uint8_t request_id = 0;  // the client's counter; echoed by the reply
  std::uint32_t block_number = 0;
  Command command{};
  std::uint16_t instance = 0;
  std::uint8_t attribute = 0;
  Service service{};
  bool operator==(const RequestHeader&) const = default;
};

struct ReplyHeader {
  Division division = Division::robot_control;
  std::uint8_t request_id = 0;
  std::uint32_t block_number = kSingleReplyBlock;
  std::uint8_t service = 0;  // reply_service(request's service)
  std::uint8_t status = status::normal;
  std::uint8_t added_status_size = 0;  // 16-bit words of added status: 0, 1 or 2
  std::uint16_t added_status = 0;
  std::uint16_t second_added_status = 0;  // bytes 30-31: padding unless added_status_size is 2
  bool operator==(const ReplyHeader&) const = default;
};

// A datagram with its data part (at most 479 bytes).
struct Request {
  RequestHeader header;
  std::vector<std::uint8_t> data;
  bool operator==(const Request&) const = default;
};
struct Reply {
  ReplyHeader header;
  std::vector<std::uint8_t> data;
  bool operator==(const Reply&) const = default;
};

// Why a controller refuses a request, in the protocol's terms (the status and added status of its
// error reply) and in words that name the field, its value and the rule.
struct Refusal {
  std::uint8_t status = status::error;
  std::uint16_t added_status = 0;  // 0 unless status is 0x1F
  std::string message;

  // invalid_argument, source "hses": the message and the code the controller would answer with.
  [[nodiscard]] Error to_error() const;
};

// Header and data part as bytes. Fails only for a data part over 479 bytes.
Result<Datagram> encode(const Request& request);
Result<Datagram> encode(const Reply& reply);

// Checks steps 1-7 of the validation order for a request; nullopt when the header is valid.
std::optional<Refusal> check_request_datagram(std::span<const std::uint8_t> datagram);
// check_request_datagram(), then the header and data part.
Result<Request> decode_request(std::span<const std::uint8_t> datagram);
// The fields a reply echoes (division, request ID, service) and the rest of bytes 8-31 as they
// are, unchecked: what a controller answers a malformed header with (refusal_reply()). nullopt
// for a datagram shorter than the 32-byte header, which has nothing to echo.
std::optional<RequestHeader> peek_request_header(std::span<const std::uint8_t> datagram);
// Steps 1-8 for a reply.
Result<Reply> decode_reply(std::span<const std::uint8_t> datagram);

// The reply a controller sends to `request` (hses.md §6.2): division and request ID echoed, block
// 0x80000000, service + 0x80, status 0, the given data part.
Reply reply_to(const RequestHeader& request, std::vector<std::uint8_t> data = {});
// The error reply for a refusal: its status, added-status size 1 with its added status (0 for the
// plain statuses 0x08, 0x09, 0x28), empty data part, as in the S5 capture.
Reply refusal_reply(const RequestHeader& request, const Refusal& refusal);

// Whether `reply` answers `request`: request ID and division echoed, service + 0x80. A client
// drops replies that do not (stale or foreign); a controller refusal still matches.
Status check_reply_matches(const RequestHeader& request, const ReplyHeader& reply);

// ok for status 0; otherwise the controller's refusal of `what` ("status read (0x72)") as an Error
// whose category follows error_code_for() and whose message quotes describe_reply_status().
Status reply_status(const ReplyHeader& reply, std::string_view what);

}  // namespace seamtrack::yaskawa
