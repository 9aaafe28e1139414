// A synthetic observation table for the optimisers' tests (calibration-lm, calibration-powell): the
// cone plate's reference points on a 4 mm grid over 80 x 60 mm, seen by a head that deviates from
// its datasheet, with image points made exactly by the true model.
#pragma once

#include <vector>

#include "seamtrack/model.hpp"
#include "seamtrack/problems/cone_calibration.hpp"

namespace seamtrack::synthetic {

// The virtual head's datasheet (virtual_cell::virtual_head_datasheet): 1280 x 1024 px of 4.8 um,
// f 8 mm, L 55 mm, alpha 20 deg, the sensor 210 mm below the flange.
model::Parameters datasheet();
// A real head: cu +12 px, cv -8 px, k1 1e-8 / px^2, L +1 %, alpha +0.6 deg, theta 0.3 deg,
// hand-eye off by (1.5, -1, 0.8) mm and (0.7, -0.5, 0.4) deg; the plate at (600, 0, 0) mm turned
// 0.5 deg about Z.
model::Parameters truth();
// Where a calibration starts: the datasheet, and the plate's pose as taught on the pendant.
model::Parameters start();

// The sensor's orientation relative to level (looking straight down at the plate, X_S along the
// plate's X): a tilt about the plate's X axis and then about its Y axis, degrees.
struct Tilt {
  double about_x_deg = 0;
  double about_y_deg = 0;
};

struct PoseSet {
  std::vector<double> depths_mm;  // the plate's centre at Z_S = depth
  std::vector<Tilt> tilts;
};

// Three depths (-40, 0, +40 mm) times five tilts (level, +-10 deg about X, +-10 deg about Y).
PoseSet calibration_poses();

// One row per reference point and pose: the robot moves along the plate's X axis until the point
// is on the laser plane; points outside the 1280 x 1024 image are not seen. The grid: `columns`
// x `rows` points 4 mm apart, centred on the plate's origin (21 x 16: 80 x 60 mm).
std::vector<ReferenceObservation> observe_plate(const model::Parameters& truth,
                                                const PoseSet& poses, int columns = 21,
                                                int rows = 16);

}  // namespace seamtrack::synthetic
