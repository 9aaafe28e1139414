#include "seamtrack/io/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "fd_wait.hpp"

namespace seamtrack::io {
namespace {

constexpr std::size_t kMaxFilters = 512;  // CAN_RAW_FILTER_MAX in net/can/raw.c

std::int64_t ns_of(const timespec& t) {
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

std::int64_t realtime_ns() {
  timespec t{};
  ::clock_gettime(CLOCK_REALTIME, &t);
  return ns_of(t);
}

bool hung_up(int fd) {
  pollfd p{fd, POLLIN | POLLRDHUP, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLRDHUP)) != 0;
}

}  // namespace

Status FdCanChannelOptions::validate() const {
  if (send_timeout.count() < 0)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("send_timeout is {} ms: it must not be negative", send_timeout.count()));
  if (user_space_rules && user_space_rules->filters.size() > kMaxFilters)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("user_space_rules: {} filters, the kernel takes at most {}",
                                  user_space_rules->filters.size(), kMaxFilters));
  return {};
}

Result<std::unique_ptr<FdCanChannel>> FdCanChannel::adopt(int fd, FdCanChannelOptions options) {
  if (fd < 0)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("fd {} is not a file descriptor", fd), options.description);
  if (Status s = options.validate(); !s) {
    ::close(fd);
    return std::move(s).error().with_source(options.description);
  }
  if (options.request_timestamps) {
    const int on = 1;
    if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
      Error e = make_error(ErrorCode::io,
                           fmt::format("cannot turn on SO_TIMESTAMPNS: {}", std::strerror(errno)),
                           options.description);
      ::close(fd);
      return e;
    }
  }
  return std::unique_ptr<FdCanChannel>(new FdCanChannel(fd, std::move(options)));
}

FdCanChannel::~FdCanChannel() {
  if (fd_ >= 0) ::close(fd_);
}

Error FdCanChannel::failure(ErrorCode code, std::string_view what) const {
  return make_error(code, fmt::format("{}: {}", what, std::strerror(errno)), options_.description);
}

Status FdCanChannel::send(const CanFrame& frame) {
  if (frame.fd && !options_.fd_frames)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("cannot send an FD frame (id 0x{:X}, len {}) on a classic CAN "
                                  "channel; turn fd_frames on",
                                  frame.id, frame.len),
                      options_.description);
  auto record = encode_socketcan(frame);
  if (!record) return std::move(record).error().with_source(options_.description);
  const Timestamp deadline = Timestamp::now() + options_.send_timeout;
  for (;;) {
    const ssize_t n = ::send(fd_, record->data(), record->size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(record->size())) {
      ++counters_.sent;
      return {};
    }
    if (n >= 0)
      return make_error(ErrorCode::io, fmt::format("sent {} of {} bytes", n, record->size()),
                        options_.description);
    switch (errno) {
      case EINTR:
        continue;
      case EPIPE:
      case ECONNRESET:
      case ENOTCONN:
        return failure(ErrorCode::unavailable, "cannot send: the peer has closed its end");
      case ENETDOWN:
      case ENXIO:
      case ENODEV:
        return failure(ErrorCode::unavailable, "cannot send: the CAN interface is down or gone");
      case ENOBUFS:
        // A CAN device's full transmit queue: poll says writable at once, so back off briefly.
        if (Timestamp::now() >= deadline)
          return failure(ErrorCode::timeout, "cannot send: the transmit queue stayed full");
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      case EAGAIN: {
        auto ready = detail::wait_until(fd_, POLLOUT, deadline, options_.description);
        if (!ready) return std::move(ready).error();
        if (!*ready)
          return make_error(ErrorCode::timeout,
                            fmt::format("cannot send: no room in the send queue within {} ms",
                                        options_.send_timeout.count()),
                            options_.description);
        continue;
      }
      default:
        return failure(ErrorCode::io, "cannot send");
    }
  }
}

Result<std::optional<ReceivedCanFrame>> FdCanChannel::receive(Timestamp deadline) {
  using Received = std::optional<ReceivedCanFrame>;
  for (;;) {
    alignas(8) std::array<std::uint8_t, kCanFdRecordSize> buffer{};
    // Room for one SCM_TIMESTAMPNS and one SCM_TIMESTAMP, whichever the socket sends.
    alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(timeval))>
        control{};
    iovec io{buffer.data(), buffer.size()};
    msghdr msg{};
    msg.msg_iov = &io;
    msg.msg_iovlen = 1;
    msg.msg_control = control.data();
    msg.msg_controllen = control.size();
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == ENETDOWN || errno == ENODEV || errno == ENXIO)
        return failure(ErrorCode::unavailable, "cannot receive: the CAN interface is down or gone");
      if (errno == ECONNRESET)
        return failure(ErrorCode::unavailable, "cannot receive: the peer has closed its end");
      if (errno != EAGAIN && errno != EWOULDBLOCK) return failure(ErrorCode::io, "cannot receive");
      auto ready = detail::wait_until(fd_, POLLIN, deadline, options_.description);
      if (!ready) return std::move(ready).error();
      if (!*ready) return Received();
      continue;
    }
    const Timestamp read_at = Timestamp::now();
    const std::int64_t real_at = realtime_ns();
    if (n == 0) {
      // End of stream, or an empty record from a misbehaving peer (SEQPACKET allows those).
      if (hung_up(fd_))
        return make_error(ErrorCode::unavailable, "the peer has closed its end",
                          options_.description);
      ++counters_.malformed;
      continue;
    }
    if (msg.msg_flags & MSG_TRUNC) {  // longer than a canfd_frame: not a frame
      ++counters_.malformed;
      continue;
    }
    auto frame = decode_socketcan(std::span(buffer.data(), static_cast<std::size_t>(n)));
    if (!frame) {
      ++counters_.malformed;
      continue;
    }
    if (frame->fd && !options_.fd_frames) {  // a CAN_RAW socket would not have delivered it
      ++counters_.filtered;
      continue;
    }
    if (options_.user_space_rules && !passes(*options_.user_space_rules, *frame)) {
      ++counters_.filtered;
      continue;
    }
    std::optional<std::int64_t> queued_real;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
        timespec t{};
        std::memcpy(&t, CMSG_DATA(c), sizeof t);
        queued_real = ns_of(t);
      } else if (c->cmsg_type == SCM_TIMESTAMP && c->cmsg_len >= CMSG_LEN(sizeof(timeval))) {
        timeval t{};
        std::memcpy(&t, CMSG_DATA(c), sizeof t);
        queued_real = std::int64_t{t.tv_sec} * 1'000'000'000 + std::int64_t{t.tv_usec} * 1000;
      }
    }
    // The kernel stamps on CLOCK_REALTIME; the frame's age on that clock, taken from the
    // monotonic read time, gives the monotonic arrival time. A clock step cannot reorder frames.
    Timestamp time = read_at;
    if (queued_real) {
      ++kernel_timestamps_;
      time = read_at - Duration(std::max<std::int64_t>(0, real_at - *queued_real));
    }
    time = std::clamp(time, std::min(last_time_, read_at), read_at);
    last_time_ = time;
    ++counters_.received;
    return Received(ReceivedCanFrame{*frame, time});
  }
}

// --- CAN_RAW
// ---------------------------------------------------------------------------------------

Status SocketCanOptions::validate() const {
  if (interface.empty())
    return make_error(ErrorCode::invalid_argument,
                      "interface is empty: name a CAN interface (can0, vcan0) or `any`");
  if (interface.size() >= IFNAMSIZ)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("interface `{}` is {} characters; interface names have at most {}", interface,
                    interface.size(), IFNAMSIZ - 1));
  if (rules.filters.size() > kMaxFilters)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("rules.filters: {} filters, the kernel takes at most {}",
                                  rules.filters.size(), kMaxFilters));
  if (send_timeout.count() < 0)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("send_timeout is {} ms: it must not be negative", send_timeout.count()));
  return {};
}

Result<int> open_can_raw_socket(const SocketCanOptions& options) {
  const std::string who = fmt::format("socketcan {}", options.interface);
  if (Status s = options.validate(); !s) return std::move(s).error().with_source(who);
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    if (errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT)
      return make_error(
          ErrorCode::unavailable,
          fmt::format("cannot open a CAN_RAW socket: {}; this kernel has no SocketCAN "
                      "(CONFIG_CAN, CONFIG_CAN_RAW); use slcan (a serial adapter, "
                      "open_slcan) or a kernel with CAN support",
                      std::strerror(errno)),
          who);
    return make_error(ErrorCode::io,
                      fmt::format("cannot open a CAN_RAW socket: {}", std::strerror(errno)), who);
  }
  auto fail = [&](std::string what) -> Error {
    Error e = make_error(ErrorCode::io, fmt::format("{}: {}", what, std::strerror(errno)), who);
    ::close(fd);
    return e;
  };
  unsigned ifindex = 0;  // `any`: every CAN interface
  if (options.interface != "any") {
    ifindex = ::if_nametoindex(options.interface.c_str());
    if (ifindex == 0) {
      Error e =
          make_error(ErrorCode::not_found,
                     fmt::format("no network interface `{}` ({}); `ip link show type can` "
                                 "lists them, `ip link add dev {} type vcan` makes a virtual one",
                                 options.interface, std::strerror(errno), options.interface),
                     who);
      ::close(fd);
      return e;
    }
  }
  std::vector<can_filter> filters;
  for (const CanFilter& f : options.rules.filters) filters.push_back({f.id, f.mask});
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0)
    return fail("cannot set CAN_RAW_FILTER");
  const can_err_mask_t err_mask = options.rules.error_mask & CAN_ERR_MASK;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0)
    return fail("cannot set CAN_RAW_ERR_FILTER");
  auto set_flag = [&](int level, int name, bool value) {
    const int v = value ? 1 : 0;
    return ::setsockopt(fd, level, name, &v, sizeof v) == 0;
  };
  if (!set_flag(SOL_CAN_RAW, CAN_RAW_LOOPBACK, options.loopback))
    return fail("cannot set CAN_RAW_LOOPBACK");
  if (!set_flag(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, options.receive_own_messages))
    return fail("cannot set CAN_RAW_RECV_OWN_MSGS");
  if (options.rules.fd_frames && !set_flag(SOL_CAN_RAW, CAN_RAW_FD_FRAMES, true))
    return fail("cannot turn on CAN_RAW_FD_FRAMES (a kernel without CAN FD?)");
  if (options.timestamps && !set_flag(SOL_SOCKET, SO_TIMESTAMP, true))
    return fail("cannot turn on SO_TIMESTAMP");
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(ifindex);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0)
    return fail(fmt::format("cannot bind to `{}`", options.interface));
  return fd;
}

Result<std::unique_ptr<FdCanChannel>> open_socketcan(const SocketCanOptions& options) {
  auto fd = open_can_raw_socket(options);
  if (!fd) return std::move(fd).error();
  FdCanChannelOptions channel;
  channel.description = fmt::format("socketcan {}", options.interface);
  channel.fd_frames = options.rules.fd_frames;
  channel.request_timestamps = false;  // SO_TIMESTAMP is set (or not) by the options
  channel.send_timeout = options.send_timeout;
  return FdCanChannel::adopt(*fd, std::move(channel));
}

}  // namespace seamtrack::io
