// A profile is what one camera frame of a laser triangulation sensor yields: for each image column
// where the stripe was found, its sub-pixel image position, optionally triangulated into 3D.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/time.hpp"

namespace seamtrack {

struct ProfilePoint {
  double u = 0;         // image column in pixels (the column index, sub-pixel after undistortion)
  double v = 0;         // sub-pixel row of the stripe centre in pixels
  float intensity = 0;  // peak value in DN
  float width_px = 0;   // stripe width (FWHM) in pixels, 0 when unknown
};

struct Profile {
  Timestamp trigger_time;      // exposure trigger, CLOCK_MONOTONIC
  std::uint64_t frame_id = 0;  // camera frame counter, for drop detection
  std::vector<ProfilePoint> points;
  // Empty, or one 3D point per entry of `points` in the sensor frame (mm), filled by the
  // measurement model once a calibration is known.
  std::vector<Eigen::Vector3d> sensor_points;

  [[nodiscard]] bool has_3d() const { return !sensor_points.empty(); }
};

}  // namespace seamtrack
