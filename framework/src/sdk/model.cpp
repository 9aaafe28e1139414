#include "seamtrack/model.hpp"

#include <cmath>

namespace seamtrack::model {

Triangulator::Triangulator(const Parameters& p)
    : p_(p),
      cos_theta_(std::cos(radians(p[theta_deg]))),
      sin_theta_(std::sin(radians(p[theta_deg]))),
      tan_alpha_(std::tan(radians(p[alpha_deg]))) {
  Pose sensor_in_camera = Pose::Identity();
  sensor_in_camera.linear() = sensor_axes_in_camera(p.data());
  sensor_in_camera.translation() = sensor_origin_in_camera(p.data());
  camera_to_sensor_ = sensor_in_camera.inverse();
  hand_eye_ = hand_eye_pose(p);
  base_to_user_ = user_frame_pose(p).inverse();
}

std::optional<Eigen::Vector2d> undistorted_pixel(const Parameters& p,
                                                 const Eigen::Vector3d& camera) {
  if (camera.z() <= 1e-9) return std::nullopt;
  // Invert eqs. 3-4: vN = X / Z, uN = -Y / Z.
  const double v_n = camera.x() / camera.z();
  const double u_n = -camera.y() / camera.z();
  return Eigen::Vector2d(p[cu_px] - u_n * p[f_mm] / p[du_mm], p[cv_px] - v_n * p[f_mm] / p[dv_mm]);
}

std::optional<Eigen::Vector2d> image_from_undistorted(const Parameters& p,
                                                      const Eigen::Vector2d& undistorted) {
  // Solve undistort(x) = target with Newton's method and the analytic Jacobian of the Brown
  // correction; distortion is small, so the target itself is a good start.
  Eigen::Vector2d x = undistorted;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d residual = undistort(p.data(), x.x(), x.y()) - undistorted;
    if (residual.norm() < 1e-12) return x;
    const double du = x.x() - p[cu_px], dv = x.y() - p[cv_px];
    const double r2 = du * du + dv * dv;
    const double k1 = p[k1_per_px2], k2 = p[k2_per_px4], p1 = p[p1_per_px], p2 = p[p2_per_px];
    const double radial = k1 * r2 + k2 * r2 * r2;
    const double dradial = 2 * k1 + 4 * k2 * r2;  // d(radial)/d(r2) * 2
    Eigen::Matrix2d jacobian;
    jacobian(0, 0) = 1 + radial + du * dradial * du + 2 * p1 * dv + 6 * p2 * du;
    jacobian(0, 1) = du * dradial * dv + 2 * p1 * du + 2 * p2 * dv;
    jacobian(1, 0) = dv * dradial * du + 2 * p1 * du + 2 * p2 * dv;
    jacobian(1, 1) = 1 + radial + dv * dradial * dv + 6 * p1 * dv + 2 * p2 * du;
    const double determinant = jacobian.determinant();
    if (!std::isfinite(determinant) || std::abs(determinant) < 1e-9) return std::nullopt;
    x -= jacobian.inverse() * residual;
    if (!x.allFinite()) return std::nullopt;
  }
  const Eigen::Vector2d residual = undistort(p.data(), x.x(), x.y()) - undistorted;
  if (residual.norm() < 1e-9) return x;
  return std::nullopt;
}

std::optional<Eigen::Vector2d> image_point(const Parameters& p, const Eigen::Vector3d& sensor) {
  const auto pixel = undistorted_pixel(p, sensor_to_camera(p.data(), sensor));
  if (!pixel) return std::nullopt;
  return image_from_undistorted(p, *pixel);
}

Eigen::Vector3d laser_origin_in_sensor(const Parameters& p) {
  // The projector sits where the laser plane meets the camera's X axis, (L / cos(theta), 0, 0):
  // on Z_S (at -L / sin(alpha)) for theta = 0, and always in the plane X_S = 0.
  return camera_to_sensor(p.data(),
                          Eigen::Vector3d(p[l_mm] / std::cos(radians(p[theta_deg])), 0, 0));
}

Eigen::Vector3d camera_centre_in_sensor(const Parameters& p) {
  return camera_to_sensor(p.data(), Eigen::Vector3d::Zero().eval());
}

namespace {

Pose pose_at(const Parameters& p, std::size_t offset) {
  return pose_from_yaskawa(
      {p[offset], p[offset + 1], p[offset + 2], p[offset + 3], p[offset + 4], p[offset + 5]});
}

void set_pose_at(Parameters& p, std::size_t offset, const Pose& pose) {
  const YaskawaPose y = to_yaskawa(pose);
  for (double value : {y.x_mm, y.y_mm, y.z_mm, y.rx_deg, y.ry_deg, y.rz_deg}) p[offset++] = value;
}

}  // namespace

Pose hand_eye_pose(const Parameters& p) {
  return pose_at(p, kHandEyeOffset);
}
Pose user_frame_pose(const Parameters& p) {
  return pose_at(p, kUserFrameOffset);
}
void set_hand_eye_pose(Parameters& p, const Pose& pose) {
  set_pose_at(p, kHandEyeOffset, pose);
}
void set_user_frame_pose(Parameters& p, const Pose& pose) {
  set_pose_at(p, kUserFrameOffset, pose);
}

}  // namespace seamtrack::model
