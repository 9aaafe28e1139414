// The paper's lap-seam validation ("Validation of welding edge detection", Fig. 6) on the virtual
// cell: the edge of the upper sheet scanned from seven poses (REF square to the sheets with the
// range centre on the edge, ±DZ along the sensor's axis, ±RX about the weld direction, ±RY about
// the laser line), several times each, and measured with a calibration. Per pose: accuracy (the
// mean deviation of the edge from REF's) and repeatability (the average scatter over the
// repeats) along Y (across the seam) and Z (its normal). Used by `seamtrack validate lap-seam`.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cell_session.hpp"
#include "seamtrack/model.hpp"

namespace seamtrack::cli {

struct LapValidationOptions {
  int repeats = 10;
  double length_mm = 280;  // of edge, centred on the scene's scan pass
  double dz_mm = 10;       // the ±DZ poses
  double rx_deg = 10;      // the ±RX poses
  double ry_deg = 10;      // the ±RY poses
  double bin_mm = 1.0;     // edge points are compared per bin of this length along the seam
  double target_y_mm = 0.03, target_z_mm = 0.1;  // ours (the paper's: 0.06 and 0.2)
  std::string detector;                          // detector id; empty: the cell's lap-seam detector
};

// Runs the experiment and writes `out_dir`/lap-seam-validation.png (Fig. 6) and
// `out_dir`/lap-seam-edges.csv (every edge point). JSON: poses (name, accuracy_y_mm,
// accuracy_z_mm, their standard errors accuracy_y_se_mm and accuracy_z_se_mm from the scatter of
// the passes' means, repeatability_y_mm, repeatability_z_mm, profiles, edges, mean_confidence, and
// on the virtual cell truth_error_y_mm, truth_error_z_mm), targets, passed, plot, csv, seconds.
Result<nlohmann::json> validate_lap_seam(CellSession& session, const model::Parameters& p,
                                         const std::string& calibration_name,
                                         const LapValidationOptions& options,
                                         const std::filesystem::path& out_dir, const Output& out);

}  // namespace seamtrack::cli
