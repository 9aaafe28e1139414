#include "calibration_plan.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include <fmt/format.h>

namespace seamtrack::cli {

std::vector<PlannedPose> plan_calibration_poses(const Eigen::Vector2d& plate_size_mm,
                                                double centre_y_mm, double near_mm, double far_mm,
                                                double tilt_deg, int holdout, bool turned) {
  std::vector<PlannedPose> plan;
  const double half = plate_size_mm.x() / 2 + 5;
  auto add = [&](double distance, double rx, double ry, bool is_holdout, bool turn = false) {
    PlannedPose p;
    p.distance_mm = distance;
    p.rx_deg = rx;
    p.ry_deg = ry;
    p.turned = turn;
    p.holdout = is_holdout;
    p.name = fmt::format("{}d{:+.0f}{}{}{}", is_holdout ? "hold-out " : "", distance,
                         rx != 0 ? fmt::format(" rx{:+.0f}", rx) : "",
                         ry != 0 ? fmt::format(" ry{:+.0f}", ry) : (rx == 0 ? " level" : ""),
                         turn ? " turned" : "");
    // Level: X_S along +X (the travel), Z_S down; tilted about the plate's X and Y through the
    // pass's line, and turned about the plate's Z; the working point `distance` back along the
    // tilted view from the surface.
    const Eigen::Matrix3d tilt =
        (Eigen::AngleAxisd(turn ? std::numbers::pi : 0.0, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(ry * std::numbers::pi / 180, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rx * std::numbers::pi / 180, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    Pose sensor = Pose::Identity();
    sensor.linear() = tilt * Eigen::Vector3d(1, -1, -1).asDiagonal();
    const Eigen::Vector3d back = tilt * Eigen::Vector3d(0, 0, distance);
    p.sensor_from = sensor;
    p.sensor_from.translation() = Eigen::Vector3d(-half, centre_y_mm, 0) + back;
    p.sensor_to = sensor;
    p.sensor_to.translation() = Eigen::Vector3d(half, centre_y_mm, 0) + back;
    plan.push_back(p);
  };
  // Turned: passes 2-3, 6-7, ... (counting from 1). A pair of passes goes both ways along X (see
  // below), so the sensor sees the travel both ways round in each orientation; and every tilt
  // (level, +-rx, +-ry) is scanned turned at one or two of the three distances and not turned
  // at the others. With the
  // sensor always the same way round, a hand-eye error along the plate moves every pose's
  // points alike and the user frame absorbs it: the plate frame stays right, the robot's base
  // does not. Turned, the same error moves the points the other way.
  for (double distance : {-near_mm, 0.0, far_mm})
    for (const auto& [rx, ry] : std::array<std::pair<double, double>, 5>{
             {{0, 0}, {tilt_deg, 0}, {-tilt_deg, 0}, {0, tilt_deg}, {0, -tilt_deg}}})
      // Pass index i from 0: turned when (i + 1) / 2 is odd, i.e. i = 1, 2, 5, 6, 9, 10, 13, 14.
      add(distance, rx, ry, false, turned && (plan.size() + 1) / 2 % 2 == 1);
  // Every other pass the other way along X: a camera/robot time offset then shifts the plate
  // forward in one and back in the next, instead of shifting the whole plate (which the user
  // frame would absorb, leaving a hidden error along the travel).
  for (std::size_t i = 1; i < plan.size(); i += 2)
    std::swap(plan[i].sensor_from, plan[i].sensor_to);
  // Hold-out poses between the planned ones, tilted about both axes at once.
  const double h = tilt_deg / 2;
  const std::array<std::array<double, 3>, 8> extra = {{{-near_mm / 2, h, h},
                                                       {far_mm / 2, -h, -h},
                                                       {far_mm / 2, h, -h},
                                                       {-near_mm / 2, -h, h},
                                                       {0, h, h},
                                                       {0, -h, -h},
                                                       {-near_mm / 2, 0, -h},
                                                       {far_mm / 2, h, 0}}};
  for (int i = 0; i < holdout && i < int(extra.size()); ++i)
    add(extra[std::size_t(i)][0], extra[std::size_t(i)][1], extra[std::size_t(i)][2], true);
  return plan;
}

}  // namespace seamtrack::cli
