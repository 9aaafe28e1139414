#include "simulated_axis.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace seamtrack::sim {
namespace {

using namespace std::chrono_literals;

const Timestamp kT0 = Timestamp::from_ns(1'000'000'000);

TEST(SimulatedAxis, TurnsAtTheCommandedSpeedAndStopsAtTheTarget) {
  SimulatedAxis axis({}, kT0);
  ASSERT_TRUE(axis.move(90, 30, kT0).ok());
  EXPECT_TRUE(axis.is_moving(kT0 + 2999ms));
  EXPECT_FALSE(axis.is_moving(kT0 + 3s));
  EXPECT_NEAR(axis.true_at(kT0 + 1s), 30, 1e-9);
  EXPECT_NEAR(axis.true_at(kT0 + 2500ms), 75, 1e-9);
  EXPECT_EQ(axis.true_at(kT0 + 10s), 90);
  // Back, from where it is, at another speed.
  ASSERT_TRUE(axis.move(-30, 60, kT0 + 4s).ok());
  EXPECT_NEAR(axis.true_at(kT0 + 5s), 30, 1e-9);
  EXPECT_EQ(axis.true_at(kT0 + 6s), -30);
}

TEST(SimulatedAxis, RefusesASecondMoveABadSpeedAndABadTarget) {
  SimulatedAxisOptions o;
  o.max_speed_deg_s = 45;
  SimulatedAxis axis(o, kT0);
  EXPECT_EQ(axis.move(10, 46, kT0).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(axis.move(10, 0, kT0).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(axis.move(NAN, 10, kT0).error().code, ErrorCode::invalid_argument);
  ASSERT_TRUE(axis.move(10, 10, kT0).ok());
  const Status again = axis.move(20, 10, kT0 + 500ms);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().code, ErrorCode::invalid_state);
}

TEST(SimulatedAxis, StopFreezesWhereTheAxisIs) {
  SimulatedAxis axis({}, kT0);
  ASSERT_TRUE(axis.move(100, 50, kT0).ok());
  axis.stop(kT0 + 1s);
  EXPECT_FALSE(axis.is_moving(kT0 + 1s));
  EXPECT_NEAR(axis.true_at(kT0 + 5s), 50, 1e-9);
}

TEST(SimulatedAxis, ReportsTheTruthWithItsNoiseDeterministically) {
  SimulatedAxisOptions o;
  o.repeatability_deg = 0.01;
  o.seed = 7;
  SimulatedAxis a(o, kT0), b(o, kT0);
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double e = a.measured_at(kT0) - a.true_at(kT0);
    EXPECT_EQ(e, b.measured_at(kT0) - b.true_at(kT0));
    sum += e;
    sum2 += e * e;
  }
  EXPECT_NEAR(sum / n, 0, 0.001);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.01, 0.001);
  EXPECT_FALSE(SimulatedAxisOptions{.max_speed_deg_s = 0}.validate().ok());
}

}  // namespace
}  // namespace seamtrack::sim
