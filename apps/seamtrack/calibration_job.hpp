// `seamtrack calibrate`: the paper's calibration on a cell. Plan the poses over the plate, scan it
// from each, detect and index the cones (the detector plugin), solve all 24 parameters (the
// optimiser plugin), re-detect with the refined parameters and solve again until the
// observations stop changing; then write the calibration (only when it is good), the report and
// the history entry. Design: docs/calibration.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "calibration_plan.hpp"
#include "cell_session.hpp"
#include "output.hpp"
#include "seamtrack/detector.hpp"
#include "seamtrack/host/detector_pool.hpp"
#include "seamtrack/model.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/problems/cone_calibration.hpp"
#include "seamtrack/world/cone_plate.hpp"

namespace seamtrack::cli {

// The manifest's `calibration:` section.
struct CalibrationSettings {
  std::string detector;                // detector id; empty: the cell's only detector
  std::string optimiser;               // optimiser id; empty: the first that accepts the problem
  Pose plate_pose = Pose::Identity();  // approximate plate frame in the robot base
  bool plate_pose_given = false;
  double distance_mm = 60;  // the paper's -60 / 0 / +60 mm, clipped to the sensor's range
  double tilt_deg = 10;     // the paper's +-10 deg about X and Y of the plate
  // Passes 2-3, 6-7, 10-11, 14-15 with the sensor turned 180 deg about the plate's normal: fixes
  // the hand-eye along the plate against the flange (not the paper's plan; docs/calibration.md).
  bool turned = false;
  double speed_mm_s = 30;
  int holdout_poses = 4;  // virtual cell: extra poses for evaluation only
  double dev_threshold_mm = 0.1;
  int max_rounds = 4;  // detect + solve rounds
  bool priors = true;  // principal point, L and alpha about the datasheet within its tolerances
  int threads = 0;     // detection threads (a detector instance each); 0: one per core
};

// Reads the section (absent: defaults); every problem is reported with its key path.
Result<CalibrationSettings> parse_calibration_settings(const YAML::Node& section);

// One pose's scan: what the detector needs, kept for the re-detection rounds.
struct PoseScan {
  PlannedPose plan;
  Scan scan;
};

// Everything before the first detection: the components, the plate, the start, the plan, and
// the scans (the expensive part on a real cell: the robot moves).
struct CalibrationSetup {
  host::DetectorInstance* detector = nullptr;
  std::shared_ptr<host::DetectorPool> detectors;  // `detector` and a copy per further core
  host::OptimiserInstance* optimiser = nullptr;
  std::shared_ptr<const world::ConePlate> plate;
  model::Parameters start{};  // the datasheet with the approximate plate pose
  std::vector<PlannedPose> plan;
  double nearer_mm = 0, farther_mm = 0;
  std::vector<PoseScan> scans;  // one per planned pose, in order
  double scan_s = 0;
};

// Finds the detector and the optimiser, plans the poses and scans the plate from each.
Result<CalibrationSetup> prepare_calibration(CellSession& session,
                                             const CalibrationSettings& settings,
                                             const Output& out);

// The problem with the start and the priors of `settings`, without observations.
ConeCalibrationProblem calibration_problem(const CalibrationSetup& setup,
                                           const CalibrationSettings& settings, std::uint64_t seed);

// The rows of the observation table from the calibration scans (or the hold-out ones), detected
// with the parameters `p`.
struct Observations {
  std::vector<ReferenceObservation> rows;
  std::vector<std::string> notes;  // per scan without observations: why
  int rejected_cones = 0;
};
Result<Observations> observe(host::DetectorPool& detectors, std::vector<PoseScan>& scans,
                             const model::Parameters& p, bool holdout);

// Runs the whole calibration; `out_dir` gets calibration.json (when accepted), the report and
// history.sqlite. Returns the JSON result of the acceptance interface.
Result<nlohmann::json> run_calibration(CellSession& session, const CalibrationSettings& settings,
                                       const std::filesystem::path& out_dir, const Output& out);

}  // namespace seamtrack::cli
