// slcan: the codec (the byte strings are those python-can 4.1 and the Lawicel documents show, see
// shared/reference/io.md §1b), the line assembler against garbage and partial reads, and
// SlcanChannel end to end over a pty against a small fake adapter on the master side.
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "seamtrack/io/can_codec.hpp"
#include "seamtrack/io/slcan.hpp"

namespace seamtrack::io {
namespace {

using namespace std::chrono_literals;

CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  return CanFrame::data_frame(id, bytes, extended);
}

TEST(SlcanBitrates, TablesAgreeExceptOnS7) {
  const std::uint32_t common[] = {10000,  20000,  50000, 100000,  125000,
                                  250000, 500000, 0,     1000000, 83300};
  for (char code = '0'; code <= '9'; ++code) {
    const std::uint32_t expected = common[code - '0'];
    if (expected == 0) continue;
    EXPECT_EQ(slcan_bitrate(code), expected);
    EXPECT_EQ(slcan_bitrate(code, SlcanBitrateTable::canable), expected);
    EXPECT_EQ(slcan_bitrate_code(expected), code);
  }
  EXPECT_EQ(slcan_bitrate('7'), 800000u);  // Lawicel, CanHacker, the Linux driver
  EXPECT_EQ(slcan_bitrate('7', SlcanBitrateTable::canable), 750000u);  // CANable 2.0, python-can
  EXPECT_FALSE(slcan_bitrate_code(750000));
  EXPECT_EQ(*encode_slcan_bitrate(500000), "S6\r");
  EXPECT_EQ(*encode_slcan_bitrate(750000, SlcanBitrateTable::canable), "S7\r");
  auto bad = encode_slcan_bitrate(333000);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("333000"), std::string::npos);
  EXPECT_NE(bad.error().message.find("800000"), std::string::npos) << bad.error().message;
  EXPECT_FALSE(slcan_bitrate('A'));
}

TEST(SlcanCodec, EncodesAsLawicelAndPythonCanDo) {
  EXPECT_EQ(*encode_slcan_frame(frame(0x123, {0x11, 0x22, 0x33})), "t1233112233\r");
  EXPECT_EQ(*encode_slcan_frame(frame(0x18FF1234, {0xDE, 0xAD}, true)), "T18FF12342DEAD\r");
  EXPECT_EQ(*encode_slcan_frame(frame(0x7FF, {})), "t7FF0\r");
  CanFrame rtr = frame(0x321, {});
  rtr.remote = true;
  rtr.len = 2;
  EXPECT_EQ(*encode_slcan_frame(rtr), "r3212\r");
  rtr.extended = true;
  EXPECT_EQ(*encode_slcan_frame(rtr), "R000003212\r");
  CanFrame fd = frame(0x7AB, {});
  fd.fd = true;
  fd.len = 12;
  EXPECT_EQ(*encode_slcan_frame(fd), "d7AB9000000000000000000000000\r");
  fd.bitrate_switch = true;
  fd.extended = true;
  fd.len = 0;
  EXPECT_EQ(*encode_slcan_frame(fd), "B000007AB0\r");

  CanFrame err;
  err.error = true;
  EXPECT_FALSE(encode_slcan_frame(err).ok());
  fd.error_state_indicator = true;
  EXPECT_FALSE(encode_slcan_frame(fd).ok());
  EXPECT_FALSE(encode_slcan_frame(frame(0x800, {})).ok());
}

TEST(SlcanCodec, DecodesFramesWithAndWithoutTimestamps) {
  auto m = decode_slcan_line("t4563112233");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->kind, SlcanMessage::Kind::frame);
  EXPECT_EQ(m->frame, frame(0x456, {0x11, 0x22, 0x33}));
  EXPECT_FALSE(m->device_timestamp);

  m = decode_slcan_line("t1232AA55EA5F");  // Z1: 4 hex digits of ms after the data
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->frame, frame(0x123, {0xAA, 0x55}));
  EXPECT_EQ(m->device_timestamp, 0xEA5Fu);

  m = decode_slcan_line("T18ff12342dead0001e240");  // lower-case hex, an 8-digit (Z2) timestamp
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->frame, frame(0x18FF1234, {0xDE, 0xAD}, true));
  EXPECT_EQ(m->device_timestamp, 0x0001E240u);

  m = decode_slcan_line("r3212");
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->frame.remote);
  EXPECT_EQ(m->frame.len, 2);
  m = decode_slcan_line("R1234567880001");
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->frame.remote && m->frame.extended);
  EXPECT_EQ(m->frame.id, 0x12345678u);
  EXPECT_EQ(m->device_timestamp, 0x0001u);

  m = decode_slcan_line("b1239" + std::string(24, 'A'));
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_TRUE(m->frame.fd && m->frame.bitrate_switch);
  EXPECT_EQ(m->frame.len, 12);
  EXPECT_EQ(m->frame.data[11], 0xAA);
}

TEST(SlcanCodec, DecodesRepliesAndReports) {
  using Kind = SlcanMessage::Kind;
  EXPECT_EQ(decode_slcan_line("")->kind, Kind::ok);
  EXPECT_EQ(decode_slcan_line("z")->kind, Kind::transmit_ack);
  EXPECT_EQ(decode_slcan_line("Z")->kind, Kind::transmit_ack);
  EXPECT_EQ(decode_slcan_line("F00")->kind, Kind::status_flags);
  EXPECT_EQ(decode_slcan_line("V1013")->kind, Kind::version);
  EXPECT_EQ(decode_slcan_line("V1013")->text, "1013");
  EXPECT_EQ(decode_slcan_line("NA123")->kind, Kind::serial_number);
  EXPECT_EQ(decode_slcan_line("e1a")->kind, Kind::bus_error);
  EXPECT_EQ(decode_slcan_line("sa057033")->kind, Kind::bus_state);
}

TEST(SlcanCodec, RefusesMalformedLinesByRule) {
  const std::pair<const char*, const char*> cases[] = {
      {"t8000", "does not fit in 11 bits"},
      {"T200000000", "does not fit in 29 bits"},
      {"t1239", "DLC 9 exceeds 8"},
      {"t12331122", "needs 6 data digits, there are 4"},
      {"t1231GG", "data byte 0 is not hex"},
      {"t12", "too short"},
      {"tXYZ1", "identifier is not hex"},
      {"t123011", "2 characters after the frame"},
      {"t1230112233", "6 characters after the frame"},
      {"q", "not an slcan PDU"},
      {"z1", "alone"},
      {"F0", "two hex digits"},
      {"sx", "state report"},
  };
  for (const auto& [line, rule] : cases) {
    auto m = decode_slcan_line(line);
    ASSERT_FALSE(m.ok()) << line;
    EXPECT_NE(m.error().message.find(rule), std::string::npos) << line << ": " << m.error().message;
  }
  auto m = decode_slcan_line(std::string("t12\x01\xff", 5));
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("\\x01\\xFF"), std::string::npos) << m.error().message;
}

TEST(SlcanCodec, ErrorAndStateReportsAreErrorFramesAsTheLinuxDriverMakesThem) {
  auto m = decode_slcan_line("e1a");  // ACK error
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_TRUE(m->frame.error);
  EXPECT_EQ(m->frame.id, CAN_ERR_ACK);
  EXPECT_EQ(m->frame.len, CAN_ERR_DLC);
  m = decode_slcan_line("e3bcO");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->frame.id, CAN_ERR_PROT | CAN_ERR_CRTL);
  EXPECT_EQ(m->frame.data[2], CAN_ERR_PROT_BIT0);
  EXPECT_EQ(m->frame.data[3], CAN_ERR_PROT_LOC_CRC_SEQ);
  EXPECT_EQ(m->frame.data[1], CAN_ERR_CRTL_TX_OVERFLOW);
  m = decode_slcan_line("sp130033");  // error passive, rx 130, tx 33
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->frame.id, CAN_ERR_CRTL | CAN_ERR_CNT);
  EXPECT_EQ(m->frame.data[1], CAN_ERR_CRTL_RX_PASSIVE);
  EXPECT_EQ(m->frame.data[6], 33);
  EXPECT_EQ(m->frame.data[7], 130);
  m = decode_slcan_line("sb");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->frame.id, CAN_ERR_BUSOFF);
  m = decode_slcan_line("sa");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->frame.data[1], CAN_ERR_CRTL_ACTIVE);
  EXPECT_TRUE(validate(m->frame).ok());
  for (const char* bad : {"e", "e2a", "e1x", "sw12", "sw999000"})
    EXPECT_FALSE(decode_slcan_line(bad).ok()) << bad;
}

std::vector<SlcanLineAssembler::Token> drain(SlcanLineAssembler& a) {
  std::vector<SlcanLineAssembler::Token> out;
  while (auto t = a.next()) out.push_back(*t);
  return out;
}

TEST(SlcanLineAssembler, ReassemblesPartialReadsByteByByte) {
  const std::string stream = "t1233112233\rz\r\n\aT18FF12342DEAD\r";
  SlcanLineAssembler a;
  for (const char c : stream) a.feed(std::string_view(&c, 1));
  auto tokens = drain(a);
  using Kind = SlcanLineAssembler::Token::Kind;
  ASSERT_EQ(tokens.size(), 4u);
  EXPECT_EQ(tokens[0].line, "t1233112233");
  EXPECT_EQ(tokens[1].line, "z");
  EXPECT_EQ(tokens[2].kind, Kind::bel);
  EXPECT_EQ(tokens[3].line, "T18FF12342DEAD");
  EXPECT_EQ(a.pending(), 0u);
}

TEST(SlcanLineAssembler, BelEndsAPendingLineAndOverlongLinesAreDroppedOnce) {
  SlcanLineAssembler a;
  a.feed("t12\a");
  a.feed(std::string(1000, 'x'));
  EXPECT_LE(a.pending(), SlcanLineAssembler::kMaxLine);
  a.feed("yyy\rt1230\r");
  auto tokens = drain(a);
  using Kind = SlcanLineAssembler::Token::Kind;
  ASSERT_EQ(tokens.size(), 4u);
  EXPECT_EQ(tokens[0].line, "t12");
  EXPECT_EQ(tokens[1].kind, Kind::bel);
  EXPECT_EQ(tokens[2].kind, Kind::overlong);
  EXPECT_EQ(tokens[3].line, "t1230");
}

// --- over a pty ----------------------------------------------------------------------------------

// The adapter's side of a pty: answers commands as a Lawicel device does (CR, z/Z, BEL for what it
// refuses), keeps the frames it was sent, and writes what the test asks it to.
class FakeAdapter {
 public:
  FakeAdapter() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    EXPECT_GE(master_, 0);
    EXPECT_EQ(::grantpt(master_), 0);
    EXPECT_EQ(::unlockpt(master_), 0);
    slave_path_ = ::ptsname(master_);
    thread_ = std::thread([this] { run(); });
  }
  ~FakeAdapter() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (master_ >= 0) ::close(master_);
  }
  const std::string& slave_path() const { return slave_path_; }
  void refuse(char command) { refused_ = command; }
  void stay_silent() { silent_ = true; }
  void write(std::string_view bytes) {
    std::lock_guard held(mutex_);
    (void)!::write(master_, bytes.data(), bytes.size());
  }
  std::vector<std::string> lines() {
    std::lock_guard held(mutex_);
    return lines_;
  }
  void hang_up() {
    stop_ = true;
    thread_.join();
    ::close(master_);
    master_ = -1;
  }

 private:
  void run() {
    SlcanLineAssembler assembler;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0 || !(p.revents & POLLIN)) continue;
      char buffer[256];
      const ssize_t n = ::read(master_, buffer, sizeof buffer);
      if (n <= 0) continue;
      assembler.feed(std::string_view(buffer, static_cast<std::size_t>(n)));
      while (auto t = assembler.next()) {
        if (t->kind != SlcanLineAssembler::Token::Kind::line || t->line.empty()) continue;
        {
          std::lock_guard held(mutex_);
          lines_.push_back(t->line);
        }
        if (silent_) continue;
        const char c = t->line[0];
        if (c == refused_)
          write("\a");
        else if (c == 't')
          write("z\r");
        else if (c == 'T')
          write("Z\r");
        else if (std::string_view("CSOLrR").find(c) != std::string_view::npos)
          write("\r");
        else
          write("\a");
      }
    }
  }

  int master_ = -1;
  std::string slave_path_;
  std::atomic<bool> stop_{false};
  std::atomic<char> refused_{0};
  std::atomic<bool> silent_{false};
  std::mutex mutex_;
  std::vector<std::string> lines_;
  std::thread thread_;
};

SlcanOptions options_for(const FakeAdapter& adapter) {
  SlcanOptions o;
  o.device = adapter.slave_path();
  o.bitrate = 250000;
  o.reply_timeout = 300ms;
  return o;
}

TEST(SlcanOptions, DefaultsNeedOnlyADevice) {
  SlcanOptions o;
  EXPECT_FALSE(o.validate().ok());
  o.device = "/dev/ttyACM0";
  EXPECT_TRUE(o.validate().ok());
  o.bitrate = 750000;
  EXPECT_FALSE(o.validate().ok());
  o.table = SlcanBitrateTable::canable;
  EXPECT_TRUE(o.validate().ok());
  o.serial_baud = 12345;
  EXPECT_NE(o.validate().error().message.find("serial_baud 12345"), std::string::npos);
}

TEST(SlcanChannel, OpensSendsAndReceivesOverAPty) {
  FakeAdapter adapter;
  auto opened = open_slcan(options_for(adapter));
  ASSERT_TRUE(opened.ok()) << opened.error().what();
  SlcanChannel& channel = **opened;
  EXPECT_EQ(channel.describe(), "slcan " + adapter.slave_path() + " @ 250 kbit/s");
  EXPECT_EQ(adapter.lines(), (std::vector<std::string>{"C", "S5", "O"}));

  // Frames from the bus, with garbage, a timestamp, and a line split across writes.
  adapter.write("t4563112233\r");
  adapter.write("\x01garbage\rt7FF0");
  std::this_thread::sleep_for(5ms);
  adapter.write("\rt1232AA55EA5F\rq\r\a");
  const Timestamp before = Timestamp::now();
  std::vector<CanFrame> got;
  while (got.size() < 3) {
    auto r = channel.receive(Timestamp::now() + 1s);
    ASSERT_TRUE(r.ok()) << r.error().what();
    ASSERT_TRUE(r->has_value());
    EXPECT_GE((*r)->time, before - 1s);
    EXPECT_LE((*r)->time, Timestamp::now());
    got.push_back((*r)->frame);
  }
  EXPECT_EQ(got, (std::vector<CanFrame>{frame(0x456, {0x11, 0x22, 0x33}), frame(0x7FF, {}),
                                        frame(0x123, {0xAA, 0x55})}));
  // Sent after the bus frames, so that the adapter's z/Z cannot land inside a split line.
  ASSERT_TRUE(channel.send(frame(0x123, {0x11, 0x22, 0x33})).ok());
  ASSERT_TRUE(channel.send(frame(0x18FF1234, {0xDE, 0xAD}, true)).ok());
  auto none = channel.receive(Timestamp::now() + 50ms);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  EXPECT_EQ(channel.counters().sent, 2u);
  EXPECT_EQ(channel.counters().received, 3u);
  EXPECT_EQ(channel.counters().malformed, 2u);  // "\x01garbage" and "q"
  EXPECT_EQ(channel.slcan_counters().transmit_acks, 2u);
  EXPECT_EQ(channel.slcan_counters().error_replies, 1u);
  const auto lines = adapter.lines();
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[3], "t1233112233");
  EXPECT_EQ(lines[4], "T18FF12342DEAD");
}

TEST(SlcanChannel, FiltersAndErrorMaskWorkAsOnACanRawSocket) {
  FakeAdapter adapter;
  SlcanOptions o = options_for(adapter);
  o.filters = {CanFilter::standard(0x721)};
  o.error_mask = CAN_ERR_BUSOFF;
  auto opened = open_slcan(o);
  ASSERT_TRUE(opened.ok()) << opened.error().what();
  adapter.write("t1230\re1a\rt72110F\rsb\rd7219" + std::string(24, '0') + "\r");
  std::vector<CanFrame> got;
  for (;;) {
    auto r = (*opened)->receive(Timestamp::now() + 100ms);
    ASSERT_TRUE(r.ok()) << r.error().what();
    if (!r->has_value()) break;
    got.push_back((*r)->frame);
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], frame(0x721, {0x0F}));
  EXPECT_TRUE(got[1].error);
  EXPECT_EQ(got[1].id, CAN_ERR_BUSOFF);
  // 0x123 (no filter), the ACK error (not in the mask), the FD frame (fd_frames off).
  EXPECT_EQ((*opened)->counters().filtered, 3u);
  EXPECT_EQ((*opened)->slcan_counters().status_reports, 2u);
}

TEST(SlcanChannel, OpenerNamesTheRefusedCommand) {
  FakeAdapter adapter;
  adapter.refuse('S');
  auto opened = open_slcan(options_for(adapter));
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.error().source, "slcan " + adapter.slave_path());
  EXPECT_NE(opened.error().message.find("refused `S5`"), std::string::npos)
      << opened.error().message;
}

TEST(SlcanChannel, OpenerReportsASilentAdapter) {
  FakeAdapter adapter;
  adapter.stay_silent();
  const Timestamp start = Timestamp::now();
  auto opened = open_slcan(options_for(adapter));
  ASSERT_FALSE(opened.ok());
  EXPECT_LT(Timestamp::now() - start, 2s);
  EXPECT_EQ(opened.error().code, ErrorCode::unavailable);
  EXPECT_NE(opened.error().message.find("no reply to `C` within 300 ms"), std::string::npos)
      << opened.error().message;
  SlcanOptions o = options_for(adapter);
  o.check_replies = false;
  EXPECT_TRUE(open_slcan(o).ok());
}

TEST(SlcanChannel, OpenerNamesAMissingDevice) {
  SlcanOptions o;
  o.device = "/dev/seamtrack-no-such-adapter";
  auto opened = open_slcan(o);
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.error().code, ErrorCode::not_found);
  EXPECT_NE(opened.error().what().find("/dev/seamtrack-no-such-adapter"), std::string::npos);
}

TEST(SlcanChannel, ReportsAVanishedAdapterAsUnavailable) {
  FakeAdapter adapter;
  auto opened = open_slcan(options_for(adapter));
  ASSERT_TRUE(opened.ok()) << opened.error().what();
  adapter.hang_up();
  auto r = (*opened)->receive(Timestamp::now() + 1s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::unavailable);
  EXPECT_NE(r.error().what().find("gone"), std::string::npos) << r.error().what();
}

// --- against python-can's slcan interface, an implementation of its own --------------------------

// A frame as slcan_python_peer.py prints python-can's Message.
std::string as_python_prints(const CanFrame& f) {
  std::string data;
  if (!f.remote)
    for (const std::uint8_t b : f.payload()) data += fmt::format("{:02X}", b);
  return fmt::format("id=0x{:X} ext={} rtr={} dlc={} data={}", f.id, int{f.extended}, int{f.remote},
                     f.len, data);
}

TEST(SlcanAgainstPythonCan, BothDirectionsAndTheS7Divergence) {
  const std::string python = SEAMTRACK_CAN_PYTHON3;
  if (::system((python + " -c 'import can, serial' >/dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << python << " cannot import python-can (python3-can) and pyserial "
                 << "(python3-serial); scripts/setup installs them";
  FakeAdapter adapter;  // python-can is the host; we are the adapter on the pty master
  const std::vector<CanFrame> to_python{frame(0x456, {0x11, 0x22, 0x33}),
                                        frame(0x1FFFFFFF, {1, 2, 3, 4, 5, 6, 7, 8}, true),
                                        frame(0x000, {}), frame(0x7FF, {0xA5})};
  const std::string command =
      fmt::format("timeout 20 {} {} {} 750000 {}", python, SEAMTRACK_CAN_SLCAN_PEER,
                  adapter.slave_path(), to_python.size());
  FILE* peer = ::popen(command.c_str(), "r");
  ASSERT_NE(peer, nullptr);
  std::vector<std::string> sent, received;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, peer)) {
    std::string line(buffer);
    if (!line.empty() && line.back() == '\n') line.pop_back();
    if (line == "ready") {
      for (const CanFrame& f : to_python) adapter.write(*encode_slcan_frame(f));
    } else if (line.rfind("sent ", 0) == 0) {
      sent.push_back(line.substr(5));
    } else if (line.rfind("recv ", 0) == 0) {
      received.push_back(line.substr(5));
    } else {
      ADD_FAILURE() << "python-can peer: " << line;
    }
  }
  const int status = ::pclose(peer);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "peer status " << status;

  // What python-can wrote, decoded by us: the set-up, its six frames, and the C of shutdown().
  std::vector<std::string> lines;
  for (int i = 0; i < 100 && (lines = adapter.lines()).size() < sent.size() + 5; ++i)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(lines.size(), sent.size() + 5) << ::testing::PrintToString(lines);
  EXPECT_EQ(std::vector<std::string>(lines.begin(), lines.begin() + 4),
            (std::vector<std::string>{"C", "S7", "O", "O"}));
  EXPECT_EQ(lines.back(), "C");
  // python-can 4.1 means 750 kbit/s by S7: the CANable table, not Lawicel's 800.
  EXPECT_EQ(slcan_bitrate(lines[1][1], SlcanBitrateTable::canable), 750000u);
  EXPECT_EQ(slcan_bitrate(lines[1][1], SlcanBitrateTable::lawicel), 800000u);
  ASSERT_EQ(sent.size(), 6u);
  for (std::size_t i = 0; i < sent.size(); ++i) {
    auto m = decode_slcan_line(lines[4 + i]);
    ASSERT_TRUE(m.ok()) << m.error().message;
    EXPECT_EQ(as_python_prints(m->frame), sent[i]) << lines[4 + i];
    // and our encoder writes the very line python-can wrote
    EXPECT_EQ(*encode_slcan_frame(m->frame), lines[4 + i] + "\r");
  }
  // What we wrote, decoded by python-can.
  ASSERT_EQ(received.size(), to_python.size());
  for (std::size_t i = 0; i < to_python.size(); ++i)
    EXPECT_EQ(received[i], as_python_prints(to_python[i]));
}

}  // namespace
}  // namespace seamtrack::io
