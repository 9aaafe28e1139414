#include "synthetic_plate.hpp"

#include "seamtrack/virtual/world.hpp"

namespace seamtrack::synthetic {

using namespace model;

Parameters datasheet() {
  return virtual_cell::virtual_head_datasheet();
}

Parameters truth() {
  Parameters p = datasheet();
  p[cu_px] += 12;
  p[cv_px] -= 8;
  p[k1_per_px2] = 1e-8;
  p[l_mm] *= 1.01;
  p[alpha_deg] += 0.6;
  p[theta_deg] = 0.3;
  p[hand_eye_x_mm] += 1.5;
  p[hand_eye_y_mm] -= 1.0;
  p[hand_eye_z_mm] += 0.8;
  p[hand_eye_rx_deg] = 0.7;
  p[hand_eye_ry_deg] = -0.5;
  p[hand_eye_rz_deg] = 0.4;
  set_user_frame_pose(p, pose_from_yaskawa({600, 0, 0, 0, 0, 0.5}));
  return p;
}

Parameters start() {
  Parameters p = datasheet();
  set_user_frame_pose(p, pose_from_yaskawa({601.2, -0.7, 0.6, 0.15, -0.2, 0.2}));
  return p;
}

PoseSet calibration_poses() {
  return {.depths_mm = {-40, 0, 40}, .tilts = {{0, 0}, {10, 0}, {-10, 0}, {0, 10}, {0, -10}}};
}

std::vector<ReferenceObservation> observe_plate(const Parameters& truth, const PoseSet& poses,
                                                int columns, int rows) {
  constexpr double kPitchMm = 4;
  const int kColumns = columns, kRows = rows;
  const Pose plate_in_base = user_frame_pose(truth);
  const Pose sensor_in_flange = hand_eye_pose(truth);
  // Level: X_S along the plate's X (the direction of travel), Z_S down into the plate.
  const Mat3<double> level = rotation_zyx_deg(180.0, 0.0, 0.0);
  std::vector<ReferenceObservation> table;
  int scan = 0;
  for (double depth : poses.depths_mm) {
    for (const Tilt& tilt : poses.tilts) {
      Pose sensor_in_plate = Pose::Identity();
      sensor_in_plate.linear() = rotation_zyx_deg(0.0, tilt.about_y_deg, 0.0) *
                                 rotation_zyx_deg(tilt.about_x_deg, 0.0, 0.0) * level;
      const Eigen::Vector3d x_s = sensor_in_plate.linear().col(0);
      const Eigen::Vector3d centre_at = -depth * sensor_in_plate.linear().col(2);
      for (int i = 0; i < kColumns; ++i) {
        for (int j = 0; j < kRows; ++j) {
          const Eigen::Vector3d point(kPitchMm * (i - (kColumns - 1) / 2.0),
                                      kPitchMm * (j - (kRows - 1) / 2.0), 0);
          // The travel along the plate's X that puts the point on the laser plane X_S = 0.
          const double travel = x_s.dot(point - centre_at) / x_s.x();
          sensor_in_plate.translation() = centre_at + travel * Eigen::Vector3d::UnitX();
          const auto image = image_point(truth, sensor_in_plate.inverse() * point);
          if (!image || !(image->x() >= 0 && image->x() < 1280) ||
              !(image->y() >= 0 && image->y() < 1024))
            continue;
          ReferenceObservation o;
          o.u_px = image->x();
          o.v_px = image->y();
          o.flange_in_base = plate_in_base * sensor_in_plate * sensor_in_flange.inverse();
          o.reference_mm = point;
          o.scan = scan;
          o.hole_i = i;
          o.hole_j = j;
          table.push_back(o);
        }
      }
      ++scan;
    }
  }
  return table;
}

}  // namespace seamtrack::synthetic
