// Deterministic fuzz-style checks: seeded random input to every decoder and to both channels,
// bounded so that the whole file runs in well under a second. Nothing may crash, every rejected
// input is counted, and whatever is accepted survives a round trip through the encoder.
#include <sys/socket.h>
#include <unistd.h>

#include <random>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "seamtrack/io/can_codec.hpp"
#include "seamtrack/io/slcan.hpp"
#include "seamtrack/io/socketcan.hpp"

namespace seamtrack::io {
namespace {

using namespace std::chrono_literals;

std::vector<std::uint8_t> random_bytes(std::mt19937& rng, std::size_t n) {
  std::vector<std::uint8_t> out(n);
  for (auto& b : out) b = static_cast<std::uint8_t>(rng());
  return out;
}

TEST(CanFuzz, SocketCanDecoderRejectsOrRoundTrips) {
  std::mt19937 rng(20261217);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    // Mostly the two record sizes (with random flags and lengths), sometimes anything up to 80.
    const std::size_t sizes[] = {kCanRecordSize, kCanFdRecordSize, rng() % 81};
    auto bytes = random_bytes(rng, sizes[rng() % 3]);
    if (bytes.size() > 4 && rng() % 2) bytes[4] %= 65;    // plausible lengths more often
    if (bytes.size() > 3 && rng() % 2) bytes[3] &= 0x80;  // and fewer stray id bits
    auto f = decode_socketcan(bytes);
    if (!f) {
      EXPECT_FALSE(f.error().message.empty());
      continue;
    }
    ++accepted;
    auto again = encode_socketcan(*f);
    ASSERT_TRUE(again.ok()) << again.error().message;
    auto back = decode_socketcan(*again);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, *f);
  }
  EXPECT_GT(accepted, 300);  // the generator reaches the accepting paths too
}

TEST(CanFuzz, SlcanDecoderRejectsOrRoundTrips) {
  std::mt19937 rng(7);
  const std::string alphabet = "tTrRdDbBzZFVNes0123456789ABCDEFabcdefxX \x01\x7f";
  int frames = 0;
  for (int i = 0; i < 20000; ++i) {
    // A valid line (random frame kind, id, length, data) with a few random edits.
    CanFrame f;
    f.extended = rng() % 2;
    f.fd = rng() % 4 == 0;
    f.remote = !f.fd && rng() % 4 == 0;
    f.bitrate_switch = f.fd && rng() % 2;
    f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? kCanExtendedIdMax : kCanStandardIdMax);
    f.len = f.fd ? *can_fd_dlc_to_length(rng() % 16) : static_cast<std::uint8_t>(rng() % 9);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
    std::string line = *encode_slcan_frame(f);
    line.pop_back();                                                     // the CR
    if (rng() % 3 == 0) line += fmt::format("{:04X}", rng() % 0x10000);  // a Z1 timestamp
    for (int edits = rng() % 3; edits > 0; --edits) {
      const std::size_t at = rng() % (line.size() + 1);
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0:
          line.insert(at, 1, c);
          break;
        case 1:
          if (at < line.size()) line[at] = c;
          break;
        default:
          if (at < line.size()) line.erase(at, 1);
          break;
      }
    }
    auto m = decode_slcan_line(line);
    if (!m || m->kind != SlcanMessage::Kind::frame) continue;
    ++frames;
    auto text = encode_slcan_frame(m->frame);
    ASSERT_TRUE(text.ok()) << line << ": " << text.error().message;
    auto back = decode_slcan_line(std::string_view(*text).substr(0, text->size() - 1));
    ASSERT_TRUE(back.ok()) << *text;
    EXPECT_EQ(back->frame, m->frame) << line;
  }
  EXPECT_GT(frames, 2000);
}

TEST(CanFuzz, SlcanAssemblerNeverHoldsMoreThanALine) {
  std::mt19937 rng(11);
  SlcanLineAssembler a;
  std::size_t tokens = 0;
  for (int i = 0; i < 2000; ++i) {
    auto bytes = random_bytes(rng, rng() % 300);
    for (auto& b : bytes)
      if (rng() % 50 == 0) b = '\r';
    a.feed(bytes);
    EXPECT_LE(a.pending(), SlcanLineAssembler::kMaxLine);
    while (auto t = a.next()) {
      ++tokens;
      EXPECT_LE(t->line.size(), SlcanLineAssembler::kMaxLine);
      (void)decode_slcan_line(t->line);
    }
  }
  EXPECT_GT(tokens, 1000u);
}

TEST(CanFuzz, FdChannelCountsEveryRandomRecord) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds), 0);
  FdCanChannelOptions options;
  options.fd_frames = true;
  auto channel = std::move(FdCanChannel::adopt(fds[1], options)).value();
  std::mt19937 rng(3);
  // In batches: an AF_UNIX sender blocks once the receive queue holds about 200 kB of buffers.
  constexpr int kBatches = 10, kBatch = 40, kRecords = kBatches * kBatch;
  for (int batch = 0; batch < kBatches; ++batch) {
    for (int i = 0; i < kBatch; ++i) {
      const std::size_t sizes[] = {kCanRecordSize, kCanFdRecordSize, 1 + rng() % 100};
      auto bytes = random_bytes(rng, sizes[rng() % 3]);
      ASSERT_EQ(::send(fds[0], bytes.data(), bytes.size(), 0), static_cast<ssize_t>(bytes.size()));
    }
    for (;;) {
      auto got = channel->receive(Timestamp::now() + 20ms);
      ASSERT_TRUE(got.ok()) << got.error().what();
      if (!got->has_value()) break;
    }
  }
  const CanChannelCounters c = channel->counters();
  EXPECT_EQ(c.received + c.malformed + c.filtered, static_cast<std::uint64_t>(kRecords));
  EXPECT_GT(c.malformed, 0u);
  ::close(fds[0]);
}

TEST(CanFuzz, SlcanChannelSurvivesGarbageAndStillReadsTheNextFrame) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds), 0);
  SlcanOptions options;
  options.device = "socketpair";
  auto channel = std::move(SlcanChannel::adopt(fds[1], options)).value();
  std::mt19937 rng(5);
  for (int round = 0; round < 20; ++round) {
    auto garbage = random_bytes(rng, 1 + rng() % 500);
    ASSERT_EQ(::write(fds[0], garbage.data(), garbage.size()),
              static_cast<ssize_t>(garbage.size()));
    const std::string sentinel = fmt::format("\rt7{:02X}1{:02X}\r", round, round);
    ASSERT_EQ(::write(fds[0], sentinel.data(), sentinel.size()),
              static_cast<ssize_t>(sentinel.size()));
    bool found = false;
    for (;;) {
      auto got = channel->receive(Timestamp::now() + 200ms);
      ASSERT_TRUE(got.ok()) << got.error().what();
      ASSERT_TRUE(got->has_value()) << "round " << round << ": the sentinel frame never came";
      if ((*got)->frame.id == 0x700u + round && (*got)->frame.len == 1) {
        found = true;
        break;
      }
    }
    EXPECT_TRUE(found);
  }
  EXPECT_GT(channel->counters().malformed, 10u);
  ::close(fds[0]);
  // A socket whose peer is gone: EPIPE reported, no SIGPIPE (here, nor in the destructor's C).
  Status s = channel->send(CanFrame{});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::unavailable);
}

}  // namespace
}  // namespace seamtrack::io
