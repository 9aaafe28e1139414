#include "seamtrack/pose.hpp"

#include <cmath>
#include <numbers>

namespace seamtrack {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Maps -180 to 180 so that angles come out in (-180, 180].
double normalised_deg(double a) {
  return a <= -180.0 ? a + 360.0 : a;
}

}  // namespace

Pose pose_from_yaskawa(const YaskawaPose& p) {
  Pose pose = Pose::Identity();
  pose.linear() = (Eigen::AngleAxisd(p.rz_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(p.ry_deg * kDeg, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(p.rx_deg * kDeg, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(p.x_mm, p.y_mm, p.z_mm);
  return pose;
}

YaskawaPose to_yaskawa(const Pose& pose) {
  // R = Rz(c) Ry(b) Rx(a):  R20 = -sin b,  R21 = cos b sin a,  R22 = cos b cos a,
  //                          R10 = sin c cos b,  R00 = cos c cos b.
  const Eigen::Matrix3d r = pose.linear();
  YaskawaPose out;
  out.x_mm = pose.translation().x();
  out.y_mm = pose.translation().y();
  out.z_mm = pose.translation().z();
  const double cos_b = std::hypot(r(0, 0), r(1, 0));
  const double b = std::atan2(-r(2, 0), cos_b);
  double a = 0;
  double c = 0;
  if (cos_b > 1e-9) {
    a = std::atan2(r(2, 1), r(2, 2));
    c = std::atan2(r(1, 0), r(0, 0));
  } else {
    // Gimbal lock: with a = 0, R01 = -sin c and R11 = cos c for either sign of b.
    c = std::atan2(-r(0, 1), r(1, 1));
  }
  out.rx_deg = normalised_deg(a / kDeg);
  out.ry_deg = b / kDeg;
  out.rz_deg = normalised_deg(c / kDeg);
  return out;
}

double rotation_distance_rad(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  Pose p = Pose::Identity();
  p.translation() = (1 - s) * a.translation() + s * b.translation();
  p.linear() =
      Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return p;
}

double translation_distance_mm(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm();
}

}  // namespace seamtrack
