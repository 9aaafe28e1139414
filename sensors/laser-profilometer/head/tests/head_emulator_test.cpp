// The simulated firmware on its own, driven frame by frame from the host end of a memory bus on a
// stepped clock: NMT, the SDO server's answers and aborts, heartbeats, interlock, thermal model.
#include <gtest/gtest.h>

#include "head_emulator.hpp"
#include "memory_can_bus.hpp"

namespace seamtrack::laser_head {
namespace {

using namespace std::chrono_literals;
using canopen::NmtCommand;
using canopen::NmtState;
using testing::End;

class HeadEmulatorTest : public ::testing::Test {
 protected:
  void SetUp() override { make_head({}); }

  void make_head(HeadEmulatorOptions options) {
    head_ = HeadEmulator::create(bus_.head(), clock_, std::move(options)).value();
    clock_.on_step([this] { head_->tick(); });
  }
  void TearDown() override { clock_.on_step(nullptr); }

  // Everything the head sent since the last call.
  std::vector<io::CanFrame> drain() {
    std::vector<io::CanFrame> out;
    while (auto got = bus_.host().receive(Timestamp{}).value()) out.push_back(got->frame);
    return out;
  }
  void nmt(NmtCommand command) {
    ASSERT_TRUE(bus_.host().send(encode(canopen::NmtMessage{command, 0x21})).ok());
    clock_.sleep_for(1ms);
  }
  void host_heartbeat() {
    ASSERT_TRUE(bus_.host().send(encode(canopen::Heartbeat{0x01, NmtState::operational})).ok());
  }
  // One SDO request, the head's answer.
  canopen::SdoResponse sdo(const canopen::SdoRequest& request) {
    (void)drain();
    EXPECT_TRUE(bus_.host().send(canopen::encode_sdo_request(0x21, request).value()).ok());
    clock_.sleep_for(1ms);
    for (const io::CanFrame& f : drain())
      if (f.id == 0x5A1) return canopen::decode_sdo_response(f).value();
    ADD_FAILURE() << "no SDO answer";
    return canopen::SdoAbort{};
  }
  std::uint32_t abort_code(const canopen::SdoRequest& request) {
    const auto response = sdo(request);
    const auto* abort = std::get_if<canopen::SdoAbort>(&response);
    return abort ? abort->code : 0;
  }
  // Pre-operational → configured for host 0x01 with a 300 ms timeout → operational, host heard.
  void make_operational() {
    clock_.sleep_for(1ms);
    ASSERT_TRUE(std::holds_alternative<canopen::SdoDownloadAck>(sdo(
        canopen::SdoDownload{object::kConsumerHeartbeat, consumer_heartbeat_entry(1, 300), 4})));
    host_heartbeat();
    nmt(NmtCommand::start);
    ASSERT_EQ(head_->state(), NmtState::operational);
  }

  testing::SteppedClock clock_;
  testing::MemoryCanBus bus_{clock_};
  std::unique_ptr<HeadEmulator> head_;
};

TEST_F(HeadEmulatorTest, BootsWithABootUpMessageIntoPreOperational) {
  clock_.sleep_for(1ms);
  const auto frames = drain();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames[0].id, 0x721U);
  EXPECT_EQ(frames[0].len, 1);
  EXPECT_EQ(frames[0].data[0], 0x00);
  EXPECT_EQ(head_->state(), NmtState::pre_operational);
  // The default producer time (1000 ms) until it is configured.
  clock_.sleep_for(1000ms);
  const auto later = drain();
  ASSERT_EQ(later.size(), 1U);
  EXPECT_EQ(later[0].data[0], 0x7F);
}

TEST_F(HeadEmulatorTest, FollowsNmtCommandsAndAnnouncesEachState) {
  clock_.sleep_for(1ms);
  (void)drain();
  nmt(NmtCommand::start);
  EXPECT_EQ(head_->state(), NmtState::operational);
  nmt(NmtCommand::stop);
  EXPECT_EQ(head_->state(), NmtState::stopped);
  nmt(NmtCommand::enter_pre_operational);
  EXPECT_EQ(head_->state(), NmtState::pre_operational);
  std::vector<std::uint8_t> states;
  for (const auto& f : drain())
    if (f.id == 0x721) states.push_back(f.data[0]);
  EXPECT_EQ(states, (std::vector<std::uint8_t>{0x05, 0x04, 0x7F}));
  // A command for another node is not ours.
  ASSERT_TRUE(bus_.host().send(encode(canopen::NmtMessage{NmtCommand::start, 0x22})).ok());
  clock_.sleep_for(1ms);
  EXPECT_EQ(head_->state(), NmtState::pre_operational);
  EXPECT_EQ(head_->counters().foreign, 1U);
  // Node 0 addresses everyone.
  ASSERT_TRUE(bus_.host().send(encode(canopen::NmtMessage{NmtCommand::start, 0})).ok());
  clock_.sleep_for(1ms);
  EXPECT_EQ(head_->state(), NmtState::operational);
}

TEST_F(HeadEmulatorTest, ResetsReturnObjectsToDefaultsAndBootAgain) {
  clock_.sleep_for(1ms);
  sdo(canopen::SdoDownload{object::kLaserPower, 80, 1});
  sdo(canopen::SdoDownload{object::kProducerHeartbeat, 100, 2});
  nmt(NmtCommand::reset_communication);
  EXPECT_EQ(head_->value(object::kProducerHeartbeat), 1000);  // communication object: reset
  EXPECT_EQ(head_->value(object::kLaserPower), 80);           // application object: kept
  nmt(NmtCommand::reset_node);
  EXPECT_EQ(head_->value(object::kLaserPower), 50);
  int boot_ups = 0;
  for (const auto& f : bus_.log())
    if (f.from == End::head && f.frame.id == 0x721 && f.frame.data[0] == 0) ++boot_ups;
  EXPECT_EQ(boot_ups, 3);
}

TEST_F(HeadEmulatorTest, AnswersUploadsFromTheDictionary) {
  clock_.sleep_for(1ms);
  EXPECT_EQ(std::get<canopen::SdoUploadReply>(sdo(canopen::SdoUpload{object::kVendorId})),
            (canopen::SdoUploadReply{object::kVendorId, kVendorId, 4}));
  EXPECT_EQ(std::get<canopen::SdoUploadReply>(sdo(canopen::SdoUpload{object::kTemperature})),
            (canopen::SdoUploadReply{object::kTemperature, 250, 2}));
  EXPECT_EQ(std::get<canopen::SdoUploadReply>(sdo(canopen::SdoUpload{object::kLaserEnable})),
            (canopen::SdoUploadReply{object::kLaserEnable, 0, 1}));
}

TEST_F(HeadEmulatorTest, RefusesWritesWithTheCiA301AbortCodes) {
  namespace abort = canopen::sdo_abort;
  clock_.sleep_for(1ms);
  EXPECT_EQ(abort_code(canopen::SdoUpload{{0x2100, 0}}), abort::kNoObject);
  EXPECT_EQ(abort_code(canopen::SdoUpload{{0x1018, 7}}), abort::kNoSubIndex);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kTemperature, 100, 2}), abort::kReadOnly);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kVendorId, 1, 4}), abort::kReadOnly);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kLaserPower, 101, 1}), abort::kValueTooHigh);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kExposure, 5, 4}), abort::kValueTooLow);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kLaserEnable, 2, 1}), abort::kInvalidValue);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kLaserPower, 50, 2}), abort::kLengthTooHigh);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kExposure, 50, 2}), abort::kLengthTooLow);
  // The head's own node is not a host; a node without a time is not an entry.
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kConsumerHeartbeat,
                                            consumer_heartbeat_entry(0x21, 300), 4}),
            abort::kInvalidValue);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kConsumerHeartbeat, 0x00010000, 4}),
            abort::kInvalidValue);
  // Laser enable only where it could emit: pre-operational here.
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kLaserEnable, 1, 1}), abort::kDeviceState);
  // A segmented download: not supported, said so.
  (void)drain();
  ASSERT_TRUE(bus_.host()
                  .send(io::CanFrame{0x621,
                                     false,
                                     false,
                                     false,
                                     false,
                                     false,
                                     false,
                                     8,
                                     {0x21, 0x01, 0x20, 0x00, 10, 0, 0, 0}})
                  .ok());
  clock_.sleep_for(1ms);
  const auto frames = drain();
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(std::get<canopen::SdoAbort>(canopen::decode_sdo_response(frames[0]).value()),
            (canopen::SdoAbort{object::kLaserPower, abort::kCommandSpecifier}));
  EXPECT_EQ(head_->value(object::kLaserPower), 50);
  EXPECT_EQ(head_->counters().sdo_aborts_sent, 13U);
}

TEST_F(HeadEmulatorTest, IgnoresSdoWhileStoppedAsCiA301Says) {
  clock_.sleep_for(1ms);
  nmt(NmtCommand::stop);
  (void)drain();
  ASSERT_TRUE(
      bus_.host()
          .send(canopen::encode_sdo_request(0x21, canopen::SdoUpload{object::kVendorId}).value())
          .ok());
  clock_.sleep_for(1ms);
  EXPECT_TRUE(drain().empty());
  EXPECT_EQ(head_->counters().sdo_ignored_stopped, 1U);
}

TEST_F(HeadEmulatorTest, LaserEmitsOnlyWhenOperationalEnabledAndHearingTheHost) {
  make_operational();
  EXPECT_FALSE(head_->laser_on());
  ASSERT_TRUE(std::holds_alternative<canopen::SdoDownloadAck>(
      sdo(canopen::SdoDownload{object::kLaserEnable, 1, 1})));
  EXPECT_TRUE(head_->laser_on());
  EXPECT_EQ(head_->status_bits(), canopen::status_bit::kLaserOn |
                                      canopen::status_bit::kLaserEnabled |
                                      canopen::status_bit::kHostHeard);
  // Leaving operational clears the enable: back in operational, the laser stays off.
  nmt(NmtCommand::enter_pre_operational);
  EXPECT_FALSE(head_->laser_on());
  nmt(NmtCommand::start);
  EXPECT_FALSE(head_->laser_on());
  EXPECT_EQ(head_->value(object::kLaserEnable), 0);
}

TEST_F(HeadEmulatorTest, HostHeartbeatTimeoutSwitchesTheLaserOffWithEmcy) {
  make_operational();
  ASSERT_TRUE(std::holds_alternative<canopen::SdoDownloadAck>(
      sdo(canopen::SdoDownload{object::kLaserEnable, 1, 1})));
  for (int i = 0; i < 3; ++i) {  // heard every 100 ms: stays on
    clock_.sleep_for(100ms);
    host_heartbeat();
  }
  EXPECT_TRUE(head_->laser_on());
  (void)drain();
  clock_.sleep_for(300ms);
  EXPECT_TRUE(
      head_->laser_on());  // heard 299 ms ago (the last heartbeat went in at the first step)
  clock_.sleep_for(2ms);
  EXPECT_FALSE(head_->laser_on());  // 301 ms: more than the 300 ms timeout
  EXPECT_EQ(head_->value(object::kLaserEnable), 0);
  EXPECT_EQ(head_->error_register(), 0x11);  // generic + communication
  const auto frames = drain();
  const auto emcy =
      std::find_if(frames.begin(), frames.end(), [](const auto& f) { return f.id == 0x0A1; });
  ASSERT_NE(emcy, frames.end());
  const auto e = canopen::decode_emergency(*emcy).value();
  EXPECT_EQ(e.error_code, 0x8130);
  EXPECT_EQ(e.error_register, 0x11);
  EXPECT_EQ(e.manufacturer[0], 0x01);  // the host's node
  // Heard again: the error resets (EMCY 0x0000), but the laser waits for a new enable.
  host_heartbeat();
  clock_.sleep_for(1ms);
  EXPECT_EQ(head_->error_register(), 0);
  EXPECT_FALSE(head_->laser_on());
  EXPECT_EQ(head_->counters().host_timeouts, 1U);
}

TEST_F(HeadEmulatorTest, OverTemperatureSwitchesTheLaserOffUntilItCools) {
  make_operational();
  sdo(canopen::SdoDownload{object::kLaserEnable, 1, 1});
  head_->set_faults({.forced_temperature_celsius = 61.0});
  clock_.sleep_for(1ms);
  EXPECT_FALSE(head_->laser_on());
  EXPECT_EQ(head_->error_register(), 0x09);  // generic + temperature
  EXPECT_TRUE(head_->status_bits() & canopen::status_bit::kOverTemperature);
  EXPECT_EQ(abort_code(canopen::SdoDownload{object::kLaserEnable, 1, 1}),
            canopen::sdo_abort::kDeviceState);
  head_->set_faults({.forced_temperature_celsius = 58.5});  // within the 2 °C hysteresis
  host_heartbeat();
  clock_.sleep_for(1ms);
  EXPECT_EQ(head_->error_register(), 0x09);
  head_->set_faults({.forced_temperature_celsius = 57.9});
  clock_.sleep_for(1ms);
  EXPECT_EQ(head_->error_register(), 0);
  std::vector<std::uint16_t> codes;
  for (const auto& f : bus_.log())
    if (f.from == End::head && f.frame.id == 0x0A1)
      codes.push_back(canopen::decode_emergency(f.frame).value().error_code);
  EXPECT_EQ(codes, (std::vector<std::uint16_t>{0x4210, 0x0000}));
}

TEST_F(HeadEmulatorTest, ThermalModelHeatsWithLaserPower) {
  HeadEmulatorOptions options;
  options.thermal = {.ambient_celsius = 25, .rise_at_full_power_celsius = 30, .time_constant = 2s};
  make_head(options);
  make_operational();
  sdo(canopen::SdoDownload{object::kLaserPower, 100, 1});
  sdo(canopen::SdoDownload{object::kLaserEnable, 1, 1});
  for (int i = 0; i < 20; ++i) {
    clock_.sleep_for(100ms);
    host_heartbeat();
  }
  // 25 + 30 (1 - e^-1) after one time constant.
  EXPECT_NEAR(head_->temperature_celsius(), 25 + 30 * (1 - std::exp(-1.0)), 0.05);
  EXPECT_EQ(std::get<canopen::SdoUploadReply>(sdo(canopen::SdoUpload{object::kTemperature})).value,
            static_cast<std::uint32_t>(std::lround(head_->temperature_celsius() * 10)));
}

TEST_F(HeadEmulatorTest, StatusTpdoOnChangeAndEveryPeriod) {
  make_operational();
  (void)drain();
  clock_.sleep_for(250ms);  // hears no host: the consumer is armed, 300 ms not yet over
  int status = 0;
  for (const auto& f : drain()) status += f.id == 0x1A1;
  EXPECT_EQ(status, 2);  // at 100 and 200 ms
  sdo(canopen::SdoDownload{object::kLaserEnable, 1, 1});
  std::optional<canopen::HeadStatus> last;
  for (const auto& f : bus_.log())
    if (f.frame.id == 0x1A1) last = canopen::decode_head_status(f.frame).value();
  ASSERT_TRUE(last);
  EXPECT_TRUE(last->laser_on());
  EXPECT_EQ(last->power_percent, 50);
  EXPECT_EQ(last->temperature_decidegrees, 250);
}

TEST_F(HeadEmulatorTest, CountsMalformedAndForeignFramesWithoutAnswering) {
  clock_.sleep_for(1ms);
  (void)drain();
  const std::vector<io::CanFrame> junk = {
      {0x621, false, false, false, false, false, false, 3, {0x40, 0x00, 0x20}},  // short SDO
      {0x701, false, false, false, false, false, false, 1, {0x42}},              // bad state
      {0x000, false, false, false, false, false, false, 2, {0x07, 0x21}},        // bad NMT
      {0x000, false, false, false, false, false, false, 1, {0x01}},              // short NMT
      {0x123, true, false, false, false, false, false, 0, {}},                   // extended
      {0x622, false, false, false, false, false, false, 8, {0x40, 0, 0x10}},     // other node
      {0x1A1, false, false, false, false, false, false, 6, {}},                  // our TPDO?
  };
  for (const auto& f : junk) ASSERT_TRUE(bus_.host().send(f).ok());
  clock_.sleep_for(1ms);
  EXPECT_TRUE(drain().empty());
  const auto c = head_->counters();
  EXPECT_EQ(c.malformed, 4U);
  EXPECT_EQ(c.foreign, 3U);
  EXPECT_EQ(head_->state(), NmtState::pre_operational);
}

TEST_F(HeadEmulatorTest, InjectedFaultsDropAndCorruptWhatTheHeadSends) {
  clock_.sleep_for(1ms);
  sdo(canopen::SdoDownload{object::kProducerHeartbeat, 100, 2});
  head_->set_faults({.drop_next = 2, .corrupt_next = 1});
  (void)drain();
  clock_.sleep_for(400ms);
  const auto frames = drain();
  ASSERT_EQ(frames.size(), 2U);  // 4 heartbeats: 2 dropped, 1 corrupted, 1 as sent
  EXPECT_EQ(frames[0].len, 3);
  EXPECT_FALSE(canopen::decode_heartbeat(frames[0]).ok());
  EXPECT_TRUE(canopen::decode_heartbeat(frames[1]).ok());
  EXPECT_EQ(head_->counters().dropped, 2U);
  EXPECT_EQ(head_->counters().corrupted, 1U);
  head_->set_faults({.mute_heartbeat = true});
  clock_.sleep_for(300ms);
  EXPECT_TRUE(drain().empty());
}

TEST(HeadEmulatorOptions, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_TRUE(HeadEmulatorOptions{}.validate().ok());
  HeadEmulatorOptions bad;
  bad.node = 0;
  EXPECT_NE(bad.validate().error().message.find("options.node"), std::string::npos);
  bad = {};
  bad.thermal.time_constant = 0s;
  EXPECT_NE(bad.validate().error().message.find("time_constant"), std::string::npos);
}

}  // namespace
}  // namespace seamtrack::laser_head
