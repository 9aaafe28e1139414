#include "seamtrack/pose_buffer.hpp"

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace seamtrack {
namespace {

using namespace std::chrono_literals;

const Timestamp kT0 = Timestamp::from_ns(10'000'000'000);

// A robot moving along X at 100 mm/s and turning about Z at 10 deg/s.
Pose truth(Duration since_t0) {
  const double s = static_cast<double>(since_t0.count()) * 1e-9;
  return pose_from_yaskawa({100.0 * s, 5.0, 300.0, 180.0, 0.0, 10.0 * s});
}

// 100 samples, one every 4 ms from kT0 (0 .. 396 ms).
void fill(PoseBuffer& buffer) {
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(buffer.push({kT0 + i * 4ms, truth(i * 4ms)}).ok());
}

TEST(PoseBufferOptions, DefaultsAreValidAndBrokenFieldsAreNamed) {
  EXPECT_TRUE(PoseBufferOptions{}.validate().ok());
  PoseBufferOptions o;
  o.capacity = 1;
  o.max_gap = Duration::zero();
  o.max_extrapolation = -1ms;
  const Status s = o.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "capacity = 1: must be >= 2; max_gap_ms = 0: must be > 0; max_extrapolation_ms = -1: "
            "must be >= 0");
}

TEST(PoseBuffer, InterpolatesBetweenSamples) {
  PoseBuffer buffer;
  fill(buffer);
  // 10 ms lies between the samples at 8 and 12 ms; the motion is linear, so the result is exact.
  auto p = buffer.pose_at(kT0 + 10ms);
  ASSERT_TRUE(p.ok()) << p.error().what();
  EXPECT_NEAR(p->translation().x(), 1.0, 1e-9);                         // 100 mm/s * 10 ms
  EXPECT_NEAR(to_yaskawa(*p).rz_deg, 0.1, 1e-9);                        // 10 deg/s * 10 ms
  EXPECT_TRUE(buffer.pose_at(kT0 + 8ms)->isApprox(truth(8ms), 1e-12));  // exactly on a sample
  EXPECT_TRUE(buffer.pose_at(kT0 + 123456us)->isApprox(truth(123456us), 1e-9));
}

TEST(PoseBuffer, AppliesTheCameraToRobotTimeOffset) {
  PoseBufferOptions o;
  o.time_offset = 3ms;  // the camera sees the motion 3 ms after the robot reported it
  PoseBuffer buffer(o);
  fill(buffer);
  EXPECT_TRUE(buffer.pose_at(kT0 + 23ms)->isApprox(truth(20ms), 1e-9));
}

TEST(PoseBuffer, ExtrapolatesAtTheLastVelocityWithinTheLimitOnly) {
  PoseBuffer buffer;
  fill(buffer);  // newest sample at 396 ms, limit 10 ms
  auto p = buffer.pose_at(kT0 + 402ms);
  ASSERT_TRUE(p.ok()) << p.error().what();
  EXPECT_TRUE(p->isApprox(truth(402ms), 1e-9));  // constant velocity: exact
  const auto late = buffer.pose_at(kT0 + 407ms);
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.error().code, ErrorCode::unavailable);
  EXPECT_NE(late.error().message.find("is 11.0 ms after the newest pose; at most 10.0 ms may be "
                                      "extrapolated"),
            std::string::npos)
      << late.error().message;
}

TEST(PoseBuffer, RefusesToBridgeAGapInTheStream) {
  PoseBuffer buffer;
  ASSERT_TRUE(buffer.push({kT0, truth(0ms)}).ok());
  ASSERT_TRUE(buffer.push({kT0 + 80ms, truth(80ms)}).ok());  // 80 ms > max_gap 50 ms
  const auto p = buffer.pose_at(kT0 + 40ms);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("falls in a gap of 80.0 ms in the pose stream"),
            std::string::npos);
  EXPECT_FALSE(buffer.pose_at(kT0 + 85ms).ok());  // and no velocity across it
}

TEST(PoseBuffer, ForgetsTheOldestBeyondItsCapacity) {
  PoseBufferOptions o;
  o.capacity = 10;
  PoseBuffer buffer(o);
  fill(buffer);
  EXPECT_EQ(buffer.size(), 10u);
  const auto old = buffer.pose_at(kT0 + 100ms);
  ASSERT_FALSE(old.ok());
  EXPECT_EQ(old.error().code, ErrorCode::not_found);
  EXPECT_TRUE(buffer.pose_at(kT0 + 370ms).ok());  // the last ten cover 360..396 ms
  EXPECT_EQ(buffer.newest()->time, kT0 + 396ms);
}

TEST(PoseBuffer, RefusesSamplesOutOfOrderAndNonFinitePoses) {
  PoseBuffer buffer;
  EXPECT_EQ(buffer.pose_at(kT0).error().code, ErrorCode::unavailable);
  ASSERT_TRUE(buffer.push({kT0, truth(0ms)}).ok());
  EXPECT_EQ(buffer.push({kT0, truth(0ms)}).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(buffer.push({kT0 - 1ms, truth(0ms)}).error().code, ErrorCode::invalid_argument);
  Pose bad = truth(1ms);
  bad.translation().x() = NAN;
  EXPECT_EQ(buffer.push({kT0 + 1ms, bad}).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(buffer.size(), 1u);
}

TEST(PoseBuffer, OneProducerAndSeveralReadersSeeConsistentPoses) {
  PoseBufferOptions o;
  o.capacity = 256;
  PoseBuffer buffer(o);
  constexpr int kSamples = 5000;
  constexpr int kReaders = 3;
  std::atomic<int> produced{0}, ready{0};
  std::thread producer([&] {
    while (ready < kReaders) std::this_thread::yield();  // start together
    for (int i = 0; i < kSamples; ++i) {
      ASSERT_TRUE(buffer.push({kT0 + i * 1ms, truth(i * 1ms)}).ok());
      produced = i + 1;
      if (i % 16 == 0) std::this_thread::yield();  // let the readers in between pushes
    }
  });
  std::atomic<int> checked{0}, wrong{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < kReaders; ++r)
    readers.emplace_back([&, r] {
      ++ready;
      // Reads while the producer runs, and at least 1000 answered reads per reader.
      for (int mine = 0; mine < 1000 || produced < kSamples;) {
        std::this_thread::yield();  // readers poll; they must not starve the producer of CPU
        const int n = produced;
        if (n < 10) continue;
        const Duration at = std::chrono::microseconds((n - 5) * 1000 + 250 * r);
        if (auto p = buffer.pose_at(kT0 + at)) {
          ++mine;
          ++checked;
          if (!p->isApprox(truth(at), 1e-9)) ++wrong;  // a torn read would not be on the path
        }
      }
    });
  producer.join();
  for (auto& t : readers) t.join();
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(checked, 3 * 1000);
}

}  // namespace
}  // namespace seamtrack
