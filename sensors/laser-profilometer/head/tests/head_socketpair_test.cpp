// The client and the emulator over the real fd channel (framework/io/can: FdCanChannel on
// socketpair(AF_UNIX, SOCK_SEQPACKET), one struct can_frame per record, as on CAN_RAW), the host
// end captured by CapturingCanChannel to a pcap that tshark's CANopen dissector reads. Still on the
// stepped clock; both sides drain every millisecond, so the socketpair's short queue never fills.
#include <sys/socket.h>

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "head_client.hpp"
#include "head_emulator.hpp"
#include "memory_can_bus.hpp"
#include "seamtrack/io/can_pcap.hpp"
#include "seamtrack/io/socketcan.hpp"

namespace seamtrack::laser_head {
namespace {

using namespace std::chrono_literals;

TEST(LaserHeadSocketpair, BootLaserAndHeartbeatLossOverFdCanChannel) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
  io::FdCanChannelOptions host_options;
  host_options.description = "socketpair (host end)";
  io::FdCanChannelOptions head_options;
  head_options.description = "socketpair (head end)";
  auto host_fd = io::FdCanChannel::adopt(fds[0], host_options);
  auto head_fd = io::FdCanChannel::adopt(fds[1], head_options);
  ASSERT_TRUE(host_fd.ok() && head_fd.ok());
  io::FdCanChannel& head_channel = **head_fd;
  const std::string pcap = ::testing::TempDir() + "laser_head_socketpair.pcap";
  auto writer = io::CanPcapWriter::create(pcap);
  ASSERT_TRUE(writer.ok()) << writer.error().what();
  io::CapturingCanChannel host_channel(std::move(*host_fd), std::move(*writer));

  testing::SteppedClock clock;
  auto head = HeadEmulator::create(head_channel, clock, {}).value();
  clock.on_step([&] { head->tick(); });
  auto client = HeadClient::create(host_channel, clock, {}).value();
  const auto run_for = [&](Duration d) {
    for (Duration t{}; t < d; t += 1ms) {
      client->tick();
      clock.sleep_for(1ms);
    }
  };

  ASSERT_TRUE(client->boot().ok()) << client->health().error().what();
  ASSERT_TRUE(client->set_laser_power(70).ok());
  ASSERT_TRUE(client->set_laser_enabled(true).ok());
  run_for(1s);
  EXPECT_TRUE(head->laser_on());
  EXPECT_EQ(client->state(), ClientState::operational);

  // A record that is not a struct can_frame: the channel counts it, the client never sees it.
  const char junk[5] = {1, 2, 3, 4, 5};
  ASSERT_EQ(::send(head_channel.fd(), junk, sizeof junk, 0), 5);
  run_for(2ms);
  EXPECT_EQ(host_channel.counters().malformed, 1U);
  EXPECT_EQ(client->counters().malformed, 0U);

  head->set_faults({.mute_heartbeat = true});
  run_for(500ms);
  ASSERT_EQ(client->state(), ClientState::error);
  EXPECT_NE(client->health().error().message.find("no heartbeat for 351 ms"), std::string::npos);
  EXPECT_FALSE(head->laser_on());
  EXPECT_EQ(head->state(), canopen::NmtState::pre_operational);

  EXPECT_EQ(head->counters().send_failures + client->counters().send_failures, 0U);
  client.reset();
  head->tick();  // reads what the client's destructor sent
  clock.on_step(nullptr);
  // Every frame each side sent, the other received: nothing lost in the socketpair.
  EXPECT_EQ(host_channel.counters().sent, head_channel.counters().received);
  EXPECT_EQ(head_channel.counters().sent, host_channel.counters().received);
  EXPECT_EQ(host_channel.capture_failures(), 0U);

  if (std::ifstream("/usr/bin/tshark").fail())
    GTEST_SKIP() << "no /usr/bin/tshark to read " << pcap;
  const std::string command = "/usr/bin/tshark -r " + pcap +
                              " -d can.subdissector,canopen -T fields -e _ws.col.Info 2>/dev/null";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::uint64_t frames = 0, unnamed = 0, resets = 0, starts = 0;
  char line[512];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    const std::string info(line);
    ++frames;
    resets += info.rfind("NMT: Reset communication [0x21]", 0) == 0;
    starts += info.rfind("NMT: Start remote node [0x21]", 0) == 0;
    unnamed += info.find("NMT") == std::string::npos && info.find("SDO") == std::string::npos &&
               info.find("PDO1 (tx)") == std::string::npos && info.rfind("EMCY", 0) != 0;
  }
  ::pclose(pipe);
  EXPECT_EQ(frames, host_channel.counters().sent + host_channel.counters().received);
  EXPECT_EQ(resets, 1U);
  EXPECT_EQ(starts, 1U);
  EXPECT_EQ(unnamed, 0U);
}

}  // namespace
}  // namespace seamtrack::laser_head
