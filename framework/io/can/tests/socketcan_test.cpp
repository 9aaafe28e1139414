// FdCanChannel over socketpair(AF_UNIX, SOCK_SEQPACKET): records, MSG_TRUNC and SO_TIMESTAMPNS
// behave there as on CAN_RAW (shared/reference/io.md §1a). The CAN_RAW opener itself needs
// CONFIG_CAN; on a kernel without it the test checks that the error says so.
#include <linux/can.h>
#include <linux/can/error.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <thread>

#include <gtest/gtest.h>

#include "seamtrack/io/socketcan.hpp"

namespace seamtrack::io {
namespace {

using namespace std::chrono_literals;

CanFrame data_frame(std::uint32_t id, std::uint8_t len, bool fd = false) {
  CanFrame f;
  f.id = id;
  f.fd = fd;
  f.len = len;
  for (int i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(id + i);
  return f;
}

struct Pair {
  std::unique_ptr<FdCanChannel> a, b;
};

Pair make_pair(FdCanChannelOptions a_options = {}, FdCanChannelOptions b_options = {}) {
  int fds[2];
  EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds), 0);
  a_options.description = "socketpair a";
  b_options.description = "socketpair b";
  auto a = FdCanChannel::adopt(fds[0], a_options);
  auto b = FdCanChannel::adopt(fds[1], b_options);
  EXPECT_TRUE(a.ok() && b.ok());
  return {std::move(a).value(), std::move(b).value()};
}

// A raw end, to write records that no encoder would produce.
struct RawPair {
  explicit RawPair(FdCanChannelOptions options = {}) {
    int fds[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds), 0);
    raw = fds[0];
    channel = std::move(FdCanChannel::adopt(fds[1], std::move(options))).value();
  }
  ~RawPair() {
    if (raw >= 0) ::close(raw);
  }
  int raw = -1;
  std::unique_ptr<FdCanChannel> channel;
};

TEST(FdCanChannelOptions, DefaultsAreValid) {
  EXPECT_TRUE(FdCanChannelOptions{}.validate().ok());
}

TEST(FdCanChannel, CarriesClassicAndFdFramesBothWays) {
  FdCanChannelOptions fd_on;
  fd_on.fd_frames = true;
  Pair p = make_pair(fd_on, fd_on);
  CanFrame ext = data_frame(0x18FF1234, 2);
  ext.extended = true;
  CanFrame fd = data_frame(0x7AB, 64, true);
  fd.bitrate_switch = true;
  CanFrame rtr = data_frame(0x321, 0);
  rtr.remote = true;
  rtr.len = 4;
  const std::vector<CanFrame> frames{data_frame(0x123, 3), ext, fd, rtr,
                                     data_frame(0x7FF, 12, true)};
  for (const CanFrame& f : frames) ASSERT_TRUE(p.a->send(f).ok());
  for (const CanFrame& f : frames) ASSERT_TRUE(p.b->send(f).ok());
  for (FdCanChannel* receiver : {p.b.get(), p.a.get()}) {
    for (const CanFrame& f : frames) {
      auto got = receiver->receive(Timestamp::now() + 1s);
      ASSERT_TRUE(got.ok()) << got.error().what();
      ASSERT_TRUE(got->has_value());
      EXPECT_EQ((*got)->frame, f);
    }
    EXPECT_EQ(receiver->counters().received, frames.size());
    EXPECT_EQ(receiver->counters().sent, frames.size());
    EXPECT_EQ(receiver->counters().malformed, 0u);
  }
}

TEST(FdCanChannel, ReceiveTimesAreKernelTimestampsMonotonicAndOnTheMonotonicClock) {
  Pair p = make_pair();
  const Timestamp before = Timestamp::now();
  ASSERT_TRUE(p.a->send(data_frame(0x1, 1)).ok());
  std::this_thread::sleep_for(30ms);  // the frame waits in the queue: its time is when it arrived
  ASSERT_TRUE(p.a->send(data_frame(0x2, 1)).ok());
  const Timestamp sent = Timestamp::now();
  auto first = p.b->receive(sent + 1s);
  auto second = p.b->receive(sent + 1s);
  const Timestamp after = Timestamp::now();
  ASSERT_TRUE(first.ok() && first->has_value() && second.ok() && second->has_value());
  EXPECT_EQ(p.b->kernel_timestamps(), 2u);
  const Timestamp t1 = (*first)->time, t2 = (*second)->time;
  EXPECT_GE(t1, before - 2ms);  // realtime/monotonic conversion: within the clocks' sampling gap
  EXPECT_LE(t2, after);
  EXPECT_LE(t1, t2);
  EXPECT_GE(t2 - t1, 25ms) << (t2 - t1).count() << " ns";
  EXPECT_LT(t2 - t1, 500ms);
}

TEST(FdCanChannel, WithoutTimestampsStampsTheReadTime) {
  FdCanChannelOptions plain;
  plain.request_timestamps = false;
  Pair p = make_pair({}, plain);
  ASSERT_TRUE(p.a->send(data_frame(0x1, 1)).ok());
  std::this_thread::sleep_for(20ms);
  const Timestamp before_read = Timestamp::now();
  auto got = p.b->receive(Timestamp::now() + 1s);
  ASSERT_TRUE(got.ok() && got->has_value());
  EXPECT_GE((*got)->time, before_read);
  EXPECT_EQ(p.b->kernel_timestamps(), 0u);
}

TEST(FdCanChannel, CountsTruncatedAndOddRecordsAsMalformedAndGoesOn) {
  FdCanChannelOptions fd_on;
  fd_on.fd_frames = true;
  RawPair p(fd_on);
  std::vector<std::uint8_t> too_long(100, 0);  // cut to 72 bytes with MSG_TRUNC
  std::vector<std::uint8_t> odd(10, 0);        // neither 16 nor 72
  std::vector<std::uint8_t> bad_len(16, 0);    // a can_frame with len 15
  bad_len[4] = 15;
  for (const auto* r : {&too_long, &odd, &bad_len})
    ASSERT_EQ(::send(p.raw, r->data(), r->size(), 0), static_cast<ssize_t>(r->size()));
  auto good = encode_socketcan(data_frame(0x42, 2));
  ASSERT_EQ(::send(p.raw, good->data(), good->size(), 0), 16);
  auto got = p.channel->receive(Timestamp::now() + 1s);
  ASSERT_TRUE(got.ok() && got->has_value());
  EXPECT_EQ((*got)->frame.id, 0x42u);
  EXPECT_EQ(p.channel->counters().malformed, 3u);
  EXPECT_EQ(p.channel->counters().received, 1u);
}

TEST(FdCanChannel, ReportsAClosedPeerAsUnavailable) {
  RawPair p;
  auto good = encode_socketcan(data_frame(0x42, 2));
  ASSERT_EQ(::send(p.raw, good->data(), good->size(), 0), 16);
  ::close(p.raw);
  p.raw = -1;
  auto got = p.channel->receive(Timestamp::now() + 1s);  // what was queued comes first
  ASSERT_TRUE(got.ok() && got->has_value());
  got = p.channel->receive(Timestamp::now() + 1s);
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().code, ErrorCode::unavailable);
  EXPECT_NE(got.error().what().find("closed"), std::string::npos) << got.error().what();
  Status s = p.channel->send(data_frame(0x1, 0));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::unavailable);
}

TEST(FdCanChannel, HonoursTheDeadline) {
  Pair p = make_pair();
  const Timestamp start = Timestamp::now();
  auto got = p.b->receive(start + 50ms);
  const Duration waited = Timestamp::now() - start;
  ASSERT_TRUE(got.ok());
  EXPECT_FALSE(got->has_value());
  EXPECT_GE(waited, 50ms);
  EXPECT_LT(waited, 250ms);
  got = p.b->receive(start);  // a deadline in the past: one non-blocking look
  ASSERT_TRUE(got.ok());
  EXPECT_FALSE(got->has_value());
}

TEST(FdCanChannel, SurvivesSignalsWhileWaiting) {
  struct sigaction action {};
  action.sa_handler = [](int) {};
  struct sigaction old {};
  ASSERT_EQ(::sigaction(SIGUSR1, &action, &old), 0);  // no SA_RESTART: ppoll returns EINTR
  Pair p = make_pair();
  const pthread_t receiver = ::pthread_self();
  std::atomic<bool> done{false};
  std::thread poker([&] {
    for (int i = 0; i < 5 && !done; ++i) {
      std::this_thread::sleep_for(10ms);
      ::pthread_kill(receiver, SIGUSR1);
    }
    (void)p.a->send(data_frame(0x77, 1));
  });
  auto got = p.b->receive(Timestamp::now() + 2s);
  done = true;
  poker.join();
  ::sigaction(SIGUSR1, &old, nullptr);
  ASSERT_TRUE(got.ok()) << got.error().what();
  ASSERT_TRUE(got->has_value());
  EXPECT_EQ((*got)->frame.id, 0x77u);
}

TEST(FdCanChannel, FiltersInUserSpaceLikeTheKernel) {
  FdCanChannelOptions filtering;
  filtering.user_space_rules = CanReceiveRules{{CanFilter{0x100, 0x700}}, CAN_ERR_BUSOFF, false};
  Pair p = make_pair({}, filtering);
  CanFrame ext = data_frame(0x1FF, 0);
  ext.extended = true;
  CanFrame busoff;
  busoff.error = true;
  busoff.id = CAN_ERR_BUSOFF;
  busoff.len = CAN_ERR_DLC;
  CanFrame ack = busoff;
  ack.id = CAN_ERR_ACK;
  for (const CanFrame& f : {data_frame(0x223, 1), data_frame(0x123, 1), ext, ack, busoff})
    ASSERT_TRUE(p.a->send(f).ok());
  std::vector<std::uint32_t> ids;
  for (;;) {
    auto got = p.b->receive(Timestamp::now() + 100ms);
    ASSERT_TRUE(got.ok());
    if (!got->has_value()) break;
    ids.push_back((*got)->frame.id);
  }
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x123, 0x1FF, CAN_ERR_BUSOFF}));
  EXPECT_EQ(p.b->counters().filtered, 2u);  // 0x223 and the ACK error
}

TEST(FdCanChannel, ClassicChannelRefusesFdFramesBothWays) {
  FdCanChannelOptions fd_on;
  fd_on.fd_frames = true;
  Pair p = make_pair(fd_on, {});
  Status s = p.b->send(data_frame(0x1, 12, true));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("fd_frames"), std::string::npos) << s.error().message;
  ASSERT_TRUE(p.a->send(data_frame(0x1, 12, true)).ok());
  auto got = p.b->receive(Timestamp::now() + 50ms);
  ASSERT_TRUE(got.ok());
  EXPECT_FALSE(got->has_value());
  EXPECT_EQ(p.b->counters().filtered, 1u);
}

TEST(FdCanChannel, RefusesInvalidFramesByField) {
  Pair p = make_pair();
  Status s = p.a->send(data_frame(0x800, 0));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("11 bits"), std::string::npos);
  EXPECT_EQ(s.error().source, "socketpair a");
  EXPECT_EQ(p.a->counters().sent, 0u);
}

TEST(SocketCan, OpeningSaysWhatIsMissing) {
  SocketCanOptions options;
  options.interface = "seamtrack-can-no-such-if";
  EXPECT_FALSE(options.validate().ok());  // longer than IFNAMSIZ - 1
  options.interface = "stnosuch0";
  ASSERT_TRUE(SocketCanOptions{}.validate().ok());
  auto channel = open_socketcan(options);
  ASSERT_FALSE(channel.ok());
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (probe < 0 && errno == EAFNOSUPPORT) {
    EXPECT_EQ(channel.error().code, ErrorCode::unavailable);
    EXPECT_NE(channel.error().message.find("this kernel has no SocketCAN (CONFIG_CAN"),
              std::string::npos)
        << channel.error().message;
    EXPECT_NE(channel.error().message.find("slcan"), std::string::npos);
  } else {
    if (probe >= 0) ::close(probe);
    EXPECT_EQ(channel.error().code, ErrorCode::not_found);
    EXPECT_NE(channel.error().message.find("stnosuch0"), std::string::npos);
  }
  EXPECT_EQ(channel.error().source, "socketcan stnosuch0");
}

}  // namespace
}  // namespace seamtrack::io
