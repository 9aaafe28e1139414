// The camera parts that need no camera: settings checks, block-ID bookkeeping, frame buffers going
// back to their pool, and the fake camera's GenICam adjustment.
#include "camera.hpp"

#include <gtest/gtest.h>

#include "fake_camera.hpp"

namespace seamtrack::laser_profilometer {
namespace {

TEST(LaserCameraSettings, DefaultsAreValid) {
  EXPECT_TRUE(CameraSettings{}.validate().ok());
}

TEST(LaserCameraSettings, EachRuleNamesItsField) {
  auto message = [](CameraSettings s) { return s.validate().error().message; };
  CameraSettings s;
  s.exposure_us = 0;
  EXPECT_NE(message(s).find("exposure_us = 0"), std::string::npos);
  s = {};
  s.pixel_format = "Mono16";
  EXPECT_NE(message(s).find("pixel_format = Mono16"), std::string::npos);
  s = {};
  s.roi.x = -1;
  EXPECT_NE(message(s).find("roi"), std::string::npos);
  s = {};
  s.buffer_count = 1;
  EXPECT_NE(message(s).find("buffer_count = 1"), std::string::npos);
  s = {};
  s.trigger = TriggerMode::free_run;
  s.frame_rate_hz = 0;
  EXPECT_NE(message(s).find("frame_rate_hz = 0"), std::string::npos);
}

TEST(FrameIdTracker, ConsecutiveIdsHaveNoGap) {
  FrameIdTracker t;
  EXPECT_EQ(t.next(100).index, 0u);
  const auto step = t.next(101);
  EXPECT_EQ(step.index, 1u);
  EXPECT_EQ(step.missing, 0u);
}

TEST(FrameIdTracker, AGapIsCountedAndTheIndexSkipsIt) {
  FrameIdTracker t;
  (void)t.next(10);
  const auto step = t.next(13);
  EXPECT_EQ(step.missing, 2u);
  EXPECT_EQ(step.index, 3u);
}

TEST(FrameIdTracker, SixteenBitIdsWrapFrom65535To1) {
  FrameIdTracker t;
  (void)t.next(65534);
  EXPECT_EQ(t.next(65535).missing, 0u);
  const auto wrapped = t.next(1);
  EXPECT_EQ(wrapped.missing, 0u);
  EXPECT_FALSE(wrapped.restarted);
  EXPECT_EQ(wrapped.index, 2u);
  (void)t.next(65535 - 1);  // far back: not a wrap
  FrameIdTracker u;
  (void)u.next(65534);
  const auto gap = u.next(2);  // 65535 and 1 lost
  EXPECT_EQ(gap.missing, 2u);
  EXPECT_EQ(gap.index, 3u);
}

TEST(FrameIdTracker, AnIdGoingBackRestartsTheCount) {
  FrameIdTracker t;
  (void)t.next(500);
  const auto step = t.next(20);
  EXPECT_TRUE(step.restarted);
  EXPECT_EQ(step.missing, 0u);
}

class CountingPool final : public Frame::Pool {
 public:
  void give_back(void* buffer) noexcept override {
    ++returned;
    last = buffer;
  }
  int returned = 0;
  void* last = nullptr;
};

TEST(LaserCameraFrame, ItsBufferGoesBackOnceOnReleaseOrDestruction) {
  auto pool = std::make_shared<CountingPool>();
  int a = 0;
  int b = 0;
  {
    Frame f(pool, &a);
    Frame g = std::move(f);
    EXPECT_EQ(pool->returned, 0);
    g.release();
    EXPECT_EQ(pool->returned, 1);
    EXPECT_EQ(pool->last, &a);
    g.release();
    EXPECT_EQ(pool->returned, 1);
    Frame h(pool, &b);
  }
  EXPECT_EQ(pool->returned, 2);
  EXPECT_EQ(pool->last, &b);
}

TEST(AdjustFakeCameraXml, RenamesSoftwareToLine1AndAddsExposureTime) {
  const std::string xml =
      "<Category><pFeature>ExposureTimeAbs</pFeature></Category>"
      "<Enumeration Name=\"TriggerSource\"><EnumEntry Name=\"Line0\"><Value>0</Value></EnumEntry>"
      "<EnumEntry Name=\"Software\"><Value>1</Value></EnumEntry></Enumeration>"
      "<Float Name=\"ExposureTimeAbs\"><pValue>ExposureTimeAbsConverter</pValue></Float>";
  auto adjusted = adjust_fake_camera_xml(xml);
  ASSERT_TRUE(adjusted.ok()) << adjusted.error().what();
  EXPECT_NE(adjusted->find("<EnumEntry Name=\"Line1\"><Value>1</Value>"), std::string::npos);
  EXPECT_EQ(adjusted->find("\"Software\""), std::string::npos);
  EXPECT_NE(adjusted->find("<Float Name=\"ExposureTime\""), std::string::npos);
  EXPECT_NE(adjusted->find("<pFeature>ExposureTime</pFeature>"), std::string::npos);
}

TEST(AdjustFakeCameraXml, AnXmlWithoutTheSoftwareEntryIsRefusedByName) {
  auto adjusted = adjust_fake_camera_xml(
      "<Enumeration Name=\"TriggerSource\"><EnumEntry Name=\"Line0\"/></Enumeration>");
  ASSERT_FALSE(adjusted.ok());
  EXPECT_NE(adjusted.error().message.find("TriggerSource entry Software"), std::string::npos);
}

}  // namespace
}  // namespace seamtrack::laser_profilometer
