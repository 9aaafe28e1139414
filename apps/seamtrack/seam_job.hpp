// `seamtrack track JOB`: a lap-seam weld job on a cell (docs/tracking.md). The job file names the
// cell, the seam as drawn (base frame), the welding tool (its focus relative to the
// profilometer's range centre) and the teaching and tracking settings. The run:
//   1. pre-scan along the drawn seam, detect the edge, teach a smoothed path (files, and the
//      robot's position variables when the link has them);
//   2. drive the focus along the taught path (laser welding from a taught path);
//   3. weld pass with real-time tracking: the drawn path, corrected from the look-ahead profiles
//      through the link's path-correction capability; a seam lost beyond the grace distance stops
//      the robot.
// On the virtual cell both passes are measured against the true edge: the positioning error.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "output.hpp"
#include "seamtrack/error.hpp"
#include "seamtrack/tracking/path.hpp"
#include "seamtrack/tracking/tracker.hpp"

namespace seamtrack::cli {

struct SeamJob {
  std::filesystem::path file;
  std::string name;
  std::filesystem::path cell;           // the manifest, relative to the job file
  std::string calibration = "nominal";  // FILE (relative to the job file), nominal or truth
  Eigen::Vector3d seam_from = Eigen::Vector3d::Zero(), seam_to = Eigen::Vector3d::Zero();
  Eigen::Vector3d seam_normal = Eigen::Vector3d::UnitZ();
  double speed_mm_s = 20;
  double scan_speed_mm_s = 30;
  Eigen::Vector3d focus_offset_mm{-30, 0, 0};  // sensor frame, from the range centre
  // The welding tool's TCP in the flange frame (X, Y, Z mm, Rx, Ry, Rz deg, as in the
  // controller's tool file): when given, the focus is this TCP instead of the focus offset.
  std::optional<std::array<double, 6>> tool;
  double work_angle_deg = 0, travel_angle_deg = 0;
  double run_in_mm = 10;  // the weld pass starts this far before the seam, arc off
  tracking::TeachOptions teach;
  tracking::TrackerOptions tracker;
  std::optional<int> export_position_variables;  // first P variable for the taught path
  int export_points = 16;                        // ... and how many points go there
  std::string detector;                          // id; empty: the cell's lap-seam detector
};

// Reads and checks a job file: unknown keys, missing ones and bad values are refused with the key.
Result<SeamJob> read_seam_job(const std::filesystem::path& file);

// Runs the job on an opened cell; writes taught-path.json/.csv, tracking.csv and tracking.png to
// `out_dir`. JSON: taught (points, length_mm, residual_rms_mm, weak_points, exported), taught_pass
// and tracked_pass (each positioning_error_mm with lateral and vertical mean, rms, max on the
// virtual cell), tracking (corrections, limited, holding, max_correction_mm, data_age_ms median
// and max, stopped, message).
struct CellSession;
Result<nlohmann::json> run_seam_job(CellSession& session, const SeamJob& job,
                                    const std::filesystem::path& out_dir, const Output& out);

}  // namespace seamtrack::cli
