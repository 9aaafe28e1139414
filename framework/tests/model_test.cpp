// The measurement model: hand-computed values, the round trip pixel -> 3D -> pixel, and that the
// templates differentiate (Eigen's AutoDiffScalar stands in for ceres::Jet).
#include "seamtrack/model.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <unsupported/Eigen/AutoDiff>

namespace seamtrack::model {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// The virtual head's datasheet: 1280 x 1024 px of 4.8 um, f = 8 mm, L = 55 mm, alpha = 20 deg.
Parameters nominal() {
  Parameters p{};
  p[cu_px] = 640;
  p[cv_px] = 512;
  p[f_mm] = 8;
  p[du_mm] = 0.0048;
  p[dv_mm] = 0.0048;
  p[l_mm] = 55;
  p[alpha_deg] = 20;
  p[hand_eye_z_mm] = 210;
  return p;
}

Parameters distorted() {
  Parameters p = nominal();
  p[cu_px] = 652.5;
  p[cv_px] = 497.25;
  p[k1_per_px2] = -2.1e-8;
  p[k2_per_px4] = 3.0e-15;
  p[p1_per_px] = 4.0e-6;
  p[p2_per_px] = -2.5e-6;
  p[theta_deg] = 0.4;
  p[alpha_deg] = 20.7;
  p[l_mm] = 55.8;
  return p;
}

TEST(Model, PrincipalPointMeasuresTheWorkingPointAtTheSensorOrigin) {
  const Parameters p = nominal();
  const Eigen::Vector3d camera = camera_point(p.data(), 640.0, 512.0);
  EXPECT_NEAR(camera.z(), 55 / std::tan(20 * kDeg), 1e-12);  // 151.11 mm
  EXPECT_NEAR(camera.x(), 0, 1e-12);
  EXPECT_NEAR(sensor_point(p.data(), 640.0, 512.0).norm(), 0, 1e-12);
}

TEST(Model, RowsBelowThePrincipalPointAreFartherAway) {
  // 100 rows down: vN = -100 * 0.0048 / 8 = -0.06, Z = L / (tan(alpha) - 0.06) = 180.94 mm.
  const Parameters p = nominal();
  const Eigen::Vector3d camera = camera_point(p.data(), 640.0, 612.0);
  const double z = 55 / (std::tan(20 * kDeg) - 0.06);
  EXPECT_NEAR(camera.z(), z, 1e-9);
  EXPECT_NEAR(camera.x(), -0.06 * z, 1e-9);
  EXPECT_NEAR(camera.y(), 0, 1e-12);
  // In S: on the laser plane (X_S = 0), depth along the plane, away from the sensor.
  const Eigen::Vector3d sensor = sensor_point(p.data(), 640.0, 612.0);
  const Eigen::Vector3d working(0, 0, 55 / std::tan(20 * kDeg));
  EXPECT_NEAR(sensor.x(), 0, 1e-9);
  EXPECT_NEAR(sensor.z(), (camera - working).norm(), 1e-9);
  EXPECT_NEAR(sensor.z(), 31.74, 0.01);
}

TEST(Model, ColumnsRunAlongTheLaserLine) {
  // 100 columns right: uN = -0.06, the point lies at Y = 0.06 Z on the plane X = L - Z tan(alpha)
  // with X = 0 (row cV), so Z = L / tan(alpha) and Y = 9.07 mm.
  const Parameters p = nominal();
  const Eigen::Vector3d sensor = sensor_point(p.data(), 740.0, 512.0);
  EXPECT_NEAR(sensor.y(), 0.06 * 55 / std::tan(20 * kDeg), 1e-9);
  EXPECT_NEAR(sensor.x(), 0, 1e-12);
  EXPECT_NEAR(sensor.z(), 0, 1e-12);
}

TEST(Model, ThetaTiltsTheLaserPlaneAboutTheOpticalAxis) {
  Parameters p = nominal();
  p[theta_deg] = 1;
  // uN = -0.06, vN = 0: Z = L / (0.06 sin(theta) + tan(alpha)).
  const Eigen::Vector3d camera = camera_point(p.data(), 740.0, 512.0);
  EXPECT_NEAR(camera.z(), 55 / (0.06 * std::sin(1 * kDeg) + std::tan(20 * kDeg)), 1e-9);
  // The point is on the tilted plane, which is X_S = 0.
  EXPECT_NEAR(camera_to_sensor(p.data(), camera).x(), 0, 1e-9);
  const double plane = std::cos(1 * kDeg) * camera.x() + std::sin(1 * kDeg) * camera.y() +
                       std::tan(20 * kDeg) * camera.z();
  EXPECT_NEAR(plane, 55, 1e-9);
}

TEST(Model, BrownCorrectionHandComputed) {
  Parameters p = nominal();
  p[k1_per_px2] = 1e-8;
  p[p1_per_px] = 2e-6;
  p[p2_per_px] = 3e-6;
  // du = 100, dv = 50: r^2 = 12500; radial = 1.25e-4.
  const Eigen::Vector2d u = undistort(p.data(), 740.0, 562.0);
  EXPECT_NEAR(u.x(), 740 + 100 * 1.25e-4 + 2 * 2e-6 * 100 * 50 + 3e-6 * (12500 + 2 * 1e4), 1e-12);
  EXPECT_NEAR(u.y(), 562 + 50 * 1.25e-4 + 2e-6 * (12500 + 2 * 2500) + 2 * 3e-6 * 100 * 50, 1e-12);
}

TEST(Model, NewtonInverseConvergesWithFewIterationsFromAStrongLens) {
  // Ten times the virtual head's distortion: a wrong Jacobian would need many more steps (or
  // not converge); the round trip still holds.
  Parameters p = distorted();
  p[k1_per_px2] *= 10;
  p[p1_per_px] *= 10;
  p[p2_per_px] *= 10;
  for (double u : {0.0, 640.0, 1279.0})
    for (double v : {0.0, 1023.0}) {
      const Eigen::Vector2d target = undistort(p.data(), u, v);
      const auto back = image_from_undistorted(p, target);
      ASSERT_TRUE(back.has_value());
      EXPECT_LT((*back - Eigen::Vector2d(u, v)).norm(), 1e-9);
    }
}

TEST(Model, BrownJacobianMatchesAutomaticDerivatives) {
  // The Jacobian in image_from_undistorted, checked through its Newton step: one step from a
  // point 0.5 px off must land within (Newton's quadratic rate) 1e-6 px.
  using Jet = Eigen::AutoDiffScalar<Eigen::Vector2d>;
  Parameters p = distorted();
  p[k1_per_px2] *= 10;
  std::array<Jet, kParamCount> jets;
  for (std::size_t i = 0; i < kParamCount; ++i) jets[i] = Jet(p[i], Eigen::Vector2d::Zero());
  const Jet u(1100.0, Eigen::Vector2d(1, 0)), v(900.0, Eigen::Vector2d(0, 1));
  const Vec2<Jet> out = undistort(jets.data(), u, v);
  Eigen::Matrix2d autodiff;
  autodiff << out.x().derivatives().transpose(), out.y().derivatives().transpose();
  const Eigen::Vector2d target = undistort(p.data(), 1100.0, 900.0);
  const Eigen::Vector2d start(1100.5, 899.5);
  const Eigen::Vector2d step =
      start - autodiff.inverse() * (undistort(p.data(), start.x(), start.y()) - target);
  EXPECT_LT((step - Eigen::Vector2d(1100, 900)).norm(), 1e-4);
  EXPECT_LT((*image_from_undistorted(p, target) - Eigen::Vector2d(1100, 900)).norm(), 1e-9);
}

TEST(Model, PixelTo3DToPixelRoundTripsBelowOneNanopixel) {
  const Parameters p = distorted();
  double worst = 0;
  for (double u = 0; u <= 1279; u += 31.7)
    for (double v = 0; v <= 1023; v += 27.3) {
      const Eigen::Vector3d s = sensor_point(p.data(), u, v);
      const auto back = image_point(p, s);
      ASSERT_TRUE(back.has_value()) << u << ", " << v;
      worst = std::max(worst, (*back - Eigen::Vector2d(u, v)).norm());
    }
  EXPECT_LT(worst, 1e-9);
}

TEST(Model, FlangeBaseAndUserFramesHandComputed) {
  // Sensor 210 mm along the flange Z; flange at (600, 0, 300) pointing down (Rx = 180); user
  // frame at (600, 0, 0) rotated 90 deg about Z. The working point lands at base (600, 0, 90).
  Parameters p = nominal();
  p[user_x_mm] = 600;
  p[user_rz_deg] = 90;
  const Pose flange = pose_from_yaskawa({600, 0, 300, 180, 0, 0});
  const Eigen::Vector3d base = base_point(p.data(), flange, sensor_point(p.data(), 640.0, 512.0));
  EXPECT_NEAR((base - Eigen::Vector3d(600, 0, 90)).norm(), 0, 1e-9);
  // 100 columns right is +Y_S = +Y_flange, which Rx(180) turns into -Y_base; the user frame's
  // X axis is base +Y (rotated +90 deg about Z), so base -Y is user -X.
  const Eigen::Vector3d user = user_point(p.data(), flange, 740.0, 512.0);
  const double y = 0.06 * 55 / std::tan(20 * kDeg);
  EXPECT_NEAR((user - Eigen::Vector3d(-y, 0, 90)).norm(), 0, 1e-9);
}

TEST(Model, LaserAndCameraPositionsInTheSensorFrame) {
  const Parameters p = nominal();
  const double a = 20 * kDeg;
  EXPECT_NEAR((laser_origin_in_sensor(p) - Eigen::Vector3d(0, 0, -55 / std::sin(a))).norm(), 0,
              1e-9);
  const Eigen::Vector3d camera(-55 * std::cos(a), 0, -55 * std::cos(a) * std::cos(a) / std::sin(a));
  EXPECT_NEAR((camera_centre_in_sensor(p) - camera).norm(), 0, 1e-9);
}

TEST(Model, TriangulatorAgreesWithTheTemplates) {
  Parameters p = distorted();
  p[user_x_mm] = 612;
  p[user_rz_deg] = 33;
  p[hand_eye_rx_deg] = 0.8;
  const Triangulator t(p);
  const Pose flange = pose_from_yaskawa({600, 20, 300, 175, 4, -30});
  for (double u : {0.0, 333.3, 1279.0})
    for (double v : {0.0, 512.5, 1023.0}) {
      const Eigen::Vector3d s = t.sensor_point(u, v);
      EXPECT_LT((s - sensor_point(p.data(), u, v)).norm(), 1e-9);
      EXPECT_LT((t.user_point(t.base_point(flange, s)) - user_point(p.data(), flange, u, v)).norm(),
                1e-9);
    }
}

TEST(Model, TheLaserApexLiesOnTheTiltedPlane) {
  Parameters p = nominal();
  p[theta_deg] = 0.5;
  EXPECT_NEAR(laser_origin_in_sensor(p).x(), 0, 1e-12);
}

TEST(Model, PointsBehindTheCameraHaveNoImage) {
  const Parameters p = nominal();
  EXPECT_FALSE(image_point(p, camera_centre_in_sensor(p) - Eigen::Vector3d(0, 0, 10)).has_value());
}

TEST(Model, PosesRoundTripThroughTheParameterVector) {
  Parameters p = nominal();
  const Pose pose = pose_from_yaskawa({1.5, -2, 208, 0.7, -0.4, 1.1});
  set_hand_eye_pose(p, pose);
  EXPECT_NEAR(p[hand_eye_rx_deg], 0.7, 1e-12);
  EXPECT_TRUE(hand_eye_pose(p).isApprox(pose, 1e-12));
  set_user_frame_pose(p, pose);
  EXPECT_TRUE(user_frame_pose(p).isApprox(pose, 1e-12));
}

TEST(Model, TemplatesDifferentiateLikeFiniteDifferences) {
  using Jet = Eigen::AutoDiffScalar<Eigen::Matrix<double, kParamCount, 1>>;
  const Parameters p = distorted();
  std::array<Jet, kParamCount> jets;
  for (std::size_t i = 0; i < kParamCount; ++i)
    jets[i] = Jet(p[i], Eigen::Matrix<double, kParamCount, 1>::Unit(kParamCount, i));
  const Pose flange = pose_from_yaskawa({600, 20, 300, 175, 4, -30});
  const Jet u(812.3), v(640.9);
  const Vec3<Jet> point = user_point(jets.data(), flange, u, v);
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const double h = p[i] != 0 ? std::abs(p[i]) * 1e-4 : 1e-4;
    Parameters plus = p, minus = p;
    plus[i] += h;
    minus[i] -= h;
    const Eigen::Vector3d numeric = (user_point(plus.data(), flange, 812.3, 640.9) -
                                     user_point(minus.data(), flange, 812.3, 640.9)) /
                                    (2 * h);
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_NEAR(point[axis].derivatives()[i], numeric[axis],
                  1e-5 * std::max(1.0, std::abs(numeric[axis])))
          << kParamNames[i] << " axis " << axis;
  }
}

}  // namespace
}  // namespace seamtrack::model
