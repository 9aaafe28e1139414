#include "seamtrack/pose.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace seamtrack {
namespace {

Eigen::Matrix3d rx(double deg) {
  const double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, c, -s, 0, s, c;
  return m;
}
Eigen::Matrix3d ry(double deg) {
  const double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << c, 0, s, 0, 1, 0, -s, 0, c;
  return m;
}
Eigen::Matrix3d rz(double deg) {
  const double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

TEST(YaskawaPose, RotationIsRzRyRxWithAnglesInDegrees) {
  const Pose p = pose_from_yaskawa({10, 20, 30, 15, -25, 40});
  EXPECT_TRUE(p.linear().isApprox(rz(40) * ry(-25) * rx(15), 1e-14));
  EXPECT_EQ(p.translation(), Eigen::Vector3d(10, 20, 30));
}

TEST(YaskawaPose, HandComputedRzNinetyMapsXToY) {
  const Pose p = pose_from_yaskawa({0, 0, 0, 0, 0, 90});
  const Eigen::Vector3d y = p.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(y.x(), 0, 1e-15);
  EXPECT_NEAR(y.y(), 1, 1e-15);
  // A tool pointing down (Rx = 180): its Z axis is the base's -Z.
  const Pose down = pose_from_yaskawa({0, 0, 0, 180, 0, 0});
  EXPECT_NEAR((down.linear() * Eigen::Vector3d::UnitZ()).z(), -1, 1e-15);
  // A point 10 mm along the tool's X, with the flange at (100, 0, 50) and Rz = 90: (100, 10, 50).
  const Eigen::Vector3d q = pose_from_yaskawa({100, 0, 50, 0, 0, 90}) * Eigen::Vector3d(10, 0, 0);
  EXPECT_NEAR(q.x(), 100, 1e-12);
  EXPECT_NEAR(q.y(), 10, 1e-12);
  EXPECT_NEAR(q.z(), 50, 1e-12);
}

TEST(YaskawaPose, RoundTripsRandomPoses) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-179.9, 179.9), tilt(-89.9, 89.9), mm(-2000, 2000);
  for (int i = 0; i < 2000; ++i) {
    const YaskawaPose in{mm(rng), mm(rng), mm(rng), angle(rng), tilt(rng), angle(rng)};
    const YaskawaPose out = to_yaskawa(pose_from_yaskawa(in));
    EXPECT_NEAR(out.x_mm, in.x_mm, 1e-9);
    EXPECT_NEAR(out.y_mm, in.y_mm, 1e-9);
    EXPECT_NEAR(out.z_mm, in.z_mm, 1e-9);
    EXPECT_NEAR(out.rx_deg, in.rx_deg, 1e-7);
    EXPECT_NEAR(out.ry_deg, in.ry_deg, 1e-7);
    EXPECT_NEAR(out.rz_deg, in.rz_deg, 1e-7);
  }
}

TEST(YaskawaPose, AnglesComeOutInTheHalfOpenRange) {
  const YaskawaPose out = to_yaskawa(pose_from_yaskawa({0, 0, 0, -180, 0, 0}));
  EXPECT_DOUBLE_EQ(out.rx_deg, 180);
}

TEST(YaskawaPose, GimbalLockKeepsTheRotation) {
  for (double ry_deg : {90.0, -90.0}) {
    const Pose in = pose_from_yaskawa({0, 0, 0, 30, ry_deg, 50});
    const YaskawaPose out = to_yaskawa(in);
    EXPECT_DOUBLE_EQ(out.rx_deg, 0);
    EXPECT_NEAR(out.ry_deg, ry_deg, 1e-6);
    EXPECT_TRUE(pose_from_yaskawa(out).linear().isApprox(in.linear(), 1e-9));
  }
}

TEST(YaskawaPose, NearGimbalLockTheRotationIsStillExact) {
  // Close to Ry = 90 deg the angles are ill-conditioned, but the rotation they describe is not.
  for (double ry_deg : {89.999, 89.99999, -89.9999}) {
    const Pose in = pose_from_yaskawa({1, 2, 3, 30, ry_deg, 50});
    const YaskawaPose out = to_yaskawa(in);
    EXPECT_NEAR(out.ry_deg, ry_deg, 1e-6);
    EXPECT_TRUE(pose_from_yaskawa(out).linear().isApprox(in.linear(), 1e-9)) << ry_deg;
  }
}

TEST(PoseDistances, MeasureAngleAndOffset) {
  const Pose a = pose_from_yaskawa({0, 0, 0, 0, 0, 0});
  const Pose b = pose_from_yaskawa({3, 4, 0, 0, 0, 30});
  EXPECT_NEAR(translation_distance_mm(a, b), 5, 1e-12);
  EXPECT_NEAR(rotation_distance_rad(a, b), M_PI / 6, 1e-12);
}

TEST(PoseInterpolation, LerpsTheOriginAndSlerpsTheOrientation) {
  const Pose a = pose_from_yaskawa({0, 0, 0, 0, 0, 0});
  const Pose b = pose_from_yaskawa({10, -20, 30, 0, 0, 90});
  const Pose mid = interpolate(a, b, 0.5);
  EXPECT_TRUE(mid.translation().isApprox(Eigen::Vector3d(5, -10, 15), 1e-12));
  EXPECT_TRUE(mid.linear().isApprox(pose_from_yaskawa({0, 0, 0, 0, 0, 45}).linear(), 1e-12));
  EXPECT_TRUE(interpolate(a, b, 0).isApprox(a, 1e-12));
  EXPECT_TRUE(interpolate(a, b, 1).isApprox(b, 1e-12));
  // Across +-180 deg it takes the short way: 170 to -170 passes through 180, not 0.
  const Pose c = pose_from_yaskawa({0, 0, 0, 0, 0, 170});
  const Pose d = pose_from_yaskawa({0, 0, 0, 0, 0, -170});
  EXPECT_NEAR(std::abs(to_yaskawa(interpolate(c, d, 0.5)).rz_deg), 180, 1e-9);
}

TEST(Timestamp, ArithmeticAndMonotonicNow) {
  using namespace std::chrono_literals;
  const Timestamp t = Timestamp::from_ns(5'000'000'000);
  EXPECT_EQ((t + 250ms).ns(), 5'250'000'000);
  EXPECT_EQ((t + 1s) - t, Duration(1'000'000'000));
  EXPECT_DOUBLE_EQ(t.seconds(), 5.0);
  const Timestamp a = Timestamp::now();
  const Timestamp b = Timestamp::now();
  EXPECT_LE(a, b);
  EXPECT_GT(a.ns(), 0);
}

}  // namespace
}  // namespace seamtrack
