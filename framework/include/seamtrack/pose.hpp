// Rigid poses. Inside seamtrack a pose is an Eigen isometry in millimetres; vendor conventions are
// converted at the plugin edge. Yaskawa (and this SDK's manifest format) write a pose as
// X, Y, Z in mm and Rx, Ry, Rz in degrees with R = Rz(Rz) * Ry(Ry) * Rx(Rx): fixed-axis X-Y-Z.
#pragma once

#include <Eigen/Geometry>

#include "seamtrack/time.hpp"

namespace seamtrack {

using Pose = Eigen::Isometry3d;

// A pose in the Yaskawa convention (the units of a robot pendant).
struct YaskawaPose {
  double x_mm = 0, y_mm = 0, z_mm = 0;
  double rx_deg = 0, ry_deg = 0, rz_deg = 0;
};

// R = Rz * Ry * Rx with the angles in degrees; translation in mm.
Pose pose_from_yaskawa(const YaskawaPose& p);

// The inverse of pose_from_yaskawa. Angles come out in (-180, 180], Ry in [-90, 90]. At Ry = ±90°
// (gimbal lock) only Rz ∓ Rx is determined; Rx is then reported as 0.
YaskawaPose to_yaskawa(const Pose& pose);

// Angle of the rotation between two poses in radians and the distance between their origins in mm.
double rotation_distance_rad(const Pose& a, const Pose& b);
double translation_distance_mm(const Pose& a, const Pose& b);

// The pose a fraction s of the way from a to b: the origin interpolated linearly, the orientation
// by slerp (constant angular speed along the shorter arc). s = 0 gives a, s = 1 gives b.
Pose interpolate(const Pose& a, const Pose& b, double s);

// A pose sampled at a CLOCK_MONOTONIC time, e.g. the robot flange in the base frame.
struct TimedPose {
  Timestamp time;
  Pose pose = Pose::Identity();
};

}  // namespace seamtrack
