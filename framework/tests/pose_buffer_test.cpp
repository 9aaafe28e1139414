#include "seamtrack/pose_buffer.hpp"

#include <atomic>
#include <cmath>
#include <random>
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
  o.smoothing = -1ms;
  const Status s = o.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "capacity = 1: must be >= 2; max_gap_ms = 0: must be > 0; max_extrapolation_ms = -1: "
            "must be >= 0; smoothing_ms = -1: must be >= 0");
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

// Accelerating along X at 500 mm/s^2 from 20 mm/s while turning about Z at 10 deg/s.
Pose accelerating(Duration since_t0) {
  const double s = static_cast<double>(since_t0.count()) * 1e-9;
  return pose_from_yaskawa({20.0 * s + 250.0 * s * s, 5.0, 300.0, 180.0, 0.0, 10.0 * s});
}

TEST(PoseBuffer, SmoothingPassesAnAcceleratingMotionUnbiased) {
  PoseBufferOptions o;
  o.smoothing = 40ms;
  PoseBuffer buffer(o);
  for (int i = 0; i < 100; ++i)
    ASSERT_TRUE(buffer.push({kT0 + i * 4ms, accelerating(i * 4ms)}).ok());
  // A quadratic path is fitted exactly; plain interpolation would cut its curve by a dt^2 / 8
  // (1 um here).
  for (Duration t : {Duration(21ms), Duration(123456us), Duration(201ms), Duration(370ms)}) {
    auto p = buffer.pose_at(kT0 + t);
    ASSERT_TRUE(p.ok()) << p.error().what();
    EXPECT_LT((p->translation() - accelerating(t).translation()).norm(), 1e-9);
    EXPECT_TRUE(p->linear().isApprox(accelerating(t).linear(), 1e-9));
  }
}

TEST(PoseBuffer, SmoothingAveragesTheNoiseOfReportedPosesAndTheirStamps) {
  // 250 Hz, each reported position off by 0.05 mm per axis and each stamp by 2 ms (the virtual
  // cell's paper noise): at 100 mm/s the stamp alone is 0.2 mm along the travel.
  std::mt19937 random(3);
  std::normal_distribution<double> position(0.0, 0.05), stamp_ms(0.0, 2.0);
  PoseBufferOptions plain_options;
  plain_options.capacity = 1000;
  PoseBufferOptions smooth_options = plain_options;
  smooth_options.smoothing = 100ms;
  PoseBuffer plain(plain_options), smooth(smooth_options);
  Timestamp last = kT0 - 1ms;
  for (int i = 0; i < 500; ++i) {
    const Duration at = i * 4ms;
    Pose reported = truth(at);
    reported.translation() += Eigen::Vector3d(position(random), position(random), position(random));
    Timestamp stamped = kT0 + at + std::chrono::microseconds(std::lround(1000 * stamp_ms(random)));
    if (stamped <= last) stamped = last + 1us;  // stamps stay in order
    last = stamped;
    ASSERT_TRUE(plain.push({stamped, reported}).ok());
    ASSERT_TRUE(smooth.push({stamped, reported}).ok());
  }
  double plain_sum = 0, smooth_sum = 0;
  int n = 0;
  for (Duration t = 300ms; t < 1700ms; t += 1ms, ++n) {
    const Eigen::Vector3d exact = truth(t).translation();
    plain_sum += (plain.pose_at(kT0 + t)->translation() - exact).squaredNorm();
    smooth_sum += (smooth.pose_at(kT0 + t)->translation() - exact).squaredNorm();
  }
  const double plain_rms = std::sqrt(plain_sum / n), smooth_rms = std::sqrt(smooth_sum / n);
  // 50 samples within +-100 ms: the quadratic fit's noise at its centre is 1.5 / sqrt(50) of
  // one sample's.
  EXPECT_GT(plain_rms, 0.15);
  EXPECT_LT(smooth_rms, 0.3 * plain_rms) << plain_rms << " " << smooth_rms;
}

TEST(PoseBuffer, SmoothingDoesNotRoundOffAStart) {
  // At rest, then at 50 mm/s from 200 ms on (a move without a ramp), with 0.02 mm of noise: a
  // quadratic across the start would cut the corner by about 0.09 v w = 0.45 mm at the start.
  std::mt19937 random(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  PoseBufferOptions o;
  o.smoothing = 100ms;
  PoseBuffer buffer(o);
  auto x_at = [](double s) { return s < 0.2 ? 0.0 : 50.0 * (s - 0.2); };
  for (int i = 0; i < 200; ++i) {
    Pose p = pose_from_yaskawa({x_at(0.004 * i) + noise(random), 5.0, 300.0, 180.0, 0.0, 0.0});
    ASSERT_TRUE(buffer.push({kT0 + i * 4ms, p}).ok());
  }
  double worst_near = 0;
  for (Duration t = 100ms; t <= 300ms; t += 1ms) {
    const double s = static_cast<double>(t.count()) * 1e-9;
    worst_near =
        std::max(worst_near, std::abs(buffer.pose_at(kT0 + t)->translation().x() - x_at(s)));
  }
  EXPECT_LT(worst_near, 0.1);  // the samples' own noise, interpolated: no corner cut
  // Far from the start the fit smooths as before.
  double sum = 0;
  int n = 0;
  for (Duration t = 400ms; t <= 650ms; t += 1ms, ++n) {
    const double s = static_cast<double>(t.count()) * 1e-9;
    sum += std::pow(buffer.pose_at(kT0 + t)->translation().x() - x_at(s), 2);
  }
  EXPECT_LT(std::sqrt(sum / n), 0.01);
}

TEST(PoseBuffer, SmoothingFallsBackToInterpolationAtTheEndsAndAcrossGaps) {
  PoseBufferOptions o;
  o.smoothing = 40ms;
  PoseBuffer buffer(o);
  PoseBuffer plain;
  for (int i = 0; i < 100; ++i) {
    // Off the straight path by a zigzag, so that a fit and an interpolation differ.
    Pose p = truth(i * 4ms);
    p.translation().y() += (i % 2 ? 0.1 : -0.1);
    const Timestamp at = kT0 + i * 4ms + (i >= 50 ? 100ms : Duration::zero());  // a gap after 49
    ASSERT_TRUE(buffer.push({at, p}).ok());
    ASSERT_TRUE(plain.push({at, p}).ok());
  }
  // Two samples after t before the end of the stream, and before the gap: interpolated.
  for (Duration t : {Duration(391ms + 100ms), Duration(190ms)})
    EXPECT_TRUE(buffer.pose_at(kT0 + t)->isApprox(*plain.pose_at(kT0 + t), 1e-12));
  // In the middle of the first run the fit smooths the zigzag out; on a sample, interpolation
  // returns the sample.
  EXPECT_NEAR(buffer.pose_at(kT0 + 100ms)->translation().y(), 5.0, 0.01);
  EXPECT_NEAR(plain.pose_at(kT0 + 100ms)->translation().y(), 5.1, 1e-9);
}

TEST(PoseBuffer, SmoothingDoesNotReachAcrossAGap) {
  // A 100 ms window and a 60 ms hole in the stream (more than the 50 ms max_gap): the samples
  // after the hole, 1 mm off the path, must not pull the fit before it.
  PoseBufferOptions o;
  o.smoothing = 100ms;
  PoseBuffer buffer(o);
  for (int i = 0; i < 100; ++i) {
    const bool after_hole = i >= 50;
    Pose p = truth(i * 4ms);
    if (after_hole) p.translation().y() += 1.0;
    ASSERT_TRUE(buffer.push({kT0 + i * 4ms + (after_hole ? 56ms : Duration::zero()), p}).ok());
  }
  // 170 ms: seven samples before the hole (172 .. 196 ms), the hole's far side 60 ms on.
  EXPECT_NEAR(buffer.pose_at(kT0 + 170ms)->translation().y(), 5.0, 1e-6);
  EXPECT_NEAR(buffer.pose_at(kT0 + 280ms)->translation().y(), 6.0, 1e-6);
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
