// The measurement model of a laser triangulation profilometer on a robot (paper eqs. 1-11, in the
// conventions of docs/model.md): an image point (u, v) on the laser line to a 3D point in the
// sensor, flange, robot base and user frames, through 24 parameters. Every function is templated
// on the scalar type so that Ceres can differentiate it (T = ceres::Jet); this header is the one
// place where the conventions live.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <optional>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "seamtrack/pose.hpp"

namespace seamtrack::model {

// Index of each parameter in a 24-element parameter vector. The vector holds the values in the
// units their names give (angles in degrees, as on a robot pendant and in the calibration file).
enum Param : std::size_t {
  // Intrinsics: principal point, Brown distortion about it (pixel units), focal length, pixel
  // pitch, and the laser plane (baseline L, triangulation angle alpha, tilt theta).
  cu_px,
  cv_px,
  k1_per_px2,
  k2_per_px4,
  p1_per_px,
  p2_per_px,
  f_mm,
  du_mm,
  dv_mm,
  l_mm,
  alpha_deg,
  theta_deg,
  // Hand-eye: the pose of the sensor frame S in the flange frame Z (Yaskawa convention).
  hand_eye_x_mm,
  hand_eye_y_mm,
  hand_eye_z_mm,
  hand_eye_rx_deg,
  hand_eye_ry_deg,
  hand_eye_rz_deg,
  // User frame: the pose of the user (plate reference) frame U in the robot base frame B.
  user_x_mm,
  user_y_mm,
  user_z_mm,
  user_rx_deg,
  user_ry_deg,
  user_rz_deg,
  kParamCount
};
inline constexpr std::size_t kIntrinsicCount = 12;
inline constexpr std::size_t kHandEyeOffset = hand_eye_x_mm;
inline constexpr std::size_t kUserFrameOffset = user_x_mm;

// The parameter names, as in the calibration file.
inline constexpr std::array<std::string_view, kParamCount> kParamNames = {"cu_px",
                                                                          "cv_px",
                                                                          "k1_per_px2",
                                                                          "k2_per_px4",
                                                                          "p1_per_px",
                                                                          "p2_per_px",
                                                                          "f_mm",
                                                                          "du_mm",
                                                                          "dv_mm",
                                                                          "l_mm",
                                                                          "alpha_deg",
                                                                          "theta_deg",
                                                                          "hand_eye_x_mm",
                                                                          "hand_eye_y_mm",
                                                                          "hand_eye_z_mm",
                                                                          "hand_eye_rx_deg",
                                                                          "hand_eye_ry_deg",
                                                                          "hand_eye_rz_deg",
                                                                          "user_x_mm",
                                                                          "user_y_mm",
                                                                          "user_z_mm",
                                                                          "user_rx_deg",
                                                                          "user_ry_deg",
                                                                          "user_rz_deg"};

using Parameters = std::array<double, kParamCount>;

template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

template <typename T>
T radians(const T& degrees) {
  return degrees * T(std::numbers::pi / 180.0);
}

// R = Rz(rz) * Ry(ry) * Rx(rx), angles in degrees: the Yaskawa convention of seamtrack/pose.hpp.
template <typename T>
Mat3<T> rotation_zyx_deg(const T& rx, const T& ry, const T& rz) {
  using std::cos;
  using std::sin;
  const T a = radians(rx), b = radians(ry), c = radians(rz);
  const T ca = cos(a), sa = sin(a), cb = cos(b), sb = sin(b), cc = cos(c), sc = sin(c);
  Mat3<T> r;
  r << cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa,  //
      sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa,   //
      -sb, cb * sa, cb * ca;
  return r;
}

// Brown distortion correction (eqs. 1-2): the undistorted image point of a measured one. The
// model maps measured to undistorted directly, so the measurement needs no iteration; rendering
// inverts it numerically (image_from_undistorted).
template <typename T>
Vec2<T> undistort(const T* p, const T& u, const T& v) {
  const T du = u - p[cu_px], dv = v - p[cv_px];
  const T r2 = du * du + dv * dv;
  const T radial = p[k1_per_px2] * r2 + p[k2_per_px4] * r2 * r2;
  return {u + du * radial + T(2) * p[p1_per_px] * du * dv + p[p2_per_px] * (r2 + T(2) * du * du),
          v + dv * radial + p[p1_per_px] * (r2 + T(2) * dv * dv) + T(2) * p[p2_per_px] * du * dv};
}

// Normalised image coordinates (eq. 3): uN = (cU - uUD) dU / f, vN = (cV - vUD) dV / f.
template <typename T>
Vec2<T> normalised(const T* p, const T& u, const T& v) {
  const Vec2<T> ud = undistort(p, u, v);
  return {(p[cu_px] - ud.x()) * p[du_mm] / p[f_mm], (p[cv_px] - ud.y()) * p[dv_mm] / p[f_mm]};
}

// The laser plane in the camera frame C: cos(theta) X + sin(theta) Y + tan(alpha) Z = L. With
// theta = 0 it is the paper's X = L - Z tan(alpha) (eq. 5); theta tilts it about the optical axis.
// The viewing ray of a normalised point is (vN, -uN, 1) Z (eq. 4), so (eq. 6)
//   Z = L / (cos(theta) vN - sin(theta) uN + tan(alpha)).
template <typename T>
Vec3<T> camera_point(const T* p, const T& u, const T& v) {
  using std::cos;
  using std::sin;
  using std::tan;
  const Vec2<T> n = normalised(p, u, v);
  const T theta = radians(p[theta_deg]);
  const T z = p[l_mm] / (cos(theta) * n.y() - sin(theta) * n.x() + tan(radians(p[alpha_deg])));
  return {n.y() * z, -n.x() * z, z};
}

// The sensor frame S in C (eqs. 7-8): origin where the optical axis meets the laser plane,
// (0, 0, L / tan(alpha)); axes the columns of R = Rz(theta) Ry(-alpha), so that X_S is the laser
// plane's normal, Y_S runs along the laser line and Z_S is depth, away from the sensor. The laser
// plane is X_S = 0.
template <typename T>
Mat3<T> sensor_axes_in_camera(const T* p) {
  return rotation_zyx_deg<T>(T(0), T(-p[alpha_deg]), p[theta_deg]);
}
template <typename T>
Vec3<T> sensor_origin_in_camera(const T* p) {
  using std::tan;
  return {T(0), T(0), p[l_mm] / tan(radians(p[alpha_deg]))};
}

template <typename T>
Vec3<T> camera_to_sensor(const T* p, const Vec3<T>& camera) {
  return sensor_axes_in_camera(p).transpose() * (camera - sensor_origin_in_camera(p));
}
template <typename T>
Vec3<T> sensor_to_camera(const T* p, const Vec3<T>& sensor) {
  return sensor_axes_in_camera(p) * sensor + sensor_origin_in_camera(p);
}

// Image point to the sensor frame (eqs. 1-8); the result has X_S = 0 up to rounding.
template <typename T>
Vec3<T> sensor_point(const T* p, const T& u, const T& v) {
  return camera_to_sensor(p, camera_point(p, u, v));
}

// A rigid transform given as X, Y, Z (mm), Rx, Ry, Rz (deg) applied to a point.
template <typename T>
Vec3<T> transform_point(const T* pose6, const Vec3<T>& point) {
  return rotation_zyx_deg(pose6[3], pose6[4], pose6[5]) * point +
         Vec3<T>(pose6[0], pose6[1], pose6[2]);
}
template <typename T>
Vec3<T> inverse_transform_point(const T* pose6, const Vec3<T>& point) {
  return rotation_zyx_deg(pose6[3], pose6[4], pose6[5]).transpose() *
         (point - Vec3<T>(pose6[0], pose6[1], pose6[2]));
}

// Sensor frame to the robot base (eqs. 9-10): through the hand-eye pose to the flange, then
// through the robot's flange pose at the trigger time.
template <typename T>
Vec3<T> base_point(const T* p, const Pose& flange_in_base, const Vec3<T>& sensor) {
  const Vec3<T> flange = transform_point(p + kHandEyeOffset, sensor);
  return flange_in_base.linear().cast<T>() * flange + flange_in_base.translation().cast<T>();
}

// The whole chain (eqs. 1-11): image point to the user frame.
template <typename T>
Vec3<T> user_point(const T* p, const Pose& flange_in_base, const T& u, const T& v) {
  return inverse_transform_point(p + kUserFrameOffset,
                                 base_point(p, flange_in_base, sensor_point(p, u, v)));
}

// The same chain for one parameter set in double precision, with the trigonometry and rotations
// computed once: for the millions of points of a scan. Agrees with the templates to rounding.
class Triangulator {
 public:
  explicit Triangulator(const Parameters& p);
  // NaN where the viewing ray does not meet the laser plane in front of the camera.
  // Inline: a detector calls it for each of a scan's million points.
  [[nodiscard]] Eigen::Vector3d sensor_point(double u, double v) const {
    const Eigen::Vector2d n = normalised(p_.data(), u, v);
    const double denominator = cos_theta_ * n.y() - sin_theta_ * n.x() + tan_alpha_;
    // A ray parallel to the laser plane, or meeting it behind the camera: no point.
    if (!(denominator > 1e-9)) return Eigen::Vector3d::Constant(std::nan(""));
    const double z = p_[l_mm] / denominator;
    return camera_to_sensor_.linear() * Eigen::Vector3d(n.y() * z, -n.x() * z, z) +
           camera_to_sensor_.translation();
  }
  // Sensor frame to flange (hand-eye), to base (robot pose), to the user frame.
  [[nodiscard]] Eigen::Vector3d base_point(const Pose& flange_in_base,
                                           const Eigen::Vector3d& sensor) const {
    return flange_in_base * (hand_eye_ * sensor);
  }
  [[nodiscard]] Eigen::Vector3d user_point(const Eigen::Vector3d& base) const {
    return base_to_user_ * base;
  }

 private:
  Parameters p_;
  double cos_theta_, sin_theta_, tan_alpha_;
  Pose camera_to_sensor_, hand_eye_, base_to_user_;
};

// ---- Rendering direction (double only) ----

// The pinhole projection of a camera-frame point to undistorted pixels; nullopt behind the camera.
std::optional<Eigen::Vector2d> undistorted_pixel(const Parameters& p,
                                                 const Eigen::Vector3d& camera);

// The measured image point whose undistortion is `undistorted` (Newton's method on the Brown
// correction, to 1e-12 px), or nullopt if it does not converge (far outside the image).
std::optional<Eigen::Vector2d> image_from_undistorted(const Parameters& p,
                                                      const Eigen::Vector2d& undistorted);

// A sensor-frame point to the image point that would measure it: the inverse of sensor_point for
// points on the laser plane. nullopt behind the camera or where the distortion cannot be inverted.
std::optional<Eigen::Vector2d> image_point(const Parameters& p, const Eigen::Vector3d& sensor);

// Where the laser fan starts (its apex, in the plane X_S = 0 behind the working point; on Z_S for
// theta = 0) and the camera's projection centre, in the sensor frame.
Eigen::Vector3d laser_origin_in_sensor(const Parameters& p);
Eigen::Vector3d camera_centre_in_sensor(const Parameters& p);

// The hand-eye and user-frame poses of a parameter vector as Pose values, and back.
Pose hand_eye_pose(const Parameters& p);
Pose user_frame_pose(const Parameters& p);
void set_hand_eye_pose(Parameters& p, const Pose& pose);
void set_user_frame_pose(Parameters& p, const Pose& pose);

}  // namespace seamtrack::model
