#include "simulated_arm.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace seamtrack::sim {
namespace {

using namespace std::chrono_literals;

const Timestamp kT0 = Timestamp::from_ns(1'000'000'000);

SimulatedArmOptions noiseless() {
  SimulatedArmOptions o;
  o.home = {100, 0, 300, 180, 0, 0};
  o.repeatability_mm = 0;
  o.repeatability_deg = 0;
  return o;
}

Pose shifted(const Pose& p, double dx, double dy, double dz) {
  Pose q = p;
  q.translation() += Eigen::Vector3d(dx, dy, dz);
  return q;
}

TEST(SimulatedArmOptions, DefaultsAreValid) {
  EXPECT_TRUE(SimulatedArmOptions{}.validate().ok());
}

TEST(SimulatedArmOptions, ValidateNamesEveryBrokenField) {
  SimulatedArmOptions o;
  o.max_speed_mm_s = 0;
  o.repeatability_mm = -1;
  o.home[2] = NAN;
  const Status s = o.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().source, "SimulatedArmOptions");
  EXPECT_NE(s.error().message.find("max_speed_mm_s = 0: must be > 0"), std::string::npos);
  EXPECT_NE(s.error().message.find("repeatability_mm = -1: must be >= 0"), std::string::npos);
  EXPECT_NE(s.error().message.find("home[2] = nan: must be finite"), std::string::npos);
}

TEST(SimulatedArm, StartsAtHome) {
  SimulatedArm arm(noiseless(), kT0);
  const YaskawaPose p = to_yaskawa(arm.nominal_at(kT0));
  EXPECT_NEAR(p.x_mm, 100, 1e-12);
  EXPECT_NEAR(p.z_mm, 300, 1e-12);
  EXPECT_NEAR(std::abs(p.rx_deg), 180, 1e-9);
  EXPECT_FALSE(arm.is_moving(kT0));
}

TEST(SimulatedArm, MovesInAStraightLineAtTheCommandedSpeed) {
  SimulatedArm arm(noiseless(), kT0);
  const Pose home = arm.nominal_at(kT0);
  const Pose target = shifted(home, 100, 0, 0);
  ASSERT_TRUE(arm.move_linear(target, 50, kT0).ok());  // 100 mm at 50 mm/s: 2 s
  EXPECT_TRUE(arm.is_moving(kT0 + 1999ms));
  EXPECT_FALSE(arm.is_moving(kT0 + 2000ms));
  EXPECT_NEAR(arm.nominal_at(kT0 + 500ms).translation().x(), 125.0, 1e-9);
  EXPECT_NEAR(arm.nominal_at(kT0 + 1s).translation().x(), 150.0, 1e-9);
  EXPECT_NEAR(arm.nominal_at(kT0 + 3s).translation().x(), 200.0, 1e-12);
  EXPECT_NEAR(arm.nominal_at(kT0 + 1s).translation().y(), 0.0, 1e-12);
}

TEST(SimulatedArm, ReorientationLimitsTheDuration) {
  SimulatedArm arm(noiseless(), kT0);  // 90 deg/s
  Pose target = arm.nominal_at(kT0);
  target.linear() = target.linear() * Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(arm.move_linear(target, 100, kT0).ok());  // no translation, 45 deg: 0.5 s
  EXPECT_TRUE(arm.is_moving(kT0 + 499ms));
  EXPECT_FALSE(arm.is_moving(kT0 + 500ms));
  EXPECT_NEAR(rotation_distance_rad(arm.nominal_at(kT0), arm.nominal_at(kT0 + 250ms)), M_PI / 8,
              1e-9);
}

TEST(SimulatedArm, RefusesASecondMoveAndBadSpeeds) {
  SimulatedArm arm(noiseless(), kT0);
  const Pose target = shifted(arm.nominal_at(kT0), 0, 10, 0);
  EXPECT_EQ(arm.move_linear(target, 0, kT0).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(arm.move_linear(target, 251, kT0).error().code, ErrorCode::invalid_argument);
  ASSERT_TRUE(arm.move_linear(target, 10, kT0).ok());
  EXPECT_EQ(arm.move_linear(target, 10, kT0 + 10ms).error().code, ErrorCode::invalid_state);
}

TEST(SimulatedArm, StopFreezesWhereItIs) {
  SimulatedArm arm(noiseless(), kT0);
  ASSERT_TRUE(arm.move_linear(shifted(arm.nominal_at(kT0), 100, 0, 0), 100, kT0).ok());
  arm.stop(kT0 + 250ms);
  EXPECT_FALSE(arm.is_moving(kT0 + 250ms));
  EXPECT_NEAR(arm.nominal_at(kT0 + 5s).translation().x(), 125.0, 1e-9);
}

TEST(SimulatedArm, TrapezoidalProfileAcceleratesCruisesAndDecelerates) {
  SimulatedArmOptions o = noiseless();
  o.acceleration_mm_s2 = 500;
  SimulatedArm arm(o, kT0);
  const Pose home = arm.nominal_at(kT0);
  // 100 mm at 50 mm/s: ramps of 50 / 500 = 0.1 s (2.5 mm each), cruise 95 mm in 1.9 s, 2.1 s.
  ASSERT_TRUE(arm.move_linear(shifted(home, 100, 0, 0), 50, kT0).ok());
  const auto x_at = [&](Duration d) { return arm.nominal_at(kT0 + d).translation().x() - 100; };
  EXPECT_NEAR(x_at(50ms), 0.5 * 500 * 0.05 * 0.05, 1e-9);          // accelerating: a t² / 2
  EXPECT_NEAR(x_at(100ms), 2.5, 1e-9);                             // at speed
  EXPECT_NEAR(x_at(1100ms), 2.5 + 50 * 1.0, 1e-9);                 // cruising at 50 mm/s
  EXPECT_NEAR(x_at(2050ms), 100 - 0.5 * 500 * 0.05 * 0.05, 1e-9);  // decelerating
  EXPECT_TRUE(arm.is_moving(kT0 + 2099ms));
  EXPECT_FALSE(arm.is_moving(kT0 + 2100ms));
  EXPECT_NEAR(x_at(2100ms), 100, 1e-12);
  EXPECT_NEAR(x_at(3s), 100, 1e-12);
  // The speed is continuous: the same mm per ms just before and just after the end of the ramp.
  EXPECT_NEAR(x_at(100ms) - x_at(99ms), x_at(101ms) - x_at(100ms), 1e-3);
}

TEST(SimulatedArm, ShortMovesAreTriangular) {
  SimulatedArmOptions o = noiseless();
  o.acceleration_mm_s2 = 1000;
  SimulatedArm arm(o, kT0);
  const Pose home = arm.nominal_at(kT0);
  // 10 mm at 200 mm/s would need 40 mm of ramps: a triangle of 2·sqrt(10 / 1000) = 0.2 s,
  // peaking at 100 mm/s halfway.
  ASSERT_TRUE(arm.move_linear(shifted(home, 0, 10, 0), 200, kT0).ok());
  const auto y_at = [&](Duration d) { return arm.nominal_at(kT0 + d).translation().y(); };
  EXPECT_NEAR(y_at(50ms), 0.5 * 1000 * 0.05 * 0.05, 1e-9);
  EXPECT_NEAR(y_at(100ms), 5, 1e-9);
  EXPECT_NEAR(y_at(150ms), 10 - 0.5 * 1000 * 0.05 * 0.05, 1e-9);
  EXPECT_TRUE(arm.is_moving(kT0 + 199ms));
  EXPECT_FALSE(arm.is_moving(kT0 + 200ms));
}

TEST(SimulatedArm, MoveDurationFormula) {
  SimulatedArmOptions o = noiseless();                                  // 90 deg/s
  EXPECT_DOUBLE_EQ(SimulatedArm::move_duration_s(o, 100, 0, 50), 2.0);  // constant speed
  EXPECT_DOUBLE_EQ(SimulatedArm::move_duration_s(o, 10, 45, 50), 0.5);  // rotation-limited
  EXPECT_DOUBLE_EQ(SimulatedArm::move_duration_s(o, 0, 0, 50), 0.0);
  o.acceleration_mm_s2 = 500;
  EXPECT_DOUBLE_EQ(SimulatedArm::move_duration_s(o, 100, 0, 50), 2.0 + 0.1);  // L/v + v/a
  EXPECT_NEAR(SimulatedArm::move_duration_s(o, 1, 0, 50), 2 * std::sqrt(1.0 / 500), 1e-12);
  // Rotation-limited: 0.5 s at 90 deg/s, plus a ramp of 50 / 500 s.
  EXPECT_DOUBLE_EQ(SimulatedArm::move_duration_s(o, 10, 45, 50), 0.5 + 0.1);
}

TEST(SimulatedArm, RotationFollowsTheSameProfile) {
  SimulatedArmOptions o = noiseless();
  o.acceleration_mm_s2 = 500;
  SimulatedArm arm(o, kT0);
  const Pose home = arm.nominal_at(kT0);
  Pose target = shifted(home, 100, 0, 0);  // 2.1 s, as above; 30 deg takes only 0.33 s at 90 deg/s
  target.linear() = target.linear() * Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(arm.move_linear(target, 50, kT0).ok());
  for (const Duration d : {Duration(50ms), Duration(1s), Duration(2050ms)}) {
    const Pose p = arm.nominal_at(kT0 + d);
    const double fraction = (p.translation().x() - 100) / 100;
    EXPECT_NEAR(rotation_distance_rad(home, p), fraction * M_PI / 6, 1e-9);
  }
}

TEST(SimulatedArmOptions, AccelerationMustNotBeNegative) {
  SimulatedArmOptions o;
  o.acceleration_mm_s2 = -1;
  EXPECT_NE(o.validate().error().message.find("acceleration_mm_s2 = -1: must be >= 0"),
            std::string::npos);
}

TEST(SimulatedArm, NoiseHasTheConfiguredSigmaAndRepeatsForASeed) {
  SimulatedArmOptions o = noiseless();
  o.repeatability_mm = 0.05;
  o.repeatability_deg = 0.01;
  SimulatedArm a(o, kT0), b(o, kT0);
  const Pose nominal = a.nominal_at(kT0);
  double sum_sq = 0, angle_sq = 0;
  constexpr int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Pose pa = a.measured_at(kT0);
    const Pose pb = b.measured_at(kT0);
    ASSERT_EQ(pa.translation(), pb.translation());  // same seed, same sequence
    sum_sq += (pa.translation() - nominal.translation()).squaredNorm();
    angle_sq += std::pow(rotation_distance_rad(pa, nominal) * 180 / M_PI, 2);
  }
  EXPECT_NEAR(std::sqrt(sum_sq / (3.0 * n)), 0.05, 0.05 * 0.03);  // per-axis sigma
  EXPECT_NEAR(std::sqrt(angle_sq / (3.0 * n)), 0.01, 0.01 * 0.03);
  SimulatedArmOptions other = o;
  other.seed = 2;
  SimulatedArm c(other, kT0), fresh(o, kT0);
  EXPECT_NE(c.measured_at(kT0).translation(), fresh.measured_at(kT0).translation());
}

TEST(SimulatedArm, TruePoseCarriesAPositioningErrorPerMoveThatReportsDoNotShow) {
  SimulatedArmOptions o = noiseless();
  o.pose_error_mm = 0.05;
  o.pose_error_deg = 0.01;
  SimulatedArm arm(o, kT0);
  const Pose home = arm.nominal_at(kT0);
  EXPECT_TRUE(arm.true_at(kT0).isApprox(home, 1e-12));  // no move yet, no error
  ASSERT_TRUE(arm.move_linear(shifted(home, 10, 0, 0), 10, kT0));
  const Timestamp end = kT0 + 1s;
  const double error_mm = translation_distance_mm(arm.true_at(end), arm.nominal_at(end));
  EXPECT_GT(error_mm, 1e-4);
  EXPECT_LT(error_mm, 0.05 * 5);  // five sigma of three axes
  EXPECT_GT(rotation_distance_rad(arm.true_at(end), arm.nominal_at(end)), 0);
  // Halfway the error is blended from the start's (none) toward the target's.
  const Timestamp mid = kT0 + 500ms;
  const double half_mm = translation_distance_mm(arm.true_at(mid), arm.nominal_at(mid));
  EXPECT_LT(half_mm, error_mm);
  // The reports are the nominal path: the positioning error is invisible to the controller.
  EXPECT_TRUE(arm.measured_at(end).isApprox(arm.nominal_at(end), 1e-12));
}

TEST(SimulatedArm, PositioningErrorsAreDeterministicForASeed) {
  SimulatedArmOptions o = noiseless();
  o.pose_error_mm = 0.05;
  SimulatedArm a(o, kT0), b(o, kT0);
  const Pose target = shifted(a.nominal_at(kT0), 0, 5, 0);
  ASSERT_TRUE(a.move_linear(target, 10, kT0));
  ASSERT_TRUE(b.move_linear(target, 10, kT0));
  EXPECT_TRUE(a.true_at(kT0 + 2s).isApprox(b.true_at(kT0 + 2s), 1e-15));
  o.seed = 99;
  SimulatedArm c(o, kT0);
  ASSERT_TRUE(c.move_linear(target, 10, kT0));
  EXPECT_FALSE(a.true_at(kT0 + 2s).isApprox(c.true_at(kT0 + 2s), 1e-9));
}

TEST(SimulatedArm, APathOffsetMovesTheFlangeOneCycleLaterAndMovesKeepIt) {
  SimulatedArm arm(noiseless(), kT0);  // 4 ms interpolation cycle
  const Pose home = arm.nominal_at(kT0);
  ASSERT_TRUE(arm.move_linear(shifted(home, 100, 0, 0), 50, kT0));  // 2 s
  arm.set_path_offset({0, 1.5, -0.5}, kT0 + 500ms);
  // Not yet at the command, one cycle later it is there; the programmed path is unchanged.
  EXPECT_TRUE(arm.nominal_at(kT0 + 503ms)
                  .translation()
                  .isApprox(home.translation() + Eigen::Vector3d(25.15, 0, 0), 1e-9));
  const Pose later = arm.nominal_at(kT0 + 1000ms);
  EXPECT_TRUE(later.translation().isApprox(home.translation() + Eigen::Vector3d(50, 1.5, -0.5)));
  EXPECT_TRUE(arm.programmed_at(kT0 + 1000ms)
                  .translation()
                  .isApprox(home.translation() + Eigen::Vector3d(50, 0, 0)));
  // The true pose and the reports carry it too.
  EXPECT_NEAR((arm.true_at(kT0 + 1000ms).translation() - later.translation()).norm(), 0, 1e-9);
  EXPECT_TRUE(arm.measured_at(kT0 + 1000ms).translation().isApprox(later.translation()));
  // A new move starts from the programmed end, and the offset stays on.
  ASSERT_TRUE(arm.move_linear(shifted(home, 100, 10, 0), 50, kT0 + 2000ms));
  EXPECT_TRUE(arm.nominal_at(kT0 + 2100ms)
                  .translation()
                  .isApprox(home.translation() + Eigen::Vector3d(100, 5 + 1.5, -0.5)));
  arm.set_path_offset(Eigen::Vector3d::Zero(), kT0 + 2100ms);
  EXPECT_TRUE(arm.nominal_at(kT0 + 2200ms)
                  .translation()
                  .isApprox(home.translation() + Eigen::Vector3d(100, 10, 0)));
  // The past stays as it was: a render of an earlier trigger sees the offset of its time.
  EXPECT_NEAR(arm.path_offset_at(kT0 + 1000ms).y(), 1.5, 1e-12);
}

}  // namespace
}  // namespace seamtrack::sim
