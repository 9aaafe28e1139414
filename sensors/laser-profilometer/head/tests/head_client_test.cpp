// The client against the emulator, end to end over a memory bus on a stepped clock: boot and
// identity, laser on and off, SDO aborts as messages, heartbeat loss both ways, over-temperature,
// reboots, corrupt and foreign frames, stop and destructor. Deterministic: the clock moves only
// when a test or a blocked client sleeps, and every step ticks the head.
#include <random>

#include <gtest/gtest.h>

#include "head_client.hpp"
#include "head_emulator.hpp"
#include "memory_can_bus.hpp"

namespace seamtrack::laser_head {
namespace {

using namespace std::chrono_literals;
using canopen::NmtState;
using testing::End;

class Cell {
 public:
  explicit Cell(HeadEmulatorOptions head_options = {}, HeadClientOptions client_options = {}) {
    head = HeadEmulator::create(bus.head(), clock, std::move(head_options)).value();
    clock.on_step([this] { head->tick(); });
    client = HeadClient::create(bus.host(), clock, std::move(client_options)).value();
  }
  ~Cell() {
    client.reset();  // its destructor still talks to the head
    clock.on_step(nullptr);
  }
  // The host's loop: the client ticks every millisecond (and the head, through the clock).
  void run_for(Duration d) {
    for (Duration t{}; t < d; t += 1ms) {
      client->tick();
      clock.sleep_for(1ms);
    }
  }
  // When the head last heard the host: it reads the last host heartbeat that was not cut at its
  // next tick, 1 ms after it was sent.
  Timestamp last_host_heartbeat() const {
    Timestamp last;
    for (const auto& f : bus.log())
      if (f.from == End::host && f.frame.id == 0x701 && !f.lost) last = f.time;
    return last + 1ms;
  }
  // Frames the host sent after `since`.
  std::vector<io::CanFrame> sent_by_host(Timestamp since) const {
    std::vector<io::CanFrame> out;
    for (const auto& f : bus.log())
      if (f.from == End::host && f.time >= since) out.push_back(f.frame);
    return out;
  }

  testing::SteppedClock clock;
  testing::MemoryCanBus bus{clock};
  std::unique_ptr<HeadEmulator> head;
  std::unique_ptr<HeadClient> client;
};

class HeadClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const Timestamp start = cell_.clock.now();
    ASSERT_TRUE(cell_.client->boot().ok()) << cell_.client->health().error().what();
    boot_time_ = cell_.clock.now() - start;
  }
  void laser_on() {
    ASSERT_TRUE(cell_.client->set_laser_power(60).ok());
    ASSERT_TRUE(cell_.client->set_laser_enabled(true).ok());
    cell_.run_for(2ms);
    ASSERT_TRUE(cell_.head->laser_on());
    ASSERT_TRUE(cell_.client->report().laser_on());
  }

  Cell cell_;
  Duration boot_time_{};
};

TEST_F(HeadClientTest, BootChecksIdentityConfiguresHeartbeatsAndStarts) {
  EXPECT_EQ(cell_.client->state(), ClientState::operational);
  EXPECT_EQ(cell_.head->state(), NmtState::operational);
  const auto id = cell_.client->identity();
  ASSERT_TRUE(id);
  EXPECT_EQ(id->vendor, kVendorId);
  EXPECT_EQ(id->product, kProductCode);
  EXPECT_EQ(id->revision, kRevision);
  EXPECT_EQ(id->serial, 1U);
  EXPECT_EQ(cell_.head->value(object::kProducerHeartbeat), 100);
  EXPECT_EQ(cell_.head->value(object::kConsumerHeartbeat), 0x0001015E);  // host 0x01, 350 ms
  EXPECT_EQ(cell_.head->value(object::kStatusPeriod), 100);
  EXPECT_LT(boot_time_, 20ms);  // 8 SDO transfers and two waits of about 1 ms each
  // Both sides hear each other for a while; nothing is lost or unexpected.
  cell_.run_for(2s);
  EXPECT_EQ(cell_.client->state(), ClientState::operational);
  const auto c = cell_.client->counters();
  EXPECT_GE(c.heartbeats, 20U);
  EXPECT_GE(c.host_heartbeats, 20U);
  EXPECT_GE(c.status, 20U);
  EXPECT_EQ(c.status_missed, 0U);
  EXPECT_EQ(c.malformed + c.sdo_unexpected + c.sdo_timeouts + c.sdo_aborts, 0U) << c.report();
  EXPECT_EQ(cell_.head->counters().host_timeouts, 0U);
  const auto report = cell_.client->report();
  EXPECT_EQ(report.head_state, NmtState::operational);
  EXPECT_NEAR(report.temperature_celsius().value(), 25.0, 0.05);
}

TEST_F(HeadClientTest, SwitchesTheLaserOnAndOffWithConfirmedWrites) {
  ASSERT_TRUE(cell_.client->set_exposure(800us).ok());
  EXPECT_EQ(cell_.head->value(object::kExposure), 800);
  laser_on();
  EXPECT_EQ(cell_.client->report().status->power_percent, 60);
  EXPECT_EQ(cell_.client->read(object::kLaserPower).value(), 60);
  ASSERT_TRUE(cell_.client->set_laser_enabled(false).ok());
  cell_.run_for(2ms);
  EXPECT_FALSE(cell_.head->laser_on());
  EXPECT_FALSE(cell_.client->report().laser_on());
}

TEST_F(HeadClientTest, AbortsBecomeMessagesThatNameTheObject) {
  const Status high = cell_.client->set_laser_power(150);
  ASSERT_FALSE(high.ok());
  EXPECT_EQ(high.error().what(),
            "laser head 0x21: writing laser power (0x2001:00) = 150 %: the head aborted: value of "
            "parameter written too high (0x06090031) (the dictionary allows 0 %..100 %)");
  const Status read_only = cell_.client->write(object::kTemperature, 300);
  ASSERT_FALSE(read_only.ok());
  EXPECT_EQ(read_only.error().what(),
            "laser head 0x21: writing head temperature (0x2003:00) = 30.0 °C: the head aborted: "
            "attempt to write a read only object (0x06010002)");
  const auto missing = cell_.client->read({0x2100, 0});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().what(),
            "laser head 0x21: reading object 0x2100:00: the head aborted: object does not exist in "
            "the object dictionary (0x06020000)");
  const auto no_sub = cell_.client->read({0x1018, 9});
  ASSERT_FALSE(no_sub.ok());
  EXPECT_NE(no_sub.error().message.find("sub-index does not exist (0x06090011)"),
            std::string::npos);
  const Status limit = cell_.client->set_over_temperature_limit(90);
  ASSERT_FALSE(limit.ok());
  EXPECT_NE(limit.error().message.find("(the dictionary allows 30.0 °C..70.0 °C)"),
            std::string::npos);
  EXPECT_EQ(cell_.client->counters().sdo_aborts, 5U);
  EXPECT_EQ(cell_.client->state(), ClientState::operational);  // an abort is not a fault
}

TEST_F(HeadClientTest, AnSdoTimeoutNamesTheObjectAndAbortsTheTransfer) {
  cell_.head->set_faults({.drop_next = 1});  // the head's answer is lost
  const auto r = cell_.client->read(object::kTemperature);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::timeout);
  EXPECT_EQ(r.error().what(),
            "laser head 0x21: reading head temperature (0x2003:00): no SDO answer within 100 ms");
  cell_.run_for(1ms);
  EXPECT_EQ(cell_.head->counters().sdo_aborts_received, 1U);
  EXPECT_EQ(cell_.client->counters().sdo_timeouts, 1U);
  EXPECT_NEAR(cell_.client->read(object::kTemperature).value(), 250, 1);  // the next one works
}

// Host stops hearing the head: its heartbeat goes silent.
TEST_F(HeadClientTest, MissingHeadHeartbeatSwitchesTheLaserOffAndSaysSo) {
  laser_on();
  const Timestamp muted = cell_.clock.now();
  cell_.head->set_faults({.mute_heartbeat = true});
  const Timestamp last = cell_.client->report().last_heartbeat.value();
  cell_.run_for(last + 351ms - cell_.clock.now());  // the client's last tick: 350 ms after it
  EXPECT_EQ(cell_.client->state(), ClientState::operational);  // not more than 350 ms yet
  cell_.run_for(1ms);
  ASSERT_EQ(cell_.client->state(), ClientState::error);
  const Status health = cell_.client->health();
  ASSERT_FALSE(health.ok());
  EXPECT_EQ(health.error().code, ErrorCode::unavailable);
  EXPECT_EQ(health.error().what(),
            "laser head 0x21: no heartbeat for 351 ms (expected every 100 ms): laser switched off");
  // What the client sent at once: laser enable = 0 and NMT enter pre-operational.
  bool enable_off = false, pre_operational = false;
  for (const auto& f : cell_.sent_by_host(muted)) {
    enable_off |= f.id == 0x621 && f.data[0] == 0x2F && f.data[1] == 0x00 && f.data[2] == 0x20 &&
                  f.data[4] == 0;
    pre_operational |= f.id == 0x000 && f.data[0] == 0x80 && f.data[1] == 0x21;
  }
  EXPECT_TRUE(enable_off);
  EXPECT_TRUE(pre_operational);
  EXPECT_FALSE(cell_.head->laser_on());
  EXPECT_EQ(cell_.head->state(), NmtState::pre_operational);
  // And no more laser until a new boot.
  const Status again = cell_.client->set_laser_enabled(true);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().code, ErrorCode::invalid_state);
  EXPECT_EQ(cell_.client->counters().faults, 1U);
}

// The head stops hearing the host: the host's frames are lost on the wire. The head switches the
// laser off by itself and says so by EMCY; the client turns that into its error.
TEST_F(HeadClientTest, HeadThatStopsHearingTheHostSwitchesTheLaserOffByItself) {
  laser_on();
  cell_.bus.set_cut(End::host, true);
  const Timestamp heard = cell_.last_host_heartbeat();
  cell_.run_for(heard + 350ms - cell_.clock.now());  // the head's last tick: 350 ms after it
  EXPECT_TRUE(cell_.head->laser_on());
  cell_.run_for(1ms);
  EXPECT_FALSE(cell_.head->laser_on());
  EXPECT_EQ(cell_.head->counters().host_timeouts, 1U);
  EXPECT_EQ(cell_.head->error_register(), 0x11);
  cell_.run_for(1ms);  // the client reads the head's EMCY at its next tick
  ASSERT_EQ(cell_.client->state(), ClientState::error);
  EXPECT_EQ(cell_.client->health().error().what(),
            "laser head 0x21: the head stopped hearing the host's heartbeat (node 0x01; EMCY "
            "0x8130): laser switched off");
  EXPECT_FALSE(cell_.client->report().laser_on());
}

// The host hangs (nobody ticks the client): the head alone keeps the rule.
TEST_F(HeadClientTest, HeadSwitchesTheLaserOffWhenTheHostHangs) {
  laser_on();
  cell_.clock.sleep_for(cell_.last_host_heartbeat() + 350ms - cell_.clock.now());
  EXPECT_TRUE(cell_.head->laser_on());
  cell_.clock.sleep_for(1ms);
  EXPECT_FALSE(cell_.head->laser_on());
  cell_.run_for(1ms);  // the host wakes up and reads the EMCY
  EXPECT_EQ(cell_.client->state(), ClientState::error);
}

// The host's channel breaks (the adapter is unplugged): a fault at once, and the head, which no
// longer hears the host, switches the laser off by itself.
TEST_F(HeadClientTest, ABrokenChannelIsAFaultAndTheHeadTimesOut) {
  laser_on();
  cell_.bus.set_broken(End::host, true);
  cell_.run_for(1ms);
  ASSERT_EQ(cell_.client->state(), ClientState::error);
  EXPECT_EQ(cell_.client->health().error().what(),
            "laser head 0x21: the CAN channel failed (memory bus (host end): the peer is gone): "
            "laser switched off (best effort)");
  cell_.run_for(400ms);
  EXPECT_FALSE(cell_.head->laser_on());
  EXPECT_EQ(cell_.client->counters().faults, 1U);
}

TEST_F(HeadClientTest, OverTemperatureSwitchesTheLaserOffAndEntersTheErrorState) {
  laser_on();
  cell_.head->set_faults({.forced_temperature_celsius = 63.4});
  cell_.run_for(2ms);
  EXPECT_FALSE(cell_.head->laser_on());
  ASSERT_EQ(cell_.client->state(), ClientState::error);
  EXPECT_EQ(cell_.client->health().error().what(),
            "laser head 0x21: over-temperature 63.4 °C (limit 60.0 °C; EMCY 0x4210): laser "
            "switched off");
  const auto report = cell_.client->report();
  EXPECT_NEAR(report.temperature_celsius().value(), 63.4, 1e-9);
  EXPECT_TRUE(report.status->over_temperature());
}

TEST(HeadClientThermal, AHeadHeatedByItsLaserReachesTheLimitAndIsSwitchedOff) {
  HeadEmulatorOptions head_options;
  head_options.thermal = {
      .ambient_celsius = 25, .rise_at_full_power_celsius = 30, .time_constant = 2s};
  Cell cell(head_options);
  ASSERT_TRUE(cell.client->boot().ok());
  ASSERT_TRUE(cell.client->set_over_temperature_limit(40).ok());
  ASSERT_TRUE(cell.client->set_laser_power(100).ok());
  ASSERT_TRUE(cell.client->set_laser_enabled(true).ok());
  const Timestamp on = cell.clock.now();
  while (cell.client->state() == ClientState::operational && cell.clock.now() - on < 10s)
    cell.run_for(1ms);
  // 25 + 30 (1 - e^(-t/2 s)) reaches 40 °C at t = 2 s · ln 2 = 1.386 s.
  EXPECT_NEAR(std::chrono::duration<double>(cell.clock.now() - on).count(), 2 * std::log(2.0),
              0.02);
  EXPECT_FALSE(cell.head->laser_on());
  EXPECT_NE(cell.client->health().error().message.find("over-temperature 40.0 °C (limit 40.0 °C"),
            std::string::npos)
      << cell.client->health().error().message;
  // It cools down: the head clears the error, the client boots again and may switch the laser on.
  cell.run_for(1s);
  EXPECT_LT(cell.head->temperature_celsius(), 38.0);
  // The temperature error is gone; the communication error stays: the client's heartbeat stopped
  // with its error (by design: a third way the laser goes off), so the head's consumer timed out.
  EXPECT_EQ(cell.head->error_register(), 0x11);
  ASSERT_TRUE(cell.client->boot().ok());
  ASSERT_TRUE(cell.client->set_laser_enabled(true).ok());
}

TEST_F(HeadClientTest, AHeadRebootWhileOperationalIsAFaultAndBootRecovers) {
  laser_on();
  cell_.head->power_cycle();
  cell_.run_for(2ms);
  ASSERT_EQ(cell_.client->state(), ClientState::error);
  EXPECT_NE(cell_.client->health().error().message.find("boot-up message while operational"),
            std::string::npos);
  EXPECT_FALSE(cell_.head->laser_on());
  ASSERT_TRUE(cell_.client->boot().ok());
  laser_on();
}

TEST_F(HeadClientTest, HeadLeavingOperationalUnaskedIsAFault) {
  laser_on();
  ASSERT_TRUE(
      cell_.bus.host().send(encode(canopen::NmtMessage{canopen::NmtCommand::stop, 0})).ok());
  cell_.run_for(2ms);
  ASSERT_EQ(cell_.client->state(), ClientState::error);
  EXPECT_EQ(cell_.client->health().error().message,
            "left the operational state unasked (heartbeat: stopped): laser switched off");
}

TEST_F(HeadClientTest, CorruptAndForeignFramesAreCountedNeverFatal) {
  laser_on();
  cell_.head->set_faults({.corrupt_next = 3});
  for (const io::CanFrame& junk : std::vector<io::CanFrame>{
           {0x1A2, false, false, false, false, false, false, 6, {}},      // another node's TPDO
           {0x18FF1234, true, false, false, false, false, false, 8, {}},  // extended
           {0x080, false, false, false, false, false, false, 0, {}},      // SYNC
       })
    ASSERT_TRUE(cell_.bus.head().send(junk).ok());
  cell_.run_for(300ms);
  EXPECT_EQ(cell_.client->state(), ClientState::operational)
      << cell_.client->health().error().what();
  EXPECT_TRUE(cell_.head->laser_on());
  const auto c = cell_.client->counters();
  EXPECT_EQ(c.malformed, 3U);
  EXPECT_EQ(c.foreign, 3U);
  // Lost status TPDOs show as gaps in the sequence.
  cell_.head->set_faults({.drop_next = 2});
  cell_.run_for(300ms);
  EXPECT_GE(cell_.client->counters().status_missed, 1U);
  EXPECT_EQ(cell_.client->state(), ClientState::operational);
}

// Random frames on the head's COB-IDs, for 3 s, into a session with the laser on:
// nothing crashes, everything is counted, and at every millisecond the laser emits only as the
// interlock allows.
TEST_F(HeadClientTest, RandomFramesNeverBreakTheInterlock) {
  laser_on();
  std::mt19937 random(6);
  const std::array<std::uint32_t, 8> ids = {0x000, 0x0A1, 0x1A1, 0x5A1, 0x621, 0x721, 0x701, 0x080};
  std::uint64_t to_head = 0, to_host = 0;
  for (int ms = 0; ms < 3000; ++ms) {
    if (random() % 3 == 0) {
      io::CanFrame f;
      f.id = random() % 8 == 0 ? static_cast<std::uint32_t>(random() % 0x800)
                               : ids[random() % ids.size()];
      f.len = static_cast<std::uint8_t>(random() % 9);
      for (auto& b : f.data) b = static_cast<std::uint8_t>(random());
      // The first half: noise towards the head only, while the session runs; then both ways.
      const bool from_host = ms < 1500 || random() % 2 == 0;
      ASSERT_TRUE((from_host ? cell_.bus.host() : cell_.bus.head()).send(f).ok());
      ++(from_host ? to_head : to_host);
    }
    cell_.run_for(1ms);
    if (cell_.head->laser_on()) {
      const std::uint8_t bits = cell_.head->status_bits();
      ASSERT_EQ(cell_.head->state(), NmtState::operational) << "at " << ms << " ms";
      ASSERT_TRUE(bits & canopen::status_bit::kLaserEnabled) << "at " << ms << " ms";
      ASSERT_TRUE(bits & canopen::status_bit::kHostHeard) << "at " << ms << " ms";
      ASSERT_FALSE(bits & canopen::status_bit::kOverTemperature) << "at " << ms << " ms";
    }
  }
  const auto head = cell_.head->counters();
  const auto client = cell_.client->counters();
  EXPECT_GT(head.malformed, 0U) << head.report();
  EXPECT_GT(client.malformed, 0U) << client.report();
  EXPECT_GE(head.received, to_head);
  EXPECT_GE(client.received, to_host);
  // Whatever state the noise left the client in, it says why if it is an error.
  if (cell_.client->state() == ClientState::error) {
    EXPECT_FALSE(cell_.client->health().error().message.empty());
  }
}

TEST_F(HeadClientTest, StopSwitchesTheLaserOffAndQuietsTheHead) {
  laser_on();
  ASSERT_TRUE(cell_.client->stop().ok());
  EXPECT_EQ(cell_.client->state(), ClientState::idle);
  EXPECT_FALSE(cell_.head->laser_on());
  EXPECT_EQ(cell_.head->state(), NmtState::pre_operational);
  EXPECT_EQ(cell_.head->value(object::kConsumerHeartbeat), 0);
  cell_.run_for(1s);  // no host heartbeat, but the head no longer expects one
  EXPECT_EQ(cell_.head->counters().host_timeouts, 0U);
  EXPECT_EQ(cell_.head->error_register(), 0);
  EXPECT_TRUE(cell_.client->stop().ok());  // idempotent
}

TEST_F(HeadClientTest, DestructorSwitchesTheLaserOff) {
  laser_on();
  cell_.client.reset();
  EXPECT_FALSE(cell_.head->laser_on());
  EXPECT_EQ(cell_.head->value(object::kLaserEnable), 0);
  EXPECT_EQ(cell_.head->state(), NmtState::pre_operational);
}

TEST(HeadClientBoot, WithoutAHeadBootFailsWithAMessage) {
  testing::SteppedClock clock;
  testing::MemoryCanBus bus{clock};
  auto client = HeadClient::create(bus.host(), clock, {}).value();
  const Status s = client->boot();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().what(),
            "laser head 0x21: no boot-up message within 2000 ms of NMT reset communication (is "
            "the head powered, on memory bus (host end), with node id 0x21?)");
  EXPECT_EQ(client->state(), ClientState::error);
}

TEST(HeadClientBoot, AnotherDeviceOnTheNodeIsRefusedByIdentity) {
  HeadClientOptions options;
  options.expected_vendor = 0x00000123;
  Cell cell({}, options);
  const Status s = cell.client->boot();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::incompatible);
  EXPECT_EQ(s.error().message,
            "vendor ID (0x1018:01) is 0x00005EA7, expected 0x00000123: another device has node "
            "id 0x21");
  EXPECT_NE(cell.head->state(), NmtState::operational);
}

TEST(HeadClientBoot, AHeadOnAnotherNodeIdIsFound) {
  HeadEmulatorOptions head_options;
  head_options.node = 0x05;
  head_options.serial_number = 4711;
  HeadClientOptions client_options;
  client_options.node = 0x05;
  Cell cell(head_options, client_options);
  ASSERT_TRUE(cell.client->boot().ok());
  EXPECT_EQ(cell.client->identity()->serial, 4711U);
}

TEST(HeadClientOptions, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_TRUE(HeadClientOptions{}.validate().ok());
  HeadClientOptions o;
  o.host_node = 0x21;
  EXPECT_EQ(o.validate().error().message,
            "options.host_node = options.node = 0x21: the host needs a node id of its own for its "
            "heartbeat");
  o = {};
  o.head_heartbeat_timeout = 100ms;
  EXPECT_EQ(o.validate().error().message,
            "options.head_heartbeat_timeout = 100 ms: must be longer than head_heartbeat_period "
            "(100 ms)");
  o = {};
  o.node = 200;
  EXPECT_NE(o.validate().error().message.find("options.node"), std::string::npos);
  o = {};
  o.sdo_timeout = 0ms;
  EXPECT_EQ(o.validate().error().message, "options.sdo_timeout = 0 ms: must be in 1..60000 ms");
}

// Two runs of one scenario put the same frames on the bus at the same times.
TEST(HeadClientDeterminism, TwoRunsGiveTheSameConversation) {
  const auto run = [] {
    Cell cell;
    EXPECT_TRUE(cell.client->boot().ok());
    EXPECT_TRUE(cell.client->set_laser_enabled(true).ok());
    cell.run_for(500ms);
    cell.head->set_faults({.mute_heartbeat = true});
    cell.run_for(500ms);
    std::vector<std::tuple<End, std::int64_t, io::CanFrame>> out;
    for (const auto& f : cell.bus.log()) out.emplace_back(f.from, f.time.ns(), f.frame);
    return out;
  };
  const auto a = run();
  const auto b = run();
  EXPECT_GT(a.size(), 30U);
  EXPECT_EQ(a, b);
}

// Real time: both sides on threads of their own, on CLOCK_MONOTONIC.
TEST(HeadClientRealTime, BootsAndSwitchesTheLaserWithThreads) {
  Clock& clock = system_clock();
  testing::MemoryCanBus bus{clock};
  auto head = HeadEmulator::create(bus.head(), clock, {}).value();
  head->start_thread();
  HeadClientOptions options;  // generous: the machine may be busy with other builds
  options.sdo_timeout = 1s;
  options.head_heartbeat_timeout = 2s;
  options.head_consumer_timeout = 2s;
  auto client = HeadClient::create(bus.host(), clock, options).value();
  client->start_thread();
  ASSERT_TRUE(client->boot().ok()) << client->health().error().what();
  ASSERT_TRUE(client->set_laser_enabled(true).ok());
  clock.sleep_for(20ms);
  EXPECT_TRUE(head->laser_on());
  EXPECT_EQ(client->state(), ClientState::operational);
  client.reset();
  EXPECT_FALSE(head->laser_on());
  head->stop_thread();
}

}  // namespace
}  // namespace seamtrack::laser_head
