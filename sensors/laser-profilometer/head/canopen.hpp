// The CiA 301 messages the laser head speaks, as pure functions over io::CanFrame: COB-IDs of the
// predefined connection set, NMT commands, heartbeat and boot-up, expedited SDO (client and server
// side), EMCY, and the head's status TPDO. Every message encodes and decodes, so the head emulator
// and the host client share one codec. Decoders check identifier, flags, length and every field and
// return an error that names the frame; they never read past a frame's payload.
//
// Written from CiA 301 (facts in shared/reference/io.md §4); no other project's code was used.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "seamtrack/error.hpp"
#include "seamtrack/io/can.hpp"

namespace seamtrack::canopen {

using io::CanFrame;

// ---- node IDs and COB-IDs ----

inline constexpr unsigned kMinNodeId = 1;
inline constexpr unsigned kMaxNodeId = 127;

[[nodiscard]] constexpr bool is_valid_node_id(unsigned node) {
  return node >= kMinNodeId && node <= kMaxNodeId;
}
// ok, or "<what> node id 0x80 is outside 1..127 (CiA 301)".
Status check_node_id(unsigned node, std::string_view what);
// "0x21": how messages name a node.
std::string node_name(unsigned node);

// The function code: the top 4 bits of an 11-bit COB-ID in the predefined connection set.
enum class Function : std::uint8_t {
  nmt = 0x0,        // 0x000 (node 0 only)
  emcy = 0x1,       // 0x080 + node; 0x080 itself is SYNC
  time = 0x2,       // 0x100
  tpdo1 = 0x3,      // 0x180 + node
  rpdo1 = 0x4,      // 0x200 + node
  tpdo2 = 0x5,      // 0x280 + node
  rpdo2 = 0x6,      // 0x300 + node
  tpdo3 = 0x7,      // 0x380 + node
  rpdo3 = 0x8,      // 0x400 + node
  tpdo4 = 0x9,      // 0x480 + node
  rpdo4 = 0xA,      // 0x500 + node
  sdo_tx = 0xB,     // 0x580 + node: server → client
  sdo_rx = 0xC,     // 0x600 + node: client → server
  unused_d = 0xD,   // 0x680..0x6FF: not in the predefined set
  heartbeat = 0xE,  // 0x700 + node: NMT error control (heartbeat, boot-up)
  lss = 0xF,        // 0x780..0x7FF: LSS at 0x7E4/0x7E5, otherwise unused
};
std::string_view to_string(Function function);

[[nodiscard]] constexpr std::uint16_t cob_id(Function function, unsigned node) {
  return static_cast<std::uint16_t>((static_cast<unsigned>(function) << 7) | (node & 0x7F));
}

struct CobId {
  Function function = Function::nmt;
  std::uint8_t node = 0;  // 0 for NMT, SYNC and TIME
  bool operator==(const CobId&) const = default;
};
// Splits the identifier of a classic data frame; refuses extended, remote, error and FD frames
// (the predefined connection set uses none of them).
Result<CobId> split_cob_id(const CanFrame& frame);
// "0x5A1" (3 hex digits, as CAN tools print an 11-bit identifier).
std::string frame_id_name(const CanFrame& frame);

// ---- NMT (0x000) ----

enum class NmtCommand : std::uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};
std::string_view to_string(NmtCommand command);

struct NmtMessage {
  NmtCommand command = NmtCommand::start;
  std::uint8_t node = 0;  // 0 addresses all nodes
  bool operator==(const NmtMessage&) const = default;
};
// 0x000 [command, node]. The node is 0 or 1..127 (checked by decode; encode masks to 7 bits).
CanFrame encode(const NmtMessage& message);
Result<NmtMessage> decode_nmt(const CanFrame& frame);

// ---- heartbeat and boot-up (0x700 + node) ----

enum class NmtState : std::uint8_t {
  boot_up = 0x00,  // sent once, on entering pre-operational after initialisation
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F,
};
std::string_view to_string(NmtState state);

struct Heartbeat {
  std::uint8_t node = 0;
  NmtState state = NmtState::boot_up;
  bool operator==(const Heartbeat&) const = default;
};
// 0x700 + node [state]: one byte; bit 7 (the node-guarding toggle) is 0 in a heartbeat.
CanFrame encode(const Heartbeat& heartbeat);
Result<Heartbeat> decode_heartbeat(const CanFrame& frame);

// ---- expedited SDO (client → server 0x600 + node, server → client 0x580 + node) ----

// The command byte: command specifier in bits 7..5; for an initiate message n (bytes without data)
// in bits 3..2, e (expedited) in bit 1, s (size indicated) in bit 0.
namespace sdo_command {
inline constexpr std::uint8_t kClientInitiateDownload = 1;  // ccs
inline constexpr std::uint8_t kClientInitiateUpload = 2;    // ccs
inline constexpr std::uint8_t kServerInitiateUpload = 2;    // scs
inline constexpr std::uint8_t kServerInitiateDownload = 3;  // scs
inline constexpr std::uint8_t kAbort = 4;                   // cs, both directions
inline constexpr std::uint8_t kExpedited = 0x02;            // e
inline constexpr std::uint8_t kSizeIndicated = 0x01;        // s
}  // namespace sdo_command

// The CiA 301 abort codes (the SDO abort transfer's 4-byte payload).
namespace sdo_abort {
inline constexpr std::uint32_t kToggleBit = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kCommandSpecifier = 0x05040001;
inline constexpr std::uint32_t kBlockSize = 0x05040002;
inline constexpr std::uint32_t kSequenceNumber = 0x05040003;
inline constexpr std::uint32_t kCrc = 0x05040004;
inline constexpr std::uint32_t kOutOfMemory = 0x05040005;
inline constexpr std::uint32_t kUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kNotMappable = 0x06040041;
inline constexpr std::uint32_t kPdoLength = 0x06040042;
inline constexpr std::uint32_t kParameterIncompatible = 0x06040043;
inline constexpr std::uint32_t kInternalIncompatible = 0x06040047;
inline constexpr std::uint32_t kHardware = 0x06060000;
inline constexpr std::uint32_t kLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kLengthTooHigh = 0x06070012;
inline constexpr std::uint32_t kLengthTooLow = 0x06070013;
inline constexpr std::uint32_t kNoSubIndex = 0x06090011;
inline constexpr std::uint32_t kInvalidValue = 0x06090030;
inline constexpr std::uint32_t kValueTooHigh = 0x06090031;
inline constexpr std::uint32_t kValueTooLow = 0x06090032;
inline constexpr std::uint32_t kMaxBelowMin = 0x06090036;
inline constexpr std::uint32_t kNoSdoConnection = 0x060A0023;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kCannotStore = 0x08000020;
inline constexpr std::uint32_t kLocalControl = 0x08000021;
inline constexpr std::uint32_t kDeviceState = 0x08000022;
inline constexpr std::uint32_t kNoDictionary = 0x08000023;
inline constexpr std::uint32_t kNoData = 0x08000024;
}  // namespace sdo_abort

// The CiA 301 text of an abort code ("object does not exist in the object dictionary"), or
// "unknown abort code" for a code the table does not list.
std::string_view abort_text(std::uint32_t code);
// "object does not exist in the object dictionary (0x06020000)".
std::string describe_abort(std::uint32_t code);

// An object dictionary entry.
struct Multiplexer {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  bool operator==(const Multiplexer&) const = default;
};
// "0x2001:00".
std::string to_string(Multiplexer where);

// Client → server.
struct SdoDownload {  // initiate download (a write), expedited
  Multiplexer where;
  std::uint32_t value = 0;  // little-endian on the wire; bytes beyond `size` are 0
  std::uint8_t size = 4;  // 1..4 data bytes; 0: size not indicated (e = 1, s = 0; 4 bytes carried)
  bool operator==(const SdoDownload&) const = default;
};
struct SdoUpload {  // initiate upload (a read)
  Multiplexer where;
  bool operator==(const SdoUpload&) const = default;
};
struct SdoAbort {  // abort transfer, either direction
  Multiplexer where;
  std::uint32_t code = 0;
  bool operator==(const SdoAbort&) const = default;
};
using SdoRequest = std::variant<SdoDownload, SdoUpload, SdoAbort>;

// Server → client.
struct SdoDownloadAck {  // initiate download response
  Multiplexer where;
  bool operator==(const SdoDownloadAck&) const = default;
};
struct SdoUploadReply {  // initiate upload response, expedited
  Multiplexer where;
  std::uint32_t value = 0;
  std::uint8_t size = 4;  // 1..4; 0: size not indicated
  bool operator==(const SdoUploadReply&) const = default;
};
using SdoResponse = std::variant<SdoDownloadAck, SdoUploadReply, SdoAbort>;

// 0x600 + node, 8 bytes. Refuses a size above 4 or a node outside 1..127.
Result<CanFrame> encode_sdo_request(unsigned node, const SdoRequest& request);
// 0x580 + node, 8 bytes.
Result<CanFrame> encode_sdo_response(unsigned node, const SdoResponse& response);
// Decode a frame already known to be on the SDO COB-ID (the caller matches the node). They refuse
// a length other than 8, an unknown command specifier, and segmented or block transfers (this
// codec is expedited only) with ErrorCode::incompatible, so that a server can answer those with
// abort 0x05040001; any other defect is ErrorCode::invalid_argument.
Result<SdoRequest> decode_sdo_request(const CanFrame& frame);
Result<SdoResponse> decode_sdo_response(const CanFrame& frame);
// The multiplexer of an SDO frame (bytes 1..3), for answering a request that does not decode; an
// error for a frame shorter than 4 bytes.
Result<Multiplexer> peek_multiplexer(const CanFrame& frame);

// ---- EMCY (0x080 + node) ----

// CiA 301 error-register bits (object 0x1001, and byte 2 of every EMCY).
namespace error_register {
inline constexpr std::uint8_t kGeneric = 0x01;
inline constexpr std::uint8_t kCurrent = 0x02;
inline constexpr std::uint8_t kVoltage = 0x04;
inline constexpr std::uint8_t kTemperature = 0x08;
inline constexpr std::uint8_t kCommunication = 0x10;
inline constexpr std::uint8_t kProfile = 0x20;
inline constexpr std::uint8_t kManufacturer = 0x80;
}  // namespace error_register

// CiA 301 emergency error codes the head uses, and a few neighbours for the texts.
namespace emcy_code {
inline constexpr std::uint16_t kErrorReset = 0x0000;  // error reset or no error
inline constexpr std::uint16_t kGeneric = 0x1000;
inline constexpr std::uint16_t kCurrent = 0x2000;
inline constexpr std::uint16_t kVoltage = 0x3000;
inline constexpr std::uint16_t kTemperature = 0x4000;
inline constexpr std::uint16_t kDeviceTemperature = 0x4200;
inline constexpr std::uint16_t kDeviceOverTemperature = 0x4210;  // excess temperature (device)
inline constexpr std::uint16_t kHardware = 0x5000;
inline constexpr std::uint16_t kSoftware = 0x6000;
inline constexpr std::uint16_t kCommunication = 0x8100;
inline constexpr std::uint16_t kCanOverrun = 0x8110;
inline constexpr std::uint16_t kCanErrorPassive = 0x8120;
inline constexpr std::uint16_t kHeartbeat = 0x8130;  // life guard or heartbeat error
inline constexpr std::uint16_t kBusOffRecovered = 0x8140;
inline constexpr std::uint16_t kProtocol = 0x8200;
inline constexpr std::uint16_t kDeviceSpecific = 0xFF00;
}  // namespace emcy_code
// "excess temperature (device)"; codes not in the table are named by their class (the high byte:
// "temperature", "communication", ...), else "unknown".
std::string_view emergency_text(std::uint16_t code);

struct Emergency {
  std::uint8_t node = 0;
  std::uint16_t error_code = 0;  // little-endian on the wire
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> manufacturer{};
  bool operator==(const Emergency&) const = default;
};
// 0x080 + node [code lo, code hi, error register, 5 manufacturer bytes].
CanFrame encode(const Emergency& emergency);
// Refuses a length other than 8 and node 0 (0x080 is SYNC).
Result<Emergency> decode_emergency(const CanFrame& frame);

// ---- the head's status TPDO1 (0x180 + node, 6 bytes) ----
//
//   byte 0  status bits (the same byte as object 0x2005): bit 0 laser emitting, bit 1 laser enabled
//           (0x2000), bit 2 hearing the host's heartbeat, bit 3 over-temperature, bit 4 host
//           heartbeat lost (latched until the host is heard again); bits 5..7 are 0
//   byte 1  error register (0x1001)
//   byte 2  head temperature, INTEGER16 little-endian, 0.1 °C (0x2003)
//   byte 4  laser power set-point, % (0x2001)
//   byte 5  sequence number, +1 per TPDO (mod 256), so a receiver counts the ones it missed
namespace status_bit {
inline constexpr std::uint8_t kLaserOn = 0x01;
inline constexpr std::uint8_t kLaserEnabled = 0x02;
inline constexpr std::uint8_t kHostHeard = 0x04;
inline constexpr std::uint8_t kOverTemperature = 0x08;
inline constexpr std::uint8_t kHostHeartbeatLost = 0x10;
inline constexpr std::uint8_t kDefined = 0x1F;
}  // namespace status_bit

inline constexpr std::uint8_t kHeadStatusLength = 6;

struct HeadStatus {
  std::uint8_t node = 0;
  std::uint8_t bits = 0;  // status_bit::*
  std::uint8_t error_register = 0;
  std::int16_t temperature_decidegrees = 0;  // 0.1 °C
  std::uint8_t power_percent = 0;
  std::uint8_t sequence = 0;

  [[nodiscard]] bool laser_on() const { return (bits & status_bit::kLaserOn) != 0; }
  [[nodiscard]] bool over_temperature() const { return (bits & status_bit::kOverTemperature) != 0; }
  [[nodiscard]] double temperature_celsius() const { return temperature_decidegrees * 0.1; }
  bool operator==(const HeadStatus&) const = default;
};
CanFrame encode(const HeadStatus& status);
// Refuses a length other than 6 and undefined status bits.
Result<HeadStatus> decode_head_status(const CanFrame& frame);

}  // namespace seamtrack::canopen
