#include "seamtrack/io/can_codec.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>

#include <cstring>

#include <fmt/format.h>

namespace seamtrack::io {
namespace {

// struct can_frame / canfd_frame: can_id at 0 (host order), len at 4, flags (FD) at 5, data at 8.
static_assert(sizeof(can_frame) == kCanRecordSize && sizeof(canfd_frame) == kCanFdRecordSize);
static_assert(offsetof(can_frame, data) == 8 && offsetof(canfd_frame, data) == 8);
static_assert(offsetof(canfd_frame, len) == 4 && offsetof(canfd_frame, flags) == 5);

constexpr std::array<std::uint8_t, 16> kFdLengths{0, 1,  2,  3,  4,  5,  6,  7,
                                                  8, 12, 16, 20, 24, 32, 48, 64};

Error invalid(std::string message) {
  return make_error(ErrorCode::invalid_argument, std::move(message));
}

std::string kind_of(const CanFrame& f) {
  if (f.error) return "error frame";
  return fmt::format("{}{} frame 0x{:X}", f.fd ? "FD " : "", f.extended ? "extended" : "standard",
                     f.id);
}

void put_header(const CanFrame& frame, std::uint8_t* out) {
  const std::uint32_t id = raw_can_id(frame);
  std::memcpy(out, &id, sizeof id);  // canid_t in host byte order
  out[4] = frame.len;
}

}  // namespace

std::optional<std::uint8_t> can_fd_dlc_to_length(std::uint8_t dlc) {
  if (dlc >= kFdLengths.size()) return std::nullopt;
  return kFdLengths[dlc];
}

std::optional<std::uint8_t> can_fd_length_to_dlc(std::size_t length) {
  for (std::size_t dlc = 0; dlc < kFdLengths.size(); ++dlc)
    if (kFdLengths[dlc] == length) return static_cast<std::uint8_t>(dlc);
  return std::nullopt;
}

bool is_valid_can_fd_length(std::size_t length) {
  return can_fd_length_to_dlc(length).has_value();
}

Status validate(const CanFrame& f) {
  if (f.error) {
    if (f.id > CAN_ERR_MASK)
      return invalid(
          fmt::format("error frame: class bits 0x{:X} exceed the 29-bit CAN_ERR_MASK", f.id));
    if (f.remote || f.fd) return invalid("error frame: it can be neither remote nor FD");
    if (f.len > kCanMaxData)
      return invalid(fmt::format("error frame: len {} exceeds {}", f.len, kCanMaxData));
    return {};
  }
  const std::uint32_t max = f.extended ? kCanExtendedIdMax : kCanStandardIdMax;
  if (f.id > max)
    return invalid(fmt::format("{}: id 0x{:X} does not fit in {} bits (at most 0x{:X})", kind_of(f),
                               f.id, f.extended ? 29 : 11, max));
  if (f.fd) {
    if (f.remote) return invalid(fmt::format("{}: CAN FD has no remote frames (RTR)", kind_of(f)));
    if (!is_valid_can_fd_length(f.len))
      return invalid(
          fmt::format("{}: len {} is not a CAN FD length (0..8, 12, 16, 20, 24, 32, 48, 64)",
                      kind_of(f), f.len));
    return {};
  }
  if (f.bitrate_switch || f.error_state_indicator)
    return invalid(
        fmt::format("{}: bitrate_switch and error_state_indicator are CAN FD flags", kind_of(f)));
  if (f.len > kCanMaxData)
    return invalid(
        fmt::format("{}: len {} exceeds {} (classic CAN)", kind_of(f), f.len, kCanMaxData));
  return {};
}

std::uint32_t raw_can_id(const CanFrame& f) {
  std::uint32_t id = f.id & CAN_EFF_MASK;
  if (f.extended) id |= CAN_EFF_FLAG;
  if (f.remote) id |= CAN_RTR_FLAG;
  if (f.error) id |= CAN_ERR_FLAG;
  return id;
}

Result<CanRecord> encode_can_record(const CanFrame& frame) {
  if (frame.fd)
    return invalid(fmt::format("{}: an FD frame needs a 72-byte canfd_frame", kind_of(frame)));
  if (Status s = validate(frame); !s) return std::move(s).error();
  CanRecord out{};
  put_header(frame, out.data());
  if (!frame.remote) std::memcpy(out.data() + 8, frame.data.data(), frame.len);
  return out;
}

Result<CanFdRecord> encode_can_fd_record(const CanFrame& frame) {
  if (!frame.fd) return invalid(fmt::format("{}: not an FD frame", kind_of(frame)));
  if (Status s = validate(frame); !s) return std::move(s).error();
  CanFdRecord out{};
  put_header(frame, out.data());
  out[5] = static_cast<std::uint8_t>(CANFD_FDF | (frame.bitrate_switch ? CANFD_BRS : 0) |
                                     (frame.error_state_indicator ? CANFD_ESI : 0));
  std::memcpy(out.data() + 8, frame.data.data(), frame.len);
  return out;
}

Result<std::vector<std::uint8_t>> encode_socketcan(const CanFrame& frame) {
  if (frame.fd) {
    auto r = encode_can_fd_record(frame);
    if (!r) return std::move(r).error();
    return std::vector<std::uint8_t>(r->begin(), r->end());
  }
  auto r = encode_can_record(frame);
  if (!r) return std::move(r).error();
  return std::vector<std::uint8_t>(r->begin(), r->end());
}

Result<CanFrame> decode_socketcan(std::span<const std::uint8_t> record) {
  if (record.size() != kCanRecordSize && record.size() != kCanFdRecordSize)
    return invalid(
        fmt::format("a SocketCAN record is {} (can_frame) or {} (canfd_frame) bytes, not {}",
                    kCanRecordSize, kCanFdRecordSize, record.size()));
  CanFrame f;
  std::uint32_t id = 0;
  std::memcpy(&id, record.data(), sizeof id);
  f.fd = record.size() == kCanFdRecordSize;
  f.extended = (id & CAN_EFF_FLAG) != 0;
  f.remote = (id & CAN_RTR_FLAG) != 0;
  f.error = (id & CAN_ERR_FLAG) != 0;
  f.id = id & (f.extended || f.error ? CAN_EFF_MASK : CAN_SFF_MASK);
  if (f.id != (id & CAN_EFF_MASK))
    return invalid(fmt::format("can_id 0x{:08X}: a standard identifier with bits above 11", id));
  f.len = record[4];
  if (f.fd) {
    const std::uint8_t flags = record[5];
    f.bitrate_switch = (flags & CANFD_BRS) != 0;
    f.error_state_indicator = (flags & CANFD_ESI) != 0;
  }
  if (Status s = validate(f); !s) return std::move(s).error();
  if (!f.remote) std::memcpy(f.data.data(), record.data() + 8, f.len);
  return f;
}

CanFilter CanFilter::standard(std::uint32_t id) {
  return {id & CAN_SFF_MASK, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
}

CanFilter CanFilter::extended(std::uint32_t id) {
  return {(id & CAN_EFF_MASK) | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
}

CanFilter CanFilter::inverted(CanFilter filter) {
  return {filter.id ^ CAN_INV_FILTER, filter.mask};
}

bool matches(const CanFilter& filter, const CanFrame& frame) {
  const std::uint32_t can_id = raw_can_id(frame);
  // A mask with CAN_ERR_FLAG puts the entry on the error list: error frames whose class bits meet
  // the rest of the mask (af_can.c, can_rcv_list_find and can_rcv_filter).
  if (filter.mask & CAN_ERR_FLAG) return frame.error && (can_id & filter.mask & CAN_ERR_MASK) != 0;
  if (frame.error) return false;  // error frames only ever meet the error list
  std::uint32_t mask = filter.mask;
  // An "SFF only" filter (EFF in the mask, not in the id) looks at 11 identifier bits only.
  if ((mask & CAN_EFF_FLAG) && !(filter.id & CAN_EFF_FLAG))
    mask &= CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  const bool equal = (can_id & mask) == (filter.id & mask);
  return (filter.id & CAN_INV_FILTER) ? !equal : equal;
}

bool passes(std::span<const CanFilter> filters, std::uint32_t error_mask, const CanFrame& frame) {
  if (frame.error && (raw_can_id(frame) & error_mask & CAN_ERR_MASK) != 0) return true;
  for (const CanFilter& f : filters)
    if (matches(f, frame)) return true;
  return false;
}

bool passes(const CanReceiveRules& rules, const CanFrame& frame) {
  if (frame.fd && !rules.fd_frames) return false;
  return passes(rules.filters, rules.error_mask, frame);
}

}  // namespace seamtrack::io
