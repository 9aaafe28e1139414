#include "canopen.hpp"

#include <fmt/format.h>

namespace seamtrack::canopen {
namespace {

constexpr std::string_view kSource = "canopen";

Error invalid(std::string message) {
  return make_error(ErrorCode::invalid_argument, std::move(message), std::string(kSource));
}

std::uint16_t get_u16(const CanFrame& f, std::size_t at) {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}
std::uint32_t get_u32(const CanFrame& f, std::size_t at) {
  return static_cast<std::uint32_t>(f.data[at]) |
         (static_cast<std::uint32_t>(f.data[at + 1]) << 8) |
         (static_cast<std::uint32_t>(f.data[at + 2]) << 16) |
         (static_cast<std::uint32_t>(f.data[at + 3]) << 24);
}
void put_u16(CanFrame& f, std::size_t at, std::uint16_t v) {
  f.data[at] = static_cast<std::uint8_t>(v);
  f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(CanFrame& f, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) f.data[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

CanFrame frame(std::uint16_t id, std::uint8_t len) {
  CanFrame f;
  f.id = id;
  f.len = len;
  return f;
}

// The checks every CiA 301 message shares: a classic data frame on the expected function code with
// the expected length.
Result<CobId> expect(const CanFrame& f, Function function, std::uint8_t len,
                     std::string_view what) {
  auto cob = split_cob_id(f);
  if (!cob) return std::move(cob).error();
  if (cob->function != function)
    return invalid(fmt::format("{} frame {}: function code {} ({}), expected {} ({})", what,
                               frame_id_name(f), static_cast<unsigned>(cob->function),
                               to_string(cob->function), static_cast<unsigned>(function),
                               to_string(function)));
  if (f.len != len)
    return invalid(fmt::format("{} frame {}: {} data bytes, CiA 301 requires {}", what,
                               frame_id_name(f), f.len, len));
  return cob;
}

std::uint32_t mask_to_size(std::uint32_t value, std::uint8_t size) {
  return size == 0 || size >= 4 ? value : value & ((1U << (8 * size)) - 1);
}

Status check_size(std::uint8_t size, Multiplexer where, std::string_view what) {
  if (size > 4)
    return invalid(fmt::format("{} {}: {} data bytes do not fit an expedited transfer (at most 4)",
                               what, to_string(where), size));
  return {};
}

// The command byte of an expedited initiate message with `specifier` in bits 7..5.
std::uint8_t expedited_command(std::uint8_t specifier, std::uint8_t size) {
  std::uint8_t byte = static_cast<std::uint8_t>(specifier << 5) | sdo_command::kExpedited;
  if (size != 0) byte |= static_cast<std::uint8_t>(((4 - size) << 2) | sdo_command::kSizeIndicated);
  return byte;
}

void put_multiplexer(CanFrame& f, Multiplexer where) {
  put_u16(f, 1, where.index);
  f.data[3] = where.sub;
}

Multiplexer get_multiplexer(const CanFrame& f) {
  return {get_u16(f, 1), f.data[3]};
}

// Size and value of an expedited initiate message (download request or upload response).
struct Expedited {
  std::uint32_t value;
  std::uint8_t size;
};
Result<Expedited> decode_expedited(const CanFrame& f, std::string_view what) {
  const std::uint8_t command = f.data[0];
  if ((command & sdo_command::kExpedited) == 0)
    return make_error(ErrorCode::incompatible,
                      fmt::format("{} {} on {}: a segmented transfer (command 0x{:02X}); this "
                                  "codec is expedited only",
                                  what, to_string(get_multiplexer(f)), frame_id_name(f), command),
                      std::string(kSource));
  const std::uint8_t size = (command & sdo_command::kSizeIndicated) != 0
                                ? static_cast<std::uint8_t>(4 - ((command >> 2) & 3))
                                : 0;
  return Expedited{mask_to_size(get_u32(f, 4), size), size};
}

Error unsupported_specifier(const CanFrame& f, std::uint8_t specifier, std::string_view what) {
  std::string_view kind = "an unknown command specifier";
  switch (specifier) {
    case 0:
    case 3:
      kind = "a segment of a segmented transfer";
      break;
    case 5:
    case 6:
      kind = "a block transfer";
      break;
    default:
      break;
  }
  return make_error(ErrorCode::incompatible,
                    fmt::format("{} on {}: command 0x{:02X} is {} (specifier {}); this codec is "
                                "expedited only",
                                what, frame_id_name(f), f.data[0], kind, specifier),
                    std::string(kSource));
}

}  // namespace

Status check_node_id(unsigned node, std::string_view what) {
  if (is_valid_node_id(node)) return {};
  return invalid(
      fmt::format("{} node id {} (0x{:02X}) is outside 1..127 (CiA 301)", what, node, node));
}

std::string node_name(unsigned node) {
  return fmt::format("0x{:02X}", node);
}

std::string_view to_string(Function function) {
  switch (function) {
    case Function::nmt:
      return "NMT";
    case Function::emcy:
      return "EMCY/SYNC";
    case Function::time:
      return "TIME";
    case Function::tpdo1:
      return "TPDO1";
    case Function::rpdo1:
      return "RPDO1";
    case Function::tpdo2:
      return "TPDO2";
    case Function::rpdo2:
      return "RPDO2";
    case Function::tpdo3:
      return "TPDO3";
    case Function::rpdo3:
      return "RPDO3";
    case Function::tpdo4:
      return "TPDO4";
    case Function::rpdo4:
      return "RPDO4";
    case Function::sdo_tx:
      return "SDO server to client";
    case Function::sdo_rx:
      return "SDO client to server";
    case Function::unused_d:
      return "unused";
    case Function::heartbeat:
      return "NMT error control";
    case Function::lss:
      return "LSS/unused";
  }
  return "unknown";
}

Result<CobId> split_cob_id(const CanFrame& f) {
  if (f.error)
    return invalid(fmt::format("error frame (class 0x{:X}) is not a CANopen message", f.id));
  if (f.extended)
    return invalid(fmt::format("extended frame 0x{:08X}: CiA 301 COB-IDs are 11 bits", f.id));
  if (f.remote)
    return invalid(fmt::format("remote frame {}: not used by this head", frame_id_name(f)));
  if (f.fd)
    return invalid(fmt::format("CAN FD frame {}: CiA 301 is classic CAN", frame_id_name(f)));
  if (f.id > io::kCanStandardIdMax)
    return invalid(fmt::format("identifier 0x{:X} exceeds 11 bits", f.id));
  if (f.len > io::kCanMaxData)
    return invalid(fmt::format("frame {}: {} data bytes (classic CAN carries at most 8)",
                               frame_id_name(f), f.len));
  return CobId{static_cast<Function>(f.id >> 7), static_cast<std::uint8_t>(f.id & 0x7F)};
}

std::string frame_id_name(const CanFrame& f) {
  return f.extended ? fmt::format("0x{:08X}", f.id) : fmt::format("0x{:03X}", f.id);
}

// ---- NMT ----

std::string_view to_string(NmtCommand command) {
  switch (command) {
    case NmtCommand::start:
      return "start remote node";
    case NmtCommand::stop:
      return "stop remote node";
    case NmtCommand::enter_pre_operational:
      return "enter pre-operational";
    case NmtCommand::reset_node:
      return "reset node";
    case NmtCommand::reset_communication:
      return "reset communication";
  }
  return "unknown NMT command";
}

CanFrame encode(const NmtMessage& m) {
  CanFrame f = frame(cob_id(Function::nmt, 0), 2);
  f.data[0] = static_cast<std::uint8_t>(m.command);
  f.data[1] = m.node & 0x7F;
  return f;
}

Result<NmtMessage> decode_nmt(const CanFrame& f) {
  auto cob = expect(f, Function::nmt, 2, "NMT");
  if (!cob) return std::move(cob).error();
  if (cob->node != 0)
    return invalid(fmt::format("NMT frame {}: NMT commands use COB-ID 0x000", frame_id_name(f)));
  const std::uint8_t command = f.data[0];
  switch (command) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82:
      break;
    default:
      return invalid(
          fmt::format("NMT command 0x{:02X} is not one of 0x01, 0x02, 0x80, 0x81, 0x82", command));
  }
  if (f.data[1] > kMaxNodeId)
    return invalid(fmt::format("NMT {} addresses node {} (0x{:02X}): 0 (all) or 1..127",
                               to_string(static_cast<NmtCommand>(command)), f.data[1], f.data[1]));
  return NmtMessage{static_cast<NmtCommand>(command), f.data[1]};
}

// ---- heartbeat ----

std::string_view to_string(NmtState state) {
  switch (state) {
    case NmtState::boot_up:
      return "boot-up";
    case NmtState::stopped:
      return "stopped";
    case NmtState::operational:
      return "operational";
    case NmtState::pre_operational:
      return "pre-operational";
  }
  return "unknown NMT state";
}

CanFrame encode(const Heartbeat& h) {
  CanFrame f = frame(cob_id(Function::heartbeat, h.node), 1);
  f.data[0] = static_cast<std::uint8_t>(h.state);
  return f;
}

Result<Heartbeat> decode_heartbeat(const CanFrame& f) {
  auto cob = expect(f, Function::heartbeat, 1, "heartbeat");
  if (!cob) return std::move(cob).error();
  if (cob->node == 0)
    return invalid(fmt::format("heartbeat frame {}: node 0 does not exist", frame_id_name(f)));
  const std::uint8_t state = f.data[0];
  switch (state) {
    case 0x00:
    case 0x04:
    case 0x05:
    case 0x7F:
      break;
    default:
      return invalid(
          fmt::format("heartbeat of node {}: state 0x{:02X} is not one of 0x00 "
                      "(boot-up), 0x04, 0x05, 0x7F",
                      node_name(cob->node), state));
  }
  return Heartbeat{cob->node, static_cast<NmtState>(state)};
}

// ---- SDO ----

std::string_view abort_text(std::uint32_t code) {
  switch (code) {
    case sdo_abort::kToggleBit:
      return "toggle bit not alternated";
    case sdo_abort::kTimeout:
      return "SDO protocol timed out";
    case sdo_abort::kCommandSpecifier:
      return "client/server command specifier not valid or unknown";
    case sdo_abort::kBlockSize:
      return "invalid block size";
    case sdo_abort::kSequenceNumber:
      return "invalid sequence number";
    case sdo_abort::kCrc:
      return "CRC error";
    case sdo_abort::kOutOfMemory:
      return "out of memory";
    case sdo_abort::kUnsupportedAccess:
      return "unsupported access to an object";
    case sdo_abort::kWriteOnly:
      return "attempt to read a write only object";
    case sdo_abort::kReadOnly:
      return "attempt to write a read only object";
    case sdo_abort::kNoObject:
      return "object does not exist in the object dictionary";
    case sdo_abort::kNotMappable:
      return "object cannot be mapped to the PDO";
    case sdo_abort::kPdoLength:
      return "the number and length of the objects to be mapped would exceed PDO length";
    case sdo_abort::kParameterIncompatible:
      return "general parameter incompatibility reason";
    case sdo_abort::kInternalIncompatible:
      return "general internal incompatibility in the device";
    case sdo_abort::kHardware:
      return "access failed due to a hardware error";
    case sdo_abort::kLengthMismatch:
      return "data type does not match, length of service parameter does not match";
    case sdo_abort::kLengthTooHigh:
      return "data type does not match, length of service parameter too high";
    case sdo_abort::kLengthTooLow:
      return "data type does not match, length of service parameter too low";
    case sdo_abort::kNoSubIndex:
      return "sub-index does not exist";
    case sdo_abort::kInvalidValue:
      return "invalid value for parameter (value range exceeded)";
    case sdo_abort::kValueTooHigh:
      return "value of parameter written too high";
    case sdo_abort::kValueTooLow:
      return "value of parameter written too low";
    case sdo_abort::kMaxBelowMin:
      return "maximum value is less than minimum value";
    case sdo_abort::kNoSdoConnection:
      return "resource not available: SDO connection";
    case sdo_abort::kGeneral:
      return "general error";
    case sdo_abort::kCannotStore:
      return "data cannot be transferred or stored to the application";
    case sdo_abort::kLocalControl:
      return "data cannot be transferred or stored to the application because of local control";
    case sdo_abort::kDeviceState:
      return "data cannot be transferred or stored to the application because of the present "
             "device state";
    case sdo_abort::kNoDictionary:
      return "object dictionary dynamic generation fails or no object dictionary is present";
    case sdo_abort::kNoData:
      return "no data available";
    default:
      return "unknown abort code";
  }
}

std::string describe_abort(std::uint32_t code) {
  return fmt::format("{} (0x{:08X})", abort_text(code), code);
}

std::string to_string(Multiplexer where) {
  return fmt::format("0x{:04X}:{:02X}", where.index, where.sub);
}

Result<CanFrame> encode_sdo_request(unsigned node, const SdoRequest& request) {
  if (Status s = check_node_id(node, "SDO server"); !s) return std::move(s).error();
  CanFrame f = frame(cob_id(Function::sdo_rx, node), 8);
  if (const auto* d = std::get_if<SdoDownload>(&request)) {
    if (Status s = check_size(d->size, d->where, "SDO download"); !s) return std::move(s).error();
    f.data[0] = expedited_command(sdo_command::kClientInitiateDownload, d->size);
    put_multiplexer(f, d->where);
    put_u32(f, 4, mask_to_size(d->value, d->size));
  } else if (const auto* u = std::get_if<SdoUpload>(&request)) {
    f.data[0] = sdo_command::kClientInitiateUpload << 5;
    put_multiplexer(f, u->where);
  } else {
    const auto& a = std::get<SdoAbort>(request);
    f.data[0] = sdo_command::kAbort << 5;
    put_multiplexer(f, a.where);
    put_u32(f, 4, a.code);
  }
  return f;
}

Result<CanFrame> encode_sdo_response(unsigned node, const SdoResponse& response) {
  if (Status s = check_node_id(node, "SDO server"); !s) return std::move(s).error();
  CanFrame f = frame(cob_id(Function::sdo_tx, node), 8);
  if (const auto* d = std::get_if<SdoDownloadAck>(&response)) {
    f.data[0] = sdo_command::kServerInitiateDownload << 5;
    put_multiplexer(f, d->where);
  } else if (const auto* u = std::get_if<SdoUploadReply>(&response)) {
    if (Status s = check_size(u->size, u->where, "SDO upload reply"); !s)
      return std::move(s).error();
    f.data[0] = expedited_command(sdo_command::kServerInitiateUpload, u->size);
    put_multiplexer(f, u->where);
    put_u32(f, 4, mask_to_size(u->value, u->size));
  } else {
    const auto& a = std::get<SdoAbort>(response);
    f.data[0] = sdo_command::kAbort << 5;
    put_multiplexer(f, a.where);
    put_u32(f, 4, a.code);
  }
  return f;
}

Result<SdoRequest> decode_sdo_request(const CanFrame& f) {
  auto cob = expect(f, Function::sdo_rx, 8, "SDO request");
  if (!cob) return std::move(cob).error();
  if (cob->node == 0)
    return invalid(fmt::format("SDO request frame {}: node 0 does not exist", frame_id_name(f)));
  const std::uint8_t specifier = f.data[0] >> 5;
  const Multiplexer where = get_multiplexer(f);
  switch (specifier) {
    case sdo_command::kClientInitiateDownload: {
      auto e = decode_expedited(f, "SDO download");
      if (!e) return std::move(e).error();
      return SdoRequest(SdoDownload{where, e->value, e->size});
    }
    case sdo_command::kClientInitiateUpload:
      return SdoRequest(SdoUpload{where});
    case sdo_command::kAbort:
      return SdoRequest(SdoAbort{where, get_u32(f, 4)});
    default:
      return unsupported_specifier(f, specifier, "SDO request");
  }
}

Result<SdoResponse> decode_sdo_response(const CanFrame& f) {
  auto cob = expect(f, Function::sdo_tx, 8, "SDO response");
  if (!cob) return std::move(cob).error();
  if (cob->node == 0)
    return invalid(fmt::format("SDO response frame {}: node 0 does not exist", frame_id_name(f)));
  const std::uint8_t specifier = f.data[0] >> 5;
  const Multiplexer where = get_multiplexer(f);
  switch (specifier) {
    case sdo_command::kServerInitiateDownload:
      return SdoResponse(SdoDownloadAck{where});
    case sdo_command::kServerInitiateUpload: {
      auto e = decode_expedited(f, "SDO upload reply");
      if (!e) return std::move(e).error();
      return SdoResponse(SdoUploadReply{where, e->value, e->size});
    }
    case sdo_command::kAbort:
      return SdoResponse(SdoAbort{where, get_u32(f, 4)});
    default:
      return unsupported_specifier(f, specifier, "SDO response");
  }
}

Result<Multiplexer> peek_multiplexer(const CanFrame& f) {
  if (f.len < 4)
    return invalid(fmt::format("SDO frame {}: {} data bytes, too short for an index and sub-index",
                               frame_id_name(f), f.len));
  return get_multiplexer(f);
}

// ---- EMCY ----

std::string_view emergency_text(std::uint16_t code) {
  switch (code) {
    case emcy_code::kErrorReset:
      return "error reset or no error";
    case emcy_code::kDeviceOverTemperature:
      return "excess temperature (device)";
    case emcy_code::kDeviceTemperature:
      return "device temperature";
    case emcy_code::kHeartbeat:
      return "life guard error or heartbeat error";
    case emcy_code::kCanOverrun:
      return "CAN overrun (objects lost)";
    case emcy_code::kCanErrorPassive:
      return "CAN in error passive mode";
    case emcy_code::kBusOffRecovered:
      return "recovered from bus off";
    default:
      break;
  }
  switch (code >> 12) {
    case 0x1:
      return "generic error";
    case 0x2:
      return "current";
    case 0x3:
      return "voltage";
    case 0x4:
      return "temperature";
    case 0x5:
      return "device hardware";
    case 0x6:
      return "device software";
    case 0x7:
      return "additional modules";
    case 0x8:
      return "monitoring (communication, protocol)";
    case 0x9:
      return "external error";
    case 0xF:
      return code >= 0xFF00 ? "device specific" : "additional functions";
    default:
      return "unknown";
  }
}

CanFrame encode(const Emergency& e) {
  CanFrame f = frame(cob_id(Function::emcy, e.node), 8);
  put_u16(f, 0, e.error_code);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < e.manufacturer.size(); ++i) f.data[3 + i] = e.manufacturer[i];
  return f;
}

Result<Emergency> decode_emergency(const CanFrame& f) {
  auto cob = expect(f, Function::emcy, 8, "EMCY");
  if (!cob) return std::move(cob).error();
  if (cob->node == 0)
    return invalid(fmt::format("frame 0x080 is SYNC, not an EMCY (EMCY is 0x080 + node 1..127)"));
  Emergency e;
  e.node = cob->node;
  e.error_code = get_u16(f, 0);
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < e.manufacturer.size(); ++i) e.manufacturer[i] = f.data[3 + i];
  return e;
}

// ---- status TPDO ----

CanFrame encode(const HeadStatus& s) {
  CanFrame f = frame(cob_id(Function::tpdo1, s.node), kHeadStatusLength);
  f.data[0] = s.bits;
  f.data[1] = s.error_register;
  put_u16(f, 2, static_cast<std::uint16_t>(s.temperature_decidegrees));
  f.data[4] = s.power_percent;
  f.data[5] = s.sequence;
  return f;
}

Result<HeadStatus> decode_head_status(const CanFrame& f) {
  auto cob = expect(f, Function::tpdo1, kHeadStatusLength, "status TPDO");
  if (!cob) return std::move(cob).error();
  if (cob->node == 0)
    return invalid(fmt::format("status TPDO frame {}: node 0 does not exist", frame_id_name(f)));
  if ((f.data[0] & ~status_bit::kDefined) != 0)
    return invalid(
        fmt::format("status TPDO of node {}: status byte 0x{:02X} sets undefined bits "
                    "(only 0x{:02X} are defined)",
                    node_name(cob->node), f.data[0], status_bit::kDefined));
  HeadStatus s;
  s.node = cob->node;
  s.bits = f.data[0];
  s.error_register = f.data[1];
  s.temperature_decidegrees = static_cast<std::int16_t>(get_u16(f, 2));
  s.power_percent = f.data[4];
  s.sequence = f.data[5];
  return s;
}

}  // namespace seamtrack::canopen
