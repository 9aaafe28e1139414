// The calibration's pose plan over a cone plate: the paper's 15 passes (docs/calibration.md,
// "Pose plan"), optionally half of them with the sensor turned, plus hold-out passes.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/pose.hpp"

namespace seamtrack::cli {

// One scan pass of the plan, in the plate frame: the sensor frame at both ends.
struct PlannedPose {
  std::string name;  // "d-60 level", "d+0 rx+10", ...
  double distance_mm = 0, rx_deg = 0, ry_deg = 0;
  bool turned = false;  // the sensor turned 180 deg about the plate's normal
  Pose sensor_from = Pose::Identity(), sensor_to = Pose::Identity();  // plate frame
  bool holdout = false;
};

// The 15 poses (3 distances x level, +-tilt about X, +-tilt about Y), passes along X over the
// plate through the large holes, plus `holdout` extra poses. `turned`: passes 2-3, 6-7, 10-11 and
// 14-15 with the sensor turned 180 deg about the plate's normal: every tilt is scanned both
// ways round, and each way round is scanned in both directions of travel.
std::vector<PlannedPose> plan_calibration_poses(const Eigen::Vector2d& plate_size_mm,
                                                double centre_y_mm, double near_mm, double far_mm,
                                                double tilt_deg, int holdout, bool turned = false);

}  // namespace seamtrack::cli
