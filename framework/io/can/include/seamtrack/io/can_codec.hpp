// CanFrame <-> the bytes of Linux `struct can_frame` (16 bytes) and `struct canfd_frame` (72
// bytes), the CAN FD length table, and the kernel's CAN_RAW receive rules (CAN_RAW_FILTER,
// CAN_RAW_ERR_FILTER, CAN_RAW_FD_FRAMES) as pure functions, so that a backend without a kernel
// filter (a socketpair, slcan) filters exactly as a CAN_RAW socket would.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "seamtrack/error.hpp"
#include "seamtrack/io/can.hpp"

namespace seamtrack::io {

inline constexpr std::size_t kCanRecordSize = 16;    // sizeof(struct can_frame), CAN_MTU
inline constexpr std::size_t kCanFdRecordSize = 72;  // sizeof(struct canfd_frame), CANFD_MTU

// --- CAN FD lengths ------------------------------------------------------------------------------

// The payload length a 4-bit DLC stands for: 0..8 as is, 9..15 -> 12, 16, 20, 24, 32, 48, 64.
// A classic frame's DLC above 8 still carries 8 bytes; use this for FD only. dlc > 15: nullopt.
std::optional<std::uint8_t> can_fd_dlc_to_length(std::uint8_t dlc);
// The DLC of an exact FD payload length (0..8, 12, 16, 20, 24, 32, 48, 64), else nullopt.
std::optional<std::uint8_t> can_fd_length_to_dlc(std::size_t length);
[[nodiscard]] bool is_valid_can_fd_length(std::size_t length);

// --- frames --------------------------------------------------------------------------------------

// Why `frame` cannot go on a bus, naming the field: an identifier out of range for 11/29 bits, a
// length over 8 (classic) or not an FD length, RTR on FD, BRS/ESI on a classic frame, a remote or
// FD error frame. Error frames carry CAN_ERR_* class bits (up to 29) in `id`.
Status validate(const CanFrame& frame);

// The kernel's canid_t: the identifier with CAN_EFF_FLAG, CAN_RTR_FLAG and CAN_ERR_FLAG set.
[[nodiscard]] std::uint32_t raw_can_id(const CanFrame& frame);

using CanRecord = std::array<std::uint8_t, kCanRecordSize>;
using CanFdRecord = std::array<std::uint8_t, kCanFdRecordSize>;

// `struct can_frame` (host byte order, as the kernel reads and writes it). Refuses an invalid or an
// FD frame. A remote frame's data bytes are written as zeros.
Result<CanRecord> encode_can_record(const CanFrame& frame);
// `struct canfd_frame`, with CANFD_FDF set in the flags as the kernel (>= 6.0) delivers it.
// Refuses an invalid or a classic frame.
Result<CanFdRecord> encode_can_fd_record(const CanFrame& frame);
// Either of the two by the frame's kind: the record's size is 16 or 72.
Result<std::vector<std::uint8_t>> encode_socketcan(const CanFrame& frame);

// A 16-byte record as a classic frame, a 72-byte one as an FD frame; any other size, a length out
// of range or an identifier with stray bits is an error (never a crash). len8_dlc and the reserved
// bytes are ignored; a remote frame's data is returned as zeros.
Result<CanFrame> decode_socketcan(std::span<const std::uint8_t> record);

// --- the kernel's receive rules (net/can/af_can.c, net/can/raw.c; checked on a 6.1 kernel) -------

// One `struct can_filter`: kernel values, flags included. CAN_INV_FILTER in `id` inverts the match.
// A mask without CAN_EFF_FLAG does not look at the frame format, so {0x100, 0x700} passes the
// extended 0x1FF as well as the standard 0x123; a mask with CAN_ERR_FLAG makes the entry an
// error-class filter (it then matches error frames whose class bits meet the mask).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;

  // Exactly this 11-bit data frame (mask SFF|EFF|RTR): neither extended nor remote frames.
  static CanFilter standard(std::uint32_t id);
  // Exactly this 29-bit data frame.
  static CanFilter extended(std::uint32_t id);
  // Everything except what `filter` matches (CAN_INV_FILTER).
  static CanFilter inverted(CanFilter filter);
  friend bool operator==(const CanFilter&, const CanFilter&) = default;
};

// What a CAN_RAW socket is set up to deliver. The defaults are the kernel's: one filter {0, 0}
// (everything), no error classes, no FD frames.
struct CanReceiveRules {
  std::vector<CanFilter> filters{CanFilter{}};  // empty: no data frames at all
  std::uint32_t error_mask = 0;                 // CAN_ERR_* classes delivered (CAN_RAW_ERR_FILTER)
  bool fd_frames = false;                       // CAN_RAW_FD_FRAMES
};

// Whether one filter passes a frame, as the kernel's receive lists decide it.
[[nodiscard]] bool matches(const CanFilter& filter, const CanFrame& frame);
// Whether a socket with these filters and this error mask receives the frame: a data frame when
// any filter matches (once, however many do), an error frame when its class bits meet `error_mask`
// (or an error-class filter).
[[nodiscard]] bool passes(std::span<const CanFilter> filters, std::uint32_t error_mask,
                          const CanFrame& frame);
// The same with the FD rule: an FD frame is delivered only with fd_frames on.
[[nodiscard]] bool passes(const CanReceiveRules& rules, const CanFrame& frame);

}  // namespace seamtrack::io
