// SocketCAN, in two parts kept apart on purpose: opening and configuring a CAN_RAW socket (which
// needs a kernel with CONFIG_CAN), and FdCanChannel, the I/O on any fd that carries one
// `struct can_frame` / `struct canfd_frame` per record: a CAN_RAW socket, or one end of
// socketpair(AF_UNIX, SOCK_SEQPACKET) in tests, where the same records, MSG_TRUNC and SO_TIMESTAMP
// cmsgs behave as on CAN_RAW. The kernel's filters are then applied in user space, by the same pure
// functions (can_codec.hpp).
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "seamtrack/error.hpp"
#include "seamtrack/io/can.hpp"
#include "seamtrack/io/can_codec.hpp"

namespace seamtrack::io {

struct FdCanChannelOptions {
  std::string description = "socketpair";  // for describe() and messages
  // Frames of up to 64 bytes may be sent and 72-byte records are read (CAN_RAW_FD_FRAMES on).
  bool fd_frames = false;
  // Filters applied in user space, for an fd without a kernel filter (a socketpair); a CAN_RAW
  // socket filters in the kernel and leaves this empty. Frames they reject count as `filtered`.
  std::optional<CanReceiveRules> user_space_rules;
  // Ask for SO_TIMESTAMPNS on the fd, so frames carry the time they were queued, not read.
  bool request_timestamps = true;
  // How long send() waits for room in a full send queue before it reports a timeout.
  std::chrono::milliseconds send_timeout{100};

  // Why these options cannot be used, naming the field; ok for the defaults.
  [[nodiscard]] Status validate() const;
};

// A CanChannel over a record-preserving fd it owns (closed by the destructor).
//  * receive(): recvmsg with the SCM_TIMESTAMPNS / SCM_TIMESTAMP cmsg as the receive time,
//  converted
//    from CLOCK_REALTIME to CLOCK_MONOTONIC by the frame's age and clamped so that receive times
//    never go backwards nor lie in the future; without a cmsg, the time it was read. A cut record
//    (MSG_TRUNC), a record of another size or a bad frame counts as malformed; a peer that hung up
//    is ErrorCode::unavailable.
//  * send(): one record per frame; refuses an invalid frame, or an FD frame without fd_frames.
class FdCanChannel final : public CanChannel {
 public:
  // Takes `fd` (closed on failure too). Sets SO_TIMESTAMPNS when requested; the fd is used with
  // MSG_DONTWAIT, its blocking mode is left as it is.
  static Result<std::unique_ptr<FdCanChannel>> adopt(int fd, FdCanChannelOptions options);
  ~FdCanChannel() override;

  Status send(const CanFrame& frame) override;
  Result<std::optional<ReceivedCanFrame>> receive(Timestamp deadline) override;
  [[nodiscard]] int fd() const override { return fd_; }
  [[nodiscard]] std::string describe() const override { return options_.description; }
  [[nodiscard]] CanChannelCounters counters() const override { return counters_; }
  // Frames that came with a kernel timestamp (the rest were stamped when read).
  [[nodiscard]] std::uint64_t kernel_timestamps() const { return kernel_timestamps_; }

 private:
  FdCanChannel(int fd, FdCanChannelOptions options) : fd_(fd), options_(std::move(options)) {}
  Error failure(ErrorCode code, std::string_view what) const;

  int fd_ = -1;
  FdCanChannelOptions options_;
  CanChannelCounters counters_;
  std::uint64_t kernel_timestamps_ = 0;
  Timestamp last_time_;
};

// A CAN_RAW socket's set-up. The defaults are the kernel's, except timestamps.
struct SocketCanOptions {
  std::string interface = "can0";
  CanReceiveRules rules;              // CAN_RAW_FILTER, CAN_RAW_ERR_FILTER, CAN_RAW_FD_FRAMES
  bool loopback = true;               // CAN_RAW_LOOPBACK: other sockets see what we send
  bool receive_own_messages = false;  // CAN_RAW_RECV_OWN_MSGS
  bool timestamps = true;             // SO_TIMESTAMP
  std::chrono::milliseconds send_timeout{100};

  [[nodiscard]] Status validate() const;
};

// A CAN_RAW socket bound to `options.interface`, configured, as a raw fd (the caller owns it).
// Without CONFIG_CAN (EAFNOSUPPORT) the error says so and names the alternatives; an unknown
// interface names the interface. The error's source is "socketcan <interface>".
Result<int> open_can_raw_socket(const SocketCanOptions& options);
// The same wrapped in an FdCanChannel ("socketcan can0"), filtering in the kernel.
Result<std::unique_ptr<FdCanChannel>> open_socketcan(const SocketCanOptions& options);

}  // namespace seamtrack::io
