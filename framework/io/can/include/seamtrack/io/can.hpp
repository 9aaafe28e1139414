// CAN frames and the channel every CAN backend implements (SocketCAN raw socket, slcan over a
// serial port or pty, a socketpair in tests). Pure data here; the backends are in socketcan.hpp and
// slcan.hpp, the capture writer in can_pcap.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>

#include "seamtrack/error.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack::io {

inline constexpr std::uint32_t kCanStandardIdMax = 0x7FF;       // 11 bits
inline constexpr std::uint32_t kCanExtendedIdMax = 0x1FFFFFFF;  // 29 bits
inline constexpr std::size_t kCanMaxData = 8;
inline constexpr std::size_t kCanFdMaxData = 64;

// One CAN or CAN FD frame, flags kept apart from the identifier (SocketCAN packs them into the top
// bits of can_id; the codecs convert at the edge).
struct CanFrame {
  // 11 bits, or 29 when `extended`; for an error frame, the CAN_ERR_* class bits.
  std::uint32_t id = 0;
  bool extended = false;        // 29-bit identifier (CAN_EFF_FLAG)
  bool remote = false;          // remote transmission request (CAN_RTR_FLAG); classic CAN only
  bool error = false;           // an error frame reported by the controller (CAN_ERR_FLAG)
  bool fd = false;              // a CAN FD frame (up to 64 bytes)
  bool bitrate_switch = false;  // FD: data phase at the higher bitrate (CANFD_BRS)
  bool error_state_indicator = false;  // FD: the sender is error passive (CANFD_ESI)
  std::uint8_t len = 0;  // payload bytes: 0..8, or for FD one of 0..8, 12, 16, 20, 24, 32, 48, 64
  std::array<std::uint8_t, kCanFdMaxData> data{};

  // A data frame carrying `bytes` (at most 8 for classic CAN; the codecs refuse more).
  static CanFrame data_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes,
                             bool extended = false) {
    CanFrame f;
    f.id = id;
    f.extended = extended;
    f.len = static_cast<std::uint8_t>(std::min(bytes.size(), kCanFdMaxData));
    std::copy_n(bytes.begin(), f.len, f.data.begin());
    return f;
  }
  // An error frame of the CAN_ERR_* classes, with the 8 detail bytes zero (CAN_ERR_DLC).
  static CanFrame error_frame(std::uint32_t classes) {
    CanFrame f;
    f.error = true;
    f.id = classes;
    f.len = 8;
    return f;
  }

  [[nodiscard]] std::span<const std::uint8_t> payload() const { return {data.data(), len}; }
  friend bool operator==(const CanFrame& a, const CanFrame& b) {
    return a.id == b.id && a.extended == b.extended && a.remote == b.remote && a.error == b.error &&
           a.fd == b.fd && a.bitrate_switch == b.bitrate_switch &&
           a.error_state_indicator == b.error_state_indicator && a.len == b.len &&
           std::equal(a.data.begin(), a.data.begin() + a.len, b.data.begin());
  }
};

// A frame as received: with the time it arrived (the kernel's SO_TIMESTAMP where the backend has
// one, else CLOCK_MONOTONIC when it was read).
struct ReceivedCanFrame {
  CanFrame frame;
  Timestamp time;
};

// Counters every channel keeps, so that nothing is dropped silently.
struct CanChannelCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  // Input that was not a frame (a bad slcan line, a short record, …): dropped.
  std::uint64_t malformed = 0;
  // Frames the channel's filters rejected (backends that filter in user space).
  std::uint64_t filtered = 0;
};

// A bidirectional CAN endpoint. One thread sends and receives at a time (not thread-safe); fd() is
// pollable for input.
class CanChannel {
 public:
  virtual ~CanChannel() = default;
  CanChannel() = default;
  CanChannel(const CanChannel&) = delete;
  CanChannel& operator=(const CanChannel&) = delete;

  // Sends one frame; refuses a frame the backend cannot carry (FD on a classic link) by name.
  virtual Status send(const CanFrame& frame) = 0;
  // Waits until `deadline` (CLOCK_MONOTONIC) for one frame: the frame, nullopt on timeout, or an
  // error when the channel is broken (peer gone, device removed). Malformed input is counted and
  // skipped, never returned.
  virtual Result<std::optional<ReceivedCanFrame>> receive(Timestamp deadline) = 0;
  // A file descriptor that polls readable when input is waiting.
  [[nodiscard]] virtual int fd() const = 0;
  // "socketcan can0", "slcan /dev/ttyACM0 @ 500 kbit/s", "socketpair": for messages.
  [[nodiscard]] virtual std::string describe() const = 0;
  [[nodiscard]] virtual CanChannelCounters counters() const = 0;
};

}  // namespace seamtrack::io
