// What every seam detector plugin does with a scan around its per-profile detection: each
// profile's (y, z) points in the sensor frame, a feature's point and directions in the base frame,
// and the detection's summary message. Header-only, on the SDK (the core itself needs only Eigen).
#pragma once

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "profile_features.hpp"
#include "seamtrack/sdk.hpp"

namespace seamtrack::profile_features {

// Profile k's points in the sensor frame as (y, z): its 3D points, or the measurement model with
// the scan's parameters; points off the laser plane are dropped. With `intensity`, each kept
// point's stripe peak too. Fails when the scan has neither 3D points nor parameters.
inline Status sensor_points(const Scan& scan, std::size_t k, std::string_view detector,
                            std::vector<Point>& points, std::vector<float>* intensity = nullptr) {
  const Profile& profile = scan.profiles[k];
  if (!profile.has_3d() && !scan.parameters)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("the {} detector needs 3D profiles or the scan's "
                                  "measurement-model parameters",
                                  detector));
  points.clear();
  if (intensity) intensity->clear();
  for (std::size_t i = 0; i < profile.points.size(); ++i) {
    const Eigen::Vector3d s = profile.has_3d()
                                  ? profile.sensor_points[i]
                                  : model::sensor_point(scan.parameters->data(),
                                                        profile.points[i].u, profile.points[i].v);
    if (!std::isfinite(s.y()) || !std::isfinite(s.z())) continue;
    points.emplace_back(s.y(), s.z());
    if (intensity) intensity->push_back(profile.points[i].intensity);
  }
  return {};
}

// Whether the scan's features can be in the base frame: it has poses for every profile and the
// measurement-model parameters.
inline bool in_base_frame(const Scan& scan) {
  return scan.parameters && scan.poses.size() == scan.profiles.size();
}

// A sensor-frame (y, z) of profile k as a feature's point: in the base frame when the scan allows
// (through the pose and the hand-eye), else (0, y, z) in the sensor frame.
inline Eigen::Vector3d feature_point(const Scan& scan, std::size_t k, const Point& yz) {
  const Eigen::Vector3d sensor(0.0, yz.x(), yz.y());
  return in_base_frame(scan)
             ? model::base_point(scan.parameters->data(), scan.poses[k].pose, sensor)
             : sensor;
}

// A sensor-frame direction of profile k in the feature's frame (see feature_point).
inline Eigen::Vector3d feature_direction(const Scan& scan, std::size_t k,
                                         const Eigen::Vector3d& sensor) {
  return in_base_frame(scan)
             ? Eigen::Vector3d(
                   (scan.poses[k].pose * model::hand_eye_pose(*scan.parameters)).linear() * sensor)
             : sensor;
}

// The tally of one detection over a scan, and its message: "<what> in 12 of 20 profiles (base
// frame); 3 below confidence 0.5; last miss: <why>".
struct DetectionTally {
  std::size_t found = 0;
  std::size_t low = 0;  // found, but below the minimum confidence
  std::string last_reason;

  [[nodiscard]] std::string message(std::string_view what, const Scan& scan,
                                    double min_confidence) const {
    const std::size_t total = scan.profiles.size();
    return fmt::format("{} in {} of {} profiles ({} frame){}{}", what, found, total,
                       in_base_frame(scan) ? "base" : "sensor",
                       low > 0 ? fmt::format("; {} below confidence {}", low, min_confidence) : "",
                       found < total && !last_reason.empty() ? "; last miss: " + last_reason : "");
  }
};

}  // namespace seamtrack::profile_features
