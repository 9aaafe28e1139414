// The laser-profilometer plugin through the host, on its simulated hardware (the fake GigE Vision
// camera, the simulated head on a socketpair, the simulated trigger line), without a world: the
// plugin's own, on the system clock. Profiles, lost frames, and the laser's safety rules.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "seamtrack/host/instance.hpp"
#include "seamtrack/host/manifest.hpp"
#include "seamtrack/sdk.hpp"

namespace seamtrack::host {
namespace {

using namespace std::chrono_literals;

class LaserProfilometer : public ::testing::Test {
 protected:
  // An instance in sensor_ and `params` (YAML flow map) over the defaults, resolved.
  void instance_with(const std::string& params) {
    auto library = PluginLibrary::open(LASER_PROFILOMETER_PLUGIN);
    ASSERT_TRUE(library.ok()) << library.error().what();
    std::vector<Diagnostic> diagnostics;
    resolved_ = validate_params(YAML::Load(params), (*library)->info(), "params", {}, diagnostics);
    ASSERT_TRUE(diagnostics.empty()) << diagnostics.front().message;
    auto instance = instantiate<SensorInstance>(*library, "head");
    ASSERT_TRUE(instance.ok()) << instance.error().what();
    sensor_ = std::move(instance).value();
  }
  // Configured and active.
  void start(const std::string& params) {
    ASSERT_NO_FATAL_FAILURE(instance_with(params));
    const Status configured = sensor_->configure(resolved_);
    ASSERT_TRUE(configured.ok()) << configured.error().what();
    const Status activated = sensor_->activate();
    ASSERT_TRUE(activated.ok()) << activated.error().what();
  }
  SensorHealthReport health() const {
    const SensorHealth* h = sensor_->capability<SensorHealth>();
    EXPECT_NE(h, nullptr);
    return h ? h->health() : SensorHealthReport{};
  }
  std::unique_ptr<SensorInstance> sensor_;
  ParamSet resolved_;
};

// Profiles in order: frame IDs from 0 (the warm-up exposures of the start not counted), each
// with its own trigger's time; the rest in flight.
std::vector<Profile> take(SensorInstance& sensor, int n) {
  std::vector<Profile> profiles;
  for (int k = 0; k < n; ++k) {
    auto p = sensor.next_profile(2s);
    EXPECT_TRUE(p.ok()) << p.error().what();
    if (!p) break;
    profiles.push_back(std::move(p).value());
  }
  return profiles;
}

std::vector<std::uint64_t> frame_ids(const std::vector<Profile>& profiles) {
  std::vector<std::uint64_t> ids;
  for (const Profile& p : profiles) ids.push_back(p.frame_id);
  return ids;
}

TEST_F(LaserProfilometer, DeliversProfilesStampedWithTheirTriggerEdgesInOrder) {
  start("{ frame_rate_hz: 100 }");
  const std::vector<Profile> profiles = take(*sensor_, 8);
  ASSERT_EQ(profiles.size(), 8u);
  const SensorHealthReport h = health();
  EXPECT_EQ(h.frames, 8u);
  EXPECT_EQ(h.dropped_frames, 0u);
  EXPECT_EQ(frame_ids(profiles), (std::vector<std::uint64_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  // Exposures keep their schedule while frames are on the wire: up to three more were fired.
  EXPECT_GE(h.triggers, 8u);
  EXPECT_LE(h.triggers, 8u + 3u);
  for (std::size_t k = 0; k < profiles.size(); ++k) {
    // The fixed pose looks at the default scene: the line crosses most of the image.
    EXPECT_GT(profiles[k].points.size(), 600u) << "frame " << k;
    if (k > 0) {
      EXPECT_GT(profiles[k].trigger_time, profiles[k - 1].trigger_time) << k;
    }
  }
  // Never faster than 100 Hz (exposures are due on a fixed schedule: one that fired late is
  // followed by a shorter gap, so only the mean is bounded).
  const auto span = profiles.back().trigger_time - profiles.front().trigger_time;
  const double mean_ms = std::chrono::duration<double, std::milli>(span).count() / 7.0;
  std::printf("mean trigger spacing %.1f ms (period 10 ms)\n", mean_ms);
  EXPECT_GE(mean_ms, 9.9);
  EXPECT_TRUE(h.laser_on);
  EXPECT_EQ(h.head_state, "operational");
  EXPECT_GT(h.head_temperature_c, 10.0);
  EXPECT_LT(h.head_temperature_c, 60.0);
  EXPECT_TRUE(h.error.empty()) << h.error;

  ASSERT_TRUE(sensor_->deactivate().ok());
  // The status TPDO that follows the switch-off says so.
  for (int i = 0; i < 100 && health().laser_on; ++i) std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(health().laser_on);
}

// Frame 2 never arrives: frame 3 tells, and its profile carries trigger 3's time.
TEST_F(LaserProfilometer, ALostFrameIsReportedAndNeverPairedWithAnotherTriggersTime) {
  start("{ frame_rate_hz: 100, virtual_fault: drop-frame, virtual_fault_at: 2 }");
  const std::vector<Profile> profiles = take(*sensor_, 5);
  ASSERT_EQ(profiles.size(), 5u);
  EXPECT_EQ(frame_ids(profiles), (std::vector<std::uint64_t>{0, 1, 3, 4, 5}));
  for (std::size_t k = 1; k < profiles.size(); ++k)
    EXPECT_GT(profiles[k].trigger_time, profiles[k - 1].trigger_time) << k;
  const SensorHealthReport h = health();
  EXPECT_EQ(h.dropped_frames, 1u);
  EXPECT_EQ(h.frames, 5u);
  EXPECT_GE(h.triggers, h.frames + h.dropped_frames);
}

// One exposure at a time (as on the virtual cell's clock): the lost frame's timeout passes before
// the next exposure fires, so frame 3's time is a frame timeout after frame 1's, not a period.
TEST_F(LaserProfilometer, OneAtATimeTheNextExposureWaitsForTheLostFramesTimeout) {
  start(
      "{ frame_rate_hz: 100, exposures_in_flight: 1, frame_timeout_ms: 150, "
      "virtual_fault: drop-frame, virtual_fault_at: 2 }");
  const std::vector<Profile> profiles = take(*sensor_, 4);
  ASSERT_EQ(profiles.size(), 4u);
  EXPECT_EQ(frame_ids(profiles), (std::vector<std::uint64_t>{0, 1, 3, 4}));
  EXPECT_GE(profiles[2].trigger_time - profiles[1].trigger_time, 150ms);
  const SensorHealthReport h = health();
  EXPECT_EQ(h.dropped_frames, 1u);
  EXPECT_EQ(h.triggers, h.frames + h.dropped_frames);  // nothing else in flight
}

// A camera that sends nothing (a trigger wired to the wrong line, a firewall on the stream) is
// refused when the sensor starts, with the causes to check; one that stops later times out.
TEST_F(LaserProfilometer, ACameraThatSendsNothingIsRefusedAtTheStart) {
  ASSERT_NO_FATAL_FAILURE(instance_with(
      "{ virtual_fault: camera-silent, virtual_fault_at: 0, start_timeout_ms: 300 }"));
  ASSERT_TRUE(sensor_->configure(resolved_).ok());
  const Status s = sensor_->activate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("sent no frame within 300 ms of the start"), std::string::npos)
      << s.error().message;
  EXPECT_NE(s.error().message.find("trigger wiring"), std::string::npos) << s.error().message;
}

TEST_F(LaserProfilometer, ACameraThatFallsSilentTimesOutAndCountsItsLostFrames) {
  start(
      "{ frame_rate_hz: 100, frame_timeout_ms: 50, virtual_fault: camera-silent, "
      "virtual_fault_at: 3 }");
  EXPECT_EQ(take(*sensor_, 3).size(), 3u);
  auto p = sensor_->next_profile(300ms);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().code, ErrorCode::timeout);
  EXPECT_NE(p.error().what().find("no frame from Aravis-Fake"), std::string::npos)
      << p.error().what();
  // Every exposure of those 300 ms expired: at least a few, counted as dropped.
  EXPECT_GE(health().dropped_frames, 3u);
}

// The head goes silent (a cut cable, hung firmware) or overheats: the laser goes off and the
// sensor stops with a message naming the head.
void expect_stop(SensorInstance& sensor, const SensorHealth& health, std::string_view why) {
  std::optional<Error> error;
  for (int k = 0; k < 400 && !error; ++k) {
    auto p = sensor.next_profile(2s);
    if (!p) error = p.error();
  }
  ASSERT_TRUE(error.has_value()) << "the sensor kept delivering profiles";
  EXPECT_NE(error->what().find("laser head 0x21"), std::string::npos) << error->what();
  EXPECT_NE(error->what().find(why), std::string::npos) << error->what();
  const SensorHealthReport h = health.health();
  EXPECT_FALSE(h.laser_on);
  EXPECT_NE(h.error.find(why), std::string::npos) << h.error;
}

TEST_F(LaserProfilometer, HeadSilenceSwitchesTheLaserOffAndStopsTheSensor) {
  start("{ frame_rate_hz: 200, virtual_fault: head-silent, virtual_fault_at: 5 }");
  expect_stop(*sensor_, *sensor_->capability<SensorHealth>(), "no heartbeat");
}

TEST_F(LaserProfilometer, OverTemperatureSwitchesTheLaserOffAndStopsTheSensor) {
  start("{ frame_rate_hz: 200, virtual_fault: over-temperature, virtual_fault_at: 5 }");
  expect_stop(*sensor_, *sensor_->capability<SensorHealth>(), "temperature");
}

// `capture:` writes the head's CAN traffic as pcap (LINKTYPE_CAN_SOCKETCAN); tshark's decoding of
// such files is checked in can_tests and laser_head_tests.
TEST_F(LaserProfilometer, CapturesTheHeadsCanTrafficAsPcap) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("laser-profilometer-" + std::to_string(::getpid()) + ".pcap");
  std::filesystem::remove(file);
  start("{ capture: '" + file.string() + "' }");
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(sensor_->next_profile(2s).ok());
  ASSERT_TRUE(sensor_->deactivate().ok());
  sensor_.reset();  // the laser off, the head stopped, the capture closed
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), {});
  ASSERT_GE(bytes.size(), 24u);
  EXPECT_EQ(bytes[0] | bytes[1] << 8 | bytes[2] << 16 | unsigned(bytes[3]) << 24, 0xa1b23c4du);
  EXPECT_EQ(bytes[20] | bytes[21] << 8, 227);  // LINKTYPE_CAN_SOCKETCAN
  // Boot, configuration, laser on and off, heartbeats both ways: dozens of 16-byte records.
  EXPECT_GT((bytes.size() - 24) / (16 + 16), 20u);
  std::filesystem::remove(file);
}

TEST_F(LaserProfilometer, FaultsNeedTheSimulatedHardware) {
  ASSERT_NO_FATAL_FAILURE(
      instance_with("{ camera: 192.0.2.1, trigger: gpiod, virtual_fault: drop-frame }"));
  const Status s = sensor_->configure(resolved_);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("needs the fake camera"), std::string::npos)
      << s.error().message;
}

}  // namespace
}  // namespace seamtrack::host
