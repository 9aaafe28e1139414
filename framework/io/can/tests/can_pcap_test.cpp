// The pcap writer: the byte layout by hand, and a capture of both directions decoded by tshark
// (Wireshark's own SocketCAN and CANopen dissectors), the independent reader of our files.
#include <linux/can.h>
#include <linux/can/error.h>
#include <stdio.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "seamtrack/io/can_pcap.hpp"
#include "seamtrack/io/socketcan.hpp"

namespace seamtrack::io {
namespace {

using namespace std::chrono_literals;

CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  return CanFrame::data_frame(id, bytes, extended);
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         fmt::format("seamtrack-can-{}-{}", ::getpid(), name);
}

std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Runs a shell command, returning its standard output (stderr goes to /dev/null: tshark warns
// about running as root there).
std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen((command + " 2>/dev/null").c_str(), "r");
  if (!p) return out;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, p)) out.append(buffer, n);
  ::pclose(p);
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(CanPcap, FileHeaderIsClassicPcapWithNanosecondsAndLinktype227) {
  const std::vector<std::uint8_t> h = encode_pcap_file_header();
  const std::vector<std::uint8_t> expected{0x4D, 0x3C, 0xB2, 0xA1, 2,  0, 4, 0, 0,   0, 0, 0,
                                           0,    0,    0,    0,    72, 0, 0, 0, 227, 0, 0, 0};
  EXPECT_EQ(h, expected);
}

TEST(CanPcap, RecordCarriesTheIdBigEndianWithFlags) {
  auto r = encode_pcap_can_record(frame(0x18FF1234, {0xDE, 0xAD}, true), 1'700'000'000'123'456'789);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 16u + 16u);
  const std::uint8_t* rec = r->data();
  std::uint32_t sec = 0, nsec = 0, incl = 0, orig = 0;
  std::memcpy(&sec, rec, 4);
  std::memcpy(&nsec, rec + 4, 4);
  std::memcpy(&incl, rec + 8, 4);
  std::memcpy(&orig, rec + 12, 4);
  EXPECT_EQ(sec, 1'700'000'000u);
  EXPECT_EQ(nsec, 123'456'789u);
  EXPECT_EQ(incl, 16u);
  EXPECT_EQ(orig, 16u);
  const std::vector<std::uint8_t> pseudo(rec + 16, rec + 32);
  const std::vector<std::uint8_t> expected{0x98, 0xFF, 0x12, 0x34, 2, 0, 0, 0,
                                           0xDE, 0xAD, 0,    0,    0, 0, 0, 0};
  EXPECT_EQ(pseudo, expected);

  CanFrame fd = frame(0x7AB, {});
  fd.fd = true;
  fd.bitrate_switch = true;
  fd.len = 12;
  auto f = encode_pcap_can_record(fd, 0);
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->size(), 16u + 72u);
  EXPECT_EQ((*f)[16 + 3], 0xAB);
  EXPECT_EQ((*f)[16 + 4], 12);
  EXPECT_EQ((*f)[16 + 5], CANFD_FDF | CANFD_BRS);
  EXPECT_FALSE(encode_pcap_can_record(frame(0x800, {}), 0).ok());
}

TEST(CanPcap, WriterNamesAnUnwritablePath) {
  auto w = CanPcapWriter::create("/nonexistent-dir/can.pcap");
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().source, "/nonexistent-dir/can.pcap");
}

struct CapturedPair {
  CapturedPair(const std::filesystem::path& path) {
    int fds[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds), 0);
    FdCanChannelOptions o;
    o.fd_frames = true;
    o.description = "host";
    auto host = FdCanChannel::adopt(fds[0], o);
    o.description = "head";
    head = std::move(FdCanChannel::adopt(fds[1], o)).value();
    auto writer = CanPcapWriter::create(path);
    EXPECT_TRUE(writer.ok());
    captured =
        std::make_unique<CapturingCanChannel>(std::move(host).value(), std::move(writer).value());
  }
  std::unique_ptr<FdCanChannel> head;
  std::unique_ptr<CapturingCanChannel> captured;
};

TEST(CapturingCanChannel, RecordsBothDirectionsEachFlushedAtOnce) {
  const auto path = temp_path("both.pcap");
  {
    CapturedPair p(path);
    ASSERT_TRUE(p.captured->send(frame(0x000, {0x01, 0x21})).ok());
    EXPECT_EQ(read_file(path).size(), 24u + 32u);  // on disk before the next frame
    ASSERT_TRUE(p.head->send(frame(0x721, {0x05})).ok());
    auto got = p.captured->receive(Timestamp::now() + 1s);
    ASSERT_TRUE(got.ok() && got->has_value());
    EXPECT_EQ(read_file(path).size(), 24u + 2 * 32u);
    EXPECT_EQ(p.captured->capture_failures(), 0u);
    EXPECT_NE(p.captured->describe().find("host (captured to "), std::string::npos);
    // A frame the inner channel refuses is not captured.
    EXPECT_FALSE(p.captured->send(frame(0x800, {})).ok());
    EXPECT_EQ(read_file(path).size(), 24u + 2 * 32u);
  }
  std::filesystem::remove(path);
}

bool have_tshark() {
  return ::system("command -v tshark >/dev/null 2>&1") == 0;
}

TEST(CapturingCanChannel, TsharkDecodesTheCapture) {
  if (!have_tshark()) GTEST_SKIP() << "tshark is not installed (scripts/setup installs it)";
  const auto path = temp_path("tshark.pcap");
  const std::int64_t wall_before = std::chrono::duration_cast<std::chrono::seconds>(
                                       std::chrono::system_clock::now().time_since_epoch())
                                       .count();
  {
    CapturedPair p(path);
    CanFrame rtr = frame(0x321, {});
    rtr.remote = true;
    rtr.len = 2;
    CanFrame fd = frame(0x7AB, {});
    fd.fd = true;
    fd.bitrate_switch = true;
    fd.len = 12;
    for (int i = 0; i < 12; ++i) fd.data[i] = static_cast<std::uint8_t>(i);
    CanFrame busoff;
    busoff.error = true;
    busoff.id = CAN_ERR_BUSOFF;
    busoff.len = CAN_ERR_DLC;
    // host -> head: NMT start node 0x21, SDO download 0x2000.00 = 1; then extended, remote, FD.
    for (const CanFrame& f : {frame(0x000, {0x01, 0x21}),
                              frame(0x621, {0x2F, 0x00, 0x20, 0x00, 0x01, 0x00, 0x00, 0x00}),
                              frame(0x18FF1234, {0xDE, 0xAD}, true), rtr, fd})
      ASSERT_TRUE(p.captured->send(f).ok());
    // head -> host: heartbeat operational, TPDO1, an error frame.
    for (const CanFrame& f : {frame(0x721, {0x05}), frame(0x1A1, {0x01, 0x00, 0xE8, 0x03}), busoff})
      ASSERT_TRUE(p.head->send(f).ok());
    for (int i = 0; i < 3; ++i) {
      auto got = p.captured->receive(Timestamp::now() + 1s);
      ASSERT_TRUE(got.ok() && got->has_value());
    }
  }
  const std::string fields =
      run("tshark -r " + path.string() +
          " --disable-protocol autosar-nm -T fields -E separator=, -e frame.time_epoch -e can.id "
          "-e can.len -e can.flags.xtd"
          " -e can.flags.rtr -e can.flags.err -e can.err.busoff -e canfd.flags.brs -e data.data");
  const auto rows = lines_of(fields);
  ASSERT_EQ(rows.size(), 8u) << fields;
  // time, id, len, xtd, rtr, err, busoff, brs, data; tshark prints can.id in decimal. AUTOSAR NM's
  // heuristic would take the NMT frame's payload, so it is switched off.
  auto columns = [](const std::string& row) {
    std::vector<std::string> c;
    std::stringstream in(row);
    for (std::string x; std::getline(in, x, ',');) c.push_back(x);
    c.resize(9);
    return c;
  };
  const std::vector<std::vector<std::string>> expected{
      {"0", "2", "0", "0", "0", "", "", "0121"},
      {"1569", "8", "0", "0", "0", "", "", "2f00200001000000"},
      {"419369524", "2", "1", "0", "0", "", "", "dead"},
      {"801", "2", "0", "1", "0", "", "", "0000"},  // tshark shows a remote frame's zero padding
      {"1963", "12", "0", "", "", "", "1", "000102030405060708090a0b"},  // FD: no RTR, no ERR
      {"1825", "1", "0", "0", "0", "", "", "05"},
      {"417", "4", "0", "0", "0", "", "", "0100e803"},
      {"", "8", "", "", "1", "1", "", ""},  // an error frame: class bits, no identifier
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    auto c = columns(rows[i]);
    const std::int64_t t = std::stoll(c[0].empty() ? "0" : c[0]);
    EXPECT_GE(t, wall_before - 1) << rows[i];
    EXPECT_LE(t, wall_before + 10) << rows[i];
    const std::vector<std::string> got(c.begin() + 1, c.end());
    EXPECT_EQ(got, expected[i]) << "frame " << i + 1 << ": " << rows[i];
  }

  // The CANopen dissector (Decode As, since the heuristic AUTOSAR NM one would take the NMT frame).
  const std::string canopen = run("tshark -r " + path.string() +
                                  " -d can.subdissector,canopen -T fields -E separator=,"
                                  " -e canopen.function_code -e canopen.node_id"
                                  " -e canopen.sdo.main_idx -e canopen.sdo.sub_idx");
  const auto co = lines_of(canopen);
  ASSERT_GE(co.size(), 2u) << canopen;
  EXPECT_EQ(co[1], "0x0000000c,0x00000021,0x2000,0x00") << canopen;  // SDO rx to node 0x21
  EXPECT_NE(co[5].find("0x0000000e,0x00000021"), std::string::npos)
      << canopen;  // NMT error control
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace seamtrack::io
