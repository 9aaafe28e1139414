// AravisCamera end to end against the in-process fake GigE Vision camera on 127.0.0.1, triggered
// by the simulated GPIO line: what the plugin will do with a real camera on Line1.
#include "aravis_camera.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fake_camera.hpp"
#include "seamtrack/io/simulated_trigger.hpp"

namespace seamtrack::laser_profilometer {
namespace {

using namespace std::chrono_literals;

constexpr int kWidth = 128;
constexpr int kHeight = 64;

// The image the fake camera serves: the trigger time in the first 8 bytes, then a "laser line"
// with one lit pixel per column whose row depends on the frame ID.
int line_row(std::uint64_t frame_id, int column, int height) {
  return 1 + static_cast<int>((frame_id * 7 + static_cast<std::uint64_t>(column)) %
                              static_cast<std::uint64_t>(height - 1));
}

void draw(std::uint64_t frame_id, Timestamp trigger_time, std::span<std::uint8_t> pixels, int width,
          int height) {
  const std::int64_t ns = trigger_time.ns();
  std::memcpy(pixels.data(), &ns, sizeof ns);
  for (int c = 0; c < width; ++c)
    pixels[static_cast<std::size_t>(line_row(frame_id, c, height) * width + c)] = 255;
}

// Whether a frame holds exactly what draw() drew for it.
::testing::AssertionResult holds_drawn_image(const Frame& f) {
  if (f.width != kWidth || f.height != kHeight || f.pixels.size() != std::size_t(kWidth * kHeight))
    return ::testing::AssertionFailure() << "size " << f.width << "×" << f.height;
  std::int64_t ns = 0;
  std::memcpy(&ns, f.pixels.data(), sizeof ns);
  if (static_cast<std::uint64_t>(ns) != f.device_timestamp_ns)
    return ::testing::AssertionFailure()
           << "stamped trigger time " << ns << " vs frame timestamp " << f.device_timestamp_ns;
  for (int r = 1; r < kHeight; ++r)
    for (int c = 0; c < kWidth; ++c) {
      const std::uint8_t want = r == line_row(f.frame_id, c, kHeight) ? 255 : 0;
      if (f.pixels[static_cast<std::size_t>(r * kWidth + c)] != want)
        return ::testing::AssertionFailure()
               << "frame " << f.frame_id << " pixel (" << c << ", " << r << ")";
    }
  return ::testing::AssertionSuccess();
}

// Another build tree's camera tests may hold the GVCP port for a while: wait for it.
FakeCameraOptions shared_host() {
  FakeCameraOptions o;
  o.port_wait = 60s;
  return o;
}

CameraSettings triggered() {
  CameraSettings s;
  s.trigger = TriggerMode::line;
  s.trigger_source = "Line1";
  s.exposure_us = 350;
  s.roi = {0, 0, kWidth, kHeight};
  return s;
}

class AravisCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto l = io::SimulatedTriggerLine::create(system_clock());
    ASSERT_TRUE(l.ok());
    line = std::move(l).value();
    auto f = FakeCamera::start(system_clock(), draw, shared_host());
    ASSERT_TRUE(f.ok()) << f.error().what();
    fake = std::move(f).value();
    fake->attach(*line);
    auto c = AravisCamera::open({.device = fake->address()});
    ASSERT_TRUE(c.ok()) << c.error().what();
    camera = std::move(c).value();
  }
  void TearDown() override {
    camera.reset();
    fake.reset();
  }

  // Pulses once; the rising edge's time is the trigger time.
  Timestamp trigger() {
    auto t = line->pulse(100us);
    EXPECT_TRUE(t.ok());
    return t.ok() ? *t : Timestamp();
  }
  std::optional<Frame> frame_within(Duration wait = 2s) {
    auto f = camera->next_frame(Timestamp::now() + wait);
    EXPECT_TRUE(f.ok()) << f.error().what();
    if (!f.ok()) return std::nullopt;
    return std::move(f).value();
  }

  std::unique_ptr<io::SimulatedTriggerLine> line;
  std::unique_ptr<FakeCamera> fake;
  std::unique_ptr<AravisCamera> camera;
};

TEST_F(AravisCameraTest, TheConfigurationIsReadBackFromTheCamera) {
  CameraSettings s = triggered();
  s.roi = {16, 8, 96, 40};
  ASSERT_TRUE(camera->configure(s).ok());
  auto back = camera->read_back();
  ASSERT_TRUE(back.ok()) << back.error().what();
  EXPECT_EQ(back->trigger, TriggerMode::line);
  EXPECT_EQ(back->trigger_source, "Line1");
  EXPECT_DOUBLE_EQ(back->exposure_us, 350);
  EXPECT_EQ(back->roi, (RegionOfInterest{16, 8, 96, 40}));
  EXPECT_EQ(back->pixel_format, "Mono8");
  EXPECT_EQ(*camera->feature_string("TriggerMode"), "On");
  EXPECT_EQ(*camera->feature_string("TriggerSelector"), "FrameStart");
  EXPECT_DOUBLE_EQ(*camera->feature_float("ExposureTimeAbs"), 350);
  EXPECT_EQ(*camera->feature_integer("OffsetX"), 16);
}

TEST_F(AravisCameraTest, AnUnknownTriggerSourceIsRefusedNamingTheFeatureAndTheEntries) {
  CameraSettings s = triggered();
  s.trigger_source = "Line7";
  const Status st = camera->configure(s);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("TriggerSource = Line7"), std::string::npos)
      << st.error().what();
  EXPECT_NE(st.error().message.find("Line1"), std::string::npos) << st.error().what();
  EXPECT_NE(st.error().message.find("Aravis-Fake-LASER01"), std::string::npos) << st.error().what();
}

TEST_F(AravisCameraTest, ARegionPastTheSensorIsRefused) {
  CameraSettings s = triggered();
  s.roi = {4000, 0, 128, 64};
  const Status st = camera->configure(s);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("does not fit the sensor"), std::string::npos);
}

TEST_F(AravisCameraTest, TriggeredFramesCarryTheDrawnPixelsAndIncreasingIds) {
  ASSERT_TRUE(camera->configure(triggered()).ok());
  ASSERT_TRUE(camera->start().ok());
  std::uint64_t previous = 0;
  std::vector<Duration> latency;
  for (int i = 0; i < 10; ++i) {
    const Timestamp fired = trigger();
    auto f = frame_within();
    ASSERT_TRUE(f.has_value()) << "no frame for trigger " << i;
    latency.push_back(f->received - fired);
    EXPECT_TRUE(holds_drawn_image(*f));
    EXPECT_EQ(f->device_timestamp_ns, static_cast<std::uint64_t>(fired.ns()));
    EXPECT_EQ(f->index, static_cast<std::uint64_t>(i));
    if (i > 0) {
      EXPECT_EQ(f->frame_id, previous == 65535 ? 1 : previous + 1);
    }
    previous = f->frame_id;
  }
  EXPECT_EQ(camera->counters().frames, 10u);
  EXPECT_EQ(camera->counters().dropped, 0u);
  EXPECT_EQ(fake->counters().triggers, 10u);
  // Edge to frame in the host's hands: the fake camera's trigger poll, drawing, GVSP on loopback.
  std::sort(latency.begin(), latency.end());
  auto us = [](Duration d) {
    return static_cast<int>(std::chrono::duration_cast<std::chrono::microseconds>(d).count());
  };
  RecordProperty("median_trigger_to_frame_us", us(latency[latency.size() / 2]));
  RecordProperty("max_trigger_to_frame_us", us(latency.back()));
}

TEST_F(AravisCameraTest, NTriggersGiveNFramesMatchedById) {
  constexpr int kTriggers = 30;
  CameraSettings s = triggered();
  s.buffer_count = kTriggers + 2;  // a burst read afterwards: every frame needs a buffer
  ASSERT_TRUE(camera->configure(s).ok());
  ASSERT_TRUE(camera->start().ok());
  std::vector<Timestamp> fired;
  for (int i = 0; i < kTriggers; ++i) fired.push_back(trigger());
  for (int i = 0; i < kTriggers; ++i) {
    auto f = frame_within();
    ASSERT_TRUE(f.has_value()) << "frame " << i << " of " << kTriggers << " missing";
    ASSERT_LT(f->index, fired.size());
    EXPECT_EQ(f->index, static_cast<std::uint64_t>(i));
    EXPECT_EQ(f->device_timestamp_ns, static_cast<std::uint64_t>(fired[f->index].ns()));
    EXPECT_TRUE(holds_drawn_image(*f));
  }
  const CameraCounters c = camera->counters();
  EXPECT_EQ(c.frames, static_cast<std::uint64_t>(kTriggers));
  EXPECT_EQ(c.dropped + c.incomplete + c.underruns, 0u);
}

TEST_F(AravisCameraTest, AnInjectedDropIsReportedAndNeverMatchedToTheWrongTrigger) {
  ASSERT_TRUE(camera->configure(triggered()).ok());
  ASSERT_TRUE(camera->start().ok());
  fake->drop_frame_of_trigger(3);
  std::vector<Timestamp> fired;
  for (int i = 0; i < 8; ++i) fired.push_back(trigger());
  std::vector<std::uint64_t> indices;
  for (int i = 0; i < 7; ++i) {
    auto f = frame_within();
    ASSERT_TRUE(f.has_value()) << "frame " << i << " missing";
    indices.push_back(f->index);
    EXPECT_EQ(f->device_timestamp_ns, static_cast<std::uint64_t>(fired[f->index].ns()))
        << "frame with index " << f->index << " paired with another trigger";
    EXPECT_EQ(f->dropped_before, f->index == 4 ? 1u : 0u) << "index " << f->index;
    EXPECT_TRUE(holds_drawn_image(*f));
  }
  EXPECT_EQ(indices, (std::vector<std::uint64_t>{0, 1, 2, 4, 5, 6, 7}));
  EXPECT_EQ(camera->counters().dropped, 1u);
  EXPECT_EQ(fake->counters().dropped, 1u);
  auto none = camera->next_frame(Timestamp::now() + 100ms);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
}

TEST_F(AravisCameraTest, WaitingWithoutATriggerEndsAtTheDeadline) {
  ASSERT_TRUE(camera->configure(triggered()).ok());
  ASSERT_TRUE(camera->start().ok());
  const auto start = std::chrono::steady_clock::now();
  auto f = camera->next_frame(Timestamp::now() + 200ms);
  const auto waited = std::chrono::steady_clock::now() - start;
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f->has_value());
  EXPECT_GE(waited, 199ms);
  EXPECT_LT(waited, 700ms);
  EXPECT_EQ(camera->counters().timeouts, 1u);
}

TEST_F(AravisCameraTest, StopAndStartAgainDeliversFramesCountedFromTheNewStart) {
  ASSERT_TRUE(camera->configure(triggered()).ok());
  for (int round = 0; round < 2; ++round) {
    ASSERT_TRUE(camera->start().ok());
    for (int i = 0; i < 3; ++i) {
      trigger();
      auto f = frame_within();
      ASSERT_TRUE(f.has_value()) << "round " << round << " frame " << i;
      EXPECT_EQ(f->index, static_cast<std::uint64_t>(i));
      EXPECT_TRUE(holds_drawn_image(*f));
    }
    ASSERT_TRUE(camera->stop().ok());
  }
  EXPECT_EQ(camera->counters().frames, 6u);
}

TEST_F(AravisCameraTest, EdgesWhileStoppedExposeNothing) {
  ASSERT_TRUE(camera->configure(triggered()).ok());
  trigger();
  EXPECT_EQ(fake->counters().ignored, 1u);
  ASSERT_TRUE(camera->start().ok());
  auto f = camera->next_frame(Timestamp::now() + 300ms);
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f->has_value()) << "a frame for an edge that came before start";
}

TEST_F(AravisCameraTest, AFrameHeldPastThePoolIsCountedNotLostSilently) {
  CameraSettings s = triggered();
  s.buffer_count = 2;
  ASSERT_TRUE(camera->configure(s).ok());
  ASSERT_TRUE(camera->start().ok());
  std::vector<Frame> held;
  for (int i = 0; i < 2; ++i) {
    trigger();
    auto f = frame_within();
    ASSERT_TRUE(f.has_value());
    held.push_back(std::move(*f));
  }
  trigger();  // no free buffer for this frame
  std::this_thread::sleep_for(100ms);
  held.clear();  // both buffers back in the pool
  trigger();
  auto f = frame_within();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->index, 3u);
  EXPECT_EQ(f->dropped_before, 1u);
  const CameraCounters c = camera->counters();
  EXPECT_EQ(c.dropped, 1u);
  EXPECT_GE(c.underruns, 1u);
}

TEST_F(AravisCameraTest, FreeRunDeliversFramesWithoutTriggers) {
  CameraSettings s = triggered();
  s.trigger = TriggerMode::free_run;
  s.frame_rate_hz = 50;
  ASSERT_TRUE(camera->configure(s).ok());
  EXPECT_EQ(*camera->feature_string("TriggerMode"), "Off");
  ASSERT_TRUE(camera->start().ok());
  for (int i = 0; i < 5; ++i) {
    auto f = frame_within();
    ASSERT_TRUE(f.has_value()) << "free-run frame " << i;
    EXPECT_TRUE(holds_drawn_image(*f));
  }
}

TEST_F(AravisCameraTest, IllegalCallsAreRefusedWithTheState) {
  auto early = camera->next_frame(Timestamp::now());
  ASSERT_FALSE(early.ok());
  EXPECT_EQ(early.error().code, ErrorCode::invalid_state);
  EXPECT_EQ(camera->start().error().code, ErrorCode::invalid_state);  // not configured
  ASSERT_TRUE(camera->configure(triggered()).ok());
  ASSERT_TRUE(camera->start().ok());
  const Status again = camera->configure(triggered());
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().code, ErrorCode::invalid_state);
}

TEST_F(AravisCameraTest, TheCameraOpensByItsDeviceIdToo) {
  camera.reset();
  auto c = AravisCamera::open({.device = fake->device_id()});
  ASSERT_TRUE(c.ok()) << c.error().what();
  EXPECT_NE((*c)->describe().find("Aravis-Fake-LASER01"), std::string::npos) << (*c)->describe();
}

// Simulated time, as in the virtual cell: it moves only when someone sleeps.
class ManualClock final : public Clock {
 public:
  [[nodiscard]] Timestamp now() const override { return Timestamp::from_ns(ns_.load()); }
  void sleep_for(Duration d) override { ns_ += std::max<std::int64_t>(0, d.count()); }

 private:
  std::atomic<std::int64_t> ns_{1'000'000'000};
};

TEST(FakeCameraOnSimulatedTime, FramesCarryTheSimulatedEdgeTime) {
  ManualClock clock;
  auto line = io::SimulatedTriggerLine::create(clock);
  ASSERT_TRUE(line.ok());
  auto fake = FakeCamera::start(clock, draw, shared_host());
  ASSERT_TRUE(fake.ok()) << fake.error().what();
  (*fake)->attach(**line);
  auto camera = AravisCamera::open({.device = (*fake)->address()});
  ASSERT_TRUE(camera.ok()) << camera.error().what();
  ASSERT_TRUE((*camera)->configure(triggered()).ok());
  ASSERT_TRUE((*camera)->start().ok());
  for (int i = 0; i < 3; ++i) {
    clock.sleep_for(10ms);  // the cell's frame period, in simulated time
    auto fired = (*line)->pulse(100us);
    ASSERT_TRUE(fired.ok());
    auto f = (*camera)->next_frame(Timestamp::now() + 2s);
    ASSERT_TRUE(f.ok() && f->has_value()) << "frame " << i;
    EXPECT_EQ((*f)->device_timestamp_ns, static_cast<std::uint64_t>(fired->ns()));
    EXPECT_EQ(fired->ns(), 1'000'000'000 + (i + 1) * 10'000'000 + i * 100'000);
    EXPECT_TRUE(holds_drawn_image(**f));
  }
}

TEST(FakeCameraStart, ASecondCameraOnTheHostIsRefusedNamingThePort) {
  auto first = FakeCamera::start(system_clock(), draw, shared_host());
  ASSERT_TRUE(first.ok()) << first.error().what();
  FakeCameraOptions o;
  o.serial = "LASER02";
  auto second = FakeCamera::start(system_clock(), draw, o);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find("127.0.0.1:3956 (GVCP) is in use"), std::string::npos)
      << second.error().what();
}

TEST(AravisCameraOpen, AnUnknownDeviceIsNamedInTheError) {
  auto c = AravisCamera::open({.device = "No-Such-Camera-42"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("No-Such-Camera-42"), std::string::npos) << c.error().what();
}

}  // namespace
}  // namespace seamtrack::laser_profilometer
