// A second opinion on the frames: the client ⟷ emulator conversation written as a pcap
// (LINKTYPE_CAN_SOCKETCAN, 227; the identifier big-endian, shared/reference/io.md §5) and decoded
// by Wireshark's CANopen dissector, which must name every message as we mean it. Skipped without
// /usr/bin/tshark. The pcap writer here is the test's own; the plugin's is framework/io/can's.
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "head_client.hpp"
#include "head_emulator.hpp"
#include "memory_can_bus.hpp"

namespace seamtrack::laser_head {
namespace {

using namespace std::chrono_literals;
constexpr const char* kTshark = "/usr/bin/tshark";

template <class T>
void put(std::ofstream& out, T value) {  // native (little-endian) pcap header fields
  out.write(reinterpret_cast<const char*>(&value), sizeof value);
}

void write_pcap(const std::string& path, const std::vector<testing::LoggedFrame>& log) {
  std::ofstream out(path, std::ios::binary);
  put<std::uint32_t>(out, 0xA1B2C3D4);
  put<std::uint16_t>(out, 2);
  put<std::uint16_t>(out, 4);
  put<std::int32_t>(out, 0);
  put<std::uint32_t>(out, 0);
  put<std::uint32_t>(out, 65535);
  put<std::uint32_t>(out, 227);
  for (const auto& f : log) {
    if (f.lost) continue;
    const std::int64_t ns = f.time.ns();
    put<std::uint32_t>(out, static_cast<std::uint32_t>(ns / 1'000'000'000));
    put<std::uint32_t>(out, static_cast<std::uint32_t>(ns % 1'000'000'000 / 1000));
    put<std::uint32_t>(out, 16);
    put<std::uint32_t>(out, 16);
    const std::uint32_t id = f.frame.id;
    const char header[8] = {static_cast<char>(id >> 24),
                            static_cast<char>(id >> 16),
                            static_cast<char>(id >> 8),
                            static_cast<char>(id),
                            static_cast<char>(f.frame.len),
                            0,
                            0,
                            0};
    out.write(header, sizeof header);
    out.write(reinterpret_cast<const char*>(f.frame.data.data()), 8);
  }
}

// tshark's Info column and SDO index per frame.
std::vector<std::pair<std::string, std::string>> dissect(const std::string& path) {
  const std::string command = std::string(kTshark) + " -r " + path +
                              " -d can.subdissector,canopen -T fields -E separator=';' "
                              "-e canopen.sdo.main_idx -e _ws.col.Info 2>/dev/null";
  std::vector<std::pair<std::string, std::string>> out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char line[512];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    std::string s(line);
    if (!s.empty() && s.back() == '\n') s.pop_back();
    const auto semicolon = s.find(';');
    if (semicolon == std::string::npos) continue;
    out.emplace_back(s.substr(0, semicolon), s.substr(semicolon + 1));
  }
  ::pclose(pipe);
  return out;
}

TEST(LaserHeadWireshark, NamesEveryMessageOfTheConversation) {
  if (std::ifstream(kTshark).fail()) GTEST_SKIP() << kTshark << " is not installed";
  std::vector<testing::LoggedFrame> log;
  {
    testing::SteppedClock clock;
    testing::MemoryCanBus bus{clock};
    auto head = HeadEmulator::create(bus.head(), clock, {}).value();
    clock.on_step([&] { head->tick(); });
    auto client = HeadClient::create(bus.host(), clock, {}).value();
    ASSERT_TRUE(client->boot().ok());
    ASSERT_TRUE(client->set_laser_enabled(true).ok());
    ASSERT_FALSE(client->read({0x2100, 0}).ok());
    head->set_faults({.forced_temperature_celsius = 62.0});
    for (int i = 0; i < 5; ++i) {
      client->tick();
      clock.sleep_for(1ms);
    }
    client.reset();
    clock.on_step(nullptr);
    log = bus.log();
  }
  const std::string path = ::testing::TempDir() + "laser_head_conversation.pcap";
  write_pcap(path, log);
  const auto dissected = dissect(path);
  ASSERT_EQ(dissected.size(), log.size()) << "tshark read " << dissected.size() << " frames";

  std::map<std::string, int> seen;  // what tshark calls each kind of message
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto& [index, info] = dissected[i];
    const io::CanFrame& f = log[i].frame;
    SCOPED_TRACE("frame " + std::to_string(i + 1) + ": " + info);
    const unsigned function = f.id >> 7;
    if (f.id == 0x000) {
      EXPECT_EQ(info.rfind("NMT: ", 0), 0U);
      EXPECT_NE(info.find("[0x21]"), std::string::npos);
    } else if (function == 0xE) {
      EXPECT_EQ(info.rfind("NMT Error Control: ", 0), 0U);
    } else if (function == 0xC || function == 0xB) {
      EXPECT_EQ(info.rfind(function == 0xC ? "Default-SDO (rx): " : "Default-SDO (tx): ", 0), 0U);
      char expected[8];
      std::snprintf(expected, sizeof expected, "0x%04x", f.data[1] | (f.data[2] << 8));
      EXPECT_EQ(index, expected);
    } else if (function == 0x1) {
      EXPECT_EQ(info, "EMCY");
    } else if (function == 0x3) {
      EXPECT_EQ(info, "PDO1 (tx)");
    } else {
      ADD_FAILURE() << "unexpected frame 0x" << std::hex << f.id;
    }
    ++seen[info];
  }
  EXPECT_GE(seen["NMT: Reset communication [0x21]"], 1);
  EXPECT_GE(seen["NMT Error Control: Boot-up [0x21]"], 1);
  EXPECT_GE(seen["Default-SDO (rx): Initiate upload request"], 6);
  EXPECT_GE(seen["Default-SDO (tx): Initiate upload response"], 5);
  EXPECT_GE(seen["Default-SDO (rx): Initiate download request"], 4);
  EXPECT_GE(seen["Default-SDO (tx): Initiate download response"], 4);
  EXPECT_EQ(seen["Default-SDO (tx): Abort transfer"], 1);
  EXPECT_GE(seen["NMT: Start remote node [0x21]"], 1);
  EXPECT_GE(seen["NMT Error Control: Operational [0x21]"], 1);
  EXPECT_GE(seen["NMT Error Control: Operational [0x1]"], 1);     // the host's heartbeat
  EXPECT_GE(seen["NMT: Enter pre-operational state [0x21]"], 1);  // laser off on the fault
  EXPECT_GE(seen["EMCY"], 1);
  EXPECT_GE(seen["PDO1 (tx)"], 1);
}

}  // namespace
}  // namespace seamtrack::laser_head
