#include "seamtrack/tracking/tracker.hpp"

#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

namespace seamtrack::tracking {
namespace {

using std::chrono::milliseconds;

TEST(LookAheadBuffer, KeepsSamplesOrderedByDistanceAndDropsTheOldestWhenFull) {
  LookAheadBuffer buffer(16);
  for (double s : {1.0, 2.0, 1.5, 3.0, 2.9, 0.5}) buffer.push({s, s, 0, {}, 1});
  auto [first, last] = buffer.range(-10, 10);
  std::vector<double> order;
  for (auto it = first; it != last; ++it) order.push_back(it->s_mm);
  EXPECT_EQ(order, (std::vector<double>{0.5, 1.0, 1.5, 2.0, 2.9, 3.0}));
  auto [a, b] = buffer.range(1.2, 2.9);
  EXPECT_EQ(std::distance(a, b), 3);
  buffer.drop_before(1.6);
  EXPECT_EQ(buffer.size(), 3u);
  EXPECT_DOUBLE_EQ(buffer.front_s(), 2.0);
  for (int i = 0; i < 20; ++i) buffer.push({10.0 + i, 0, 0, {}, 1});
  EXPECT_EQ(buffer.size(), 16u);
  EXPECT_EQ(buffer.overflowed(), 7u);
  EXPECT_DOUBLE_EQ(buffer.front_s(), 14.0);
}

// The virtual run of a tracker: the laser line `look_ahead` ahead of the torch, both moving at
// `speed` along a straight reference from (0, 0, 0) along +X; the true seam deviates by
// seam(s) = (lateral, vertical) and is measured every `step` mm while `seen(s)` holds.
struct VirtualRun {
  double speed = 10, look_ahead = 30, step = 0.01;
  std::function<Eigen::Vector2d(double)> seam = [](double) { return Eigen::Vector2d(0, 0); };
  std::function<bool(double)> seen = [](double) { return true; };
  std::function<double()> noise = [] { return 0.0; };
  std::vector<Correction> corrections;

  // Torch from s = from to s = to; a correction every `step` of travel.
  void go(Tracker& tracker, double from, double to) {
    for (double torch = from; torch <= to + 1e-9; torch += step) {
      const double laser = torch + look_ahead;
      const Timestamp now = Timestamp::from_ns(std::llround((torch - from) / speed * 1e9) + 1);
      const Eigen::Vector2d d = seam(laser);
      // Lateral along the frame's Y, which is −Y of the base for this seam.
      if (seen(laser))
        tracker.add(Eigen::Vector3d(laser, -(d.x() + noise()), d.y() + noise()), now, 0.9);
      corrections.push_back(tracker.update(torch, now));
      if (corrections.back().state == TrackState::lost) return;
    }
  }
};

Tracker straight_tracker(const TrackerOptions& options = {}) {
  auto path = SeamPath::straight({0, 0, 0}, {500, 0, 0}, Eigen::Vector3d::UnitZ());
  return Tracker(*path, options);
}

TEST(Tracker, FollowsAnOffsetSeamAndReportsTheOffsetInTheBaseFrame) {
  Tracker tracker = straight_tracker();
  VirtualRun run;
  run.seam = [](double) { return Eigen::Vector2d(1.5, -0.5); };
  run.go(tracker, -30, 100);
  const Correction& c = run.corrections.back();
  EXPECT_EQ(c.state, TrackState::tracking);
  EXPECT_NEAR(c.lateral_mm, 1.5, 1e-9);
  EXPECT_NEAR(c.vertical_mm, -0.5, 1e-9);
  EXPECT_TRUE(c.offset_mm.isApprox(Eigen::Vector3d(0, -1.5, -0.5), 1e-9));
  // From the start the change was limited to 0.2 mm per mm: 1.5 mm needs 7.5 mm of travel.
  const Correction& early = run.corrections[static_cast<std::size_t>(5.0 / run.step)];
  EXPECT_NEAR(early.lateral_mm, 1.0, 0.01);
  EXPECT_TRUE(early.rate_limited);
  EXPECT_EQ(tracker.stats().limited, 0u);
}

TEST(Tracker, ACorrectionBeyondTheLimitIsClampedAndFlagged) {
  TrackerOptions options;
  options.limit_mm = 5;
  Tracker tracker = straight_tracker(options);
  VirtualRun run;
  run.seam = [](double s) { return Eigen::Vector2d(s > 50 ? 8.0 : 1.0, s > 50 ? -6.0 : 0.0); };
  run.go(tracker, -30, 150);
  double largest = 0;
  for (const Correction& c : run.corrections) {
    largest = std::max({largest, std::abs(c.lateral_mm), std::abs(c.vertical_mm)});
    EXPECT_LE(c.offset_mm.cwiseAbs().maxCoeff(), 5 + 1e-12);
  }
  EXPECT_DOUBLE_EQ(largest, 5);
  const Correction& c = run.corrections.back();
  EXPECT_TRUE(c.limited);
  EXPECT_DOUBLE_EQ(c.lateral_mm, 5);
  EXPECT_DOUBLE_EQ(c.vertical_mm, -5);
  EXPECT_GT(tracker.stats().limited, 0u);
}

TEST(Tracker, EveryCorrectionCarriesTheAgeOfItsData) {
  // 30 mm of look-ahead at 10 mm/s: the data under the torch was measured 3 s earlier.
  Tracker tracker = straight_tracker();
  VirtualRun run;
  run.go(tracker, -30, 60);
  for (std::size_t i = static_cast<std::size_t>(40 / run.step); i < run.corrections.size(); ++i)
    EXPECT_NEAR(std::chrono::duration<double>(run.corrections[i].age).count(), 3.0, 0.01) << i;
  // Twice the speed, half the age.
  Tracker fast = straight_tracker();
  VirtualRun quick;
  quick.speed = 20;
  quick.go(fast, -30, 60);
  EXPECT_NEAR(std::chrono::duration<double>(quick.corrections.back().age).count(), 1.5, 0.01);
}

TEST(Tracker, HoldsTheLastCorrectionForTheGraceDistanceThenStops) {
  TrackerOptions options;
  options.grace_mm = 5;
  options.window_mm = 2;  // the distances below are for a window of ±1 mm
  Tracker tracker = straight_tracker(options);
  VirtualRun run;
  run.seam = [](double) { return Eigen::Vector2d(0.8, 0.3); };
  run.seen = [](double s) { return s < 100; };  // the seam ends (or is lost) at s = 100
  run.go(tracker, -30, 200);
  const Correction& stop = run.corrections.back();
  ASSERT_EQ(stop.state, TrackState::lost);
  // The window reaches 1 mm past the torch: the last good correction is at s ≈ 99 + 1.
  EXPECT_NEAR(stop.s_mm, 100 + 5, 1.1);
  EXPECT_NEAR(stop.lateral_mm, 0.8, 1e-9);
  EXPECT_NEAR(stop.vertical_mm, 0.3, 1e-9);
  EXPECT_NE(stop.message.find("no seam at s = "), std::string::npos) << stop.message;
  bool held = false;
  // The first two updates come before the window holds 3 samples; from then on only the seam's
  // end makes it hold.
  for (const Correction& c : run.corrections) {
    if (c.s_mm < -29.95) continue;
    if (c.state == TrackState::holding) {
      held = true;
      EXPECT_NEAR(c.lateral_mm, 0.8, 1e-9);
      EXPECT_GT(c.s_mm, 98.0);
      // The held data keeps ageing: 3 s of look-ahead plus the time since.
      EXPECT_GT(c.age, milliseconds(3000));
    }
    if (c.s_mm < 98) {
      EXPECT_EQ(c.state, TrackState::tracking) << c.s_mm;
    }
  }
  EXPECT_TRUE(held);
  EXPECT_NEAR(tracker.stats().max_held_mm, 5, 0.02);
}

TEST(Tracker, ASeamThatReturnsWithinTheGraceDistanceIsTrackedOn) {
  Tracker tracker = straight_tracker();
  VirtualRun run;
  run.seam = [](double) { return Eigen::Vector2d(-0.4, 0); };
  run.seen = [](double s) { return s < 80 || s > 83; };  // a 3 mm spatter shadow
  run.go(tracker, -30, 150);
  EXPECT_EQ(run.corrections.back().state, TrackState::tracking);
  EXPECT_NEAR(run.corrections.back().lateral_mm, -0.4, 1e-9);
  EXPECT_GT(tracker.stats().holding, 0u);
  EXPECT_LT(tracker.stats().max_held_mm, 3.5);
}

TEST(Tracker, WeakSamplesCountAsNoSeam) {
  TrackerOptions options;
  options.min_confidence = 0.95;  // above the run's 0.9
  Tracker tracker = straight_tracker(options);
  VirtualRun run;
  run.go(tracker, -30, 100);
  EXPECT_EQ(run.corrections.back().state, TrackState::lost);
  EXPECT_EQ(tracker.stats().weak_samples, tracker.stats().samples);
}

TEST(Tracker, TheMedianKeepsSpatterOutOfTheCorrection) {
  Tracker tracker = straight_tracker();
  VirtualRun run;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> n(0, 0.03);
  // 20 % of the samples are spatter 2–4 mm off; the rest have 0.03 mm of noise.
  run.noise = [&] { return u(rng) < 0.2 ? 2 + 2 * u(rng) : n(rng); };
  run.seam = [](double) { return Eigen::Vector2d(1.0, 0.5); };
  run.go(tracker, -30, 120);
  for (std::size_t i = static_cast<std::size_t>(60 / run.step); i < run.corrections.size(); ++i) {
    EXPECT_NEAR(run.corrections[i].lateral_mm, 1.0, 0.1) << i;
    EXPECT_NEAR(run.corrections[i].vertical_mm, 0.5, 0.1) << i;
  }
}

TEST(Tracker, FollowsASlowlyCurvingSeamWithinTheRateLimit) {
  Tracker tracker = straight_tracker();
  VirtualRun run;
  // A 3 mm sway over 200 mm: the steepest slope, 0.047, is below the 0.2 limit.
  run.seam = [](double s) { return Eigen::Vector2d(3 * std::sin(s / 64), 0); };
  run.go(tracker, -30, 300);
  double worst = 0;
  for (const Correction& c : run.corrections)
    if (c.s_mm > 20) worst = std::max(worst, std::abs(c.lateral_mm - 3 * std::sin(c.s_mm / 64)));
  EXPECT_LT(worst, 1e-3);  // the window's median on a smooth seam: the seam itself
}

TEST(TrackerOptions, RefuseNonsense) {
  TrackerOptions o;
  o.limit_mm = 0;
  EXPECT_FALSE(o.validate());
  o = {};
  o.min_confidence = 2;
  EXPECT_FALSE(o.validate());
  EXPECT_TRUE(TrackerOptions{}.validate());
}

}  // namespace
}  // namespace seamtrack::tracking
