// `seamtrack weld JOB`: an adaptive multilayer welding job on a circumferential V-groove
// (docs/welding.md). The job file names the cell, the pipe (its pose in the robot base), the
// process, the layers and the inspection level. The run, every stage journaled atomically in
// OUT/job-state.json before the next begins:
//   1. scan the groove all round (with the link's positioner, one turn of the pipe under the
//      still head; else tangent passes of the robot, a few per section) and measure it per
//      section (v-groove detector, the plate line);
//   2. plan the layers (multilayer-fill optimiser); a plan with findings is refused here, before
//      any welding, naming the sections;
//   3. per layer, per bead: program the robot link (the bead's torch pose per section into
//      position variables, its travel speed into real variables), weld (on the virtual cell the
//      bead-deposition model lays it, section by section), then re-scan and re-plan what is left;
//   4. inspect the final scan against the target geometry and ISO 5817.
// `--resume` continues from the journal: from the last completed section of the last bead.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "output.hpp"
#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/problems/layer_plan.hpp"
#include "weld_inspection.hpp"

namespace seamtrack::cli {

struct WeldJob {
  std::filesystem::path file;
  std::string name;
  std::filesystem::path cell;           // the manifest, relative to the job file
  std::string calibration = "nominal";  // FILE (relative to the job file), nominal or truth
  // The pipe's frame in the robot base: X along the axis (pipe at x < 0, the groove at x = 0),
  // angles about X from +Z towards +Y (the virtual cell's v-groove-pipe scene frame).
  std::array<double, 6> pipe_pose{600, 0, 0, 0, 0, 0};
  double outer_diameter_mm = 200;
  double wall_mm = 10;
  int sections = 8;  // around the circumference; the plan adapts per section
  int layers = 5;
  double cap_height_mm = 1.0;
  double cap_overhang_mm = 1.0;
  WeldProcess process;
  std::array<double, 6> torch{0, 0, 300, 0, 0, 0};  // the torch TCP in the flange frame
  double scan_speed_mm_s = 50;
  int scan_passes = 3;  // per section, each tangent to the pipe: together the whole circumference
  // With a positioner on the robot link (and this true), one turn of the pipe under the still
  // head scans the whole circumference instead; the pipe's axis is the positioner's.
  bool scan_with_positioner = true;
  int first_variable = 40;  // P and R variables from here, one per section
  QualityLevel level = QualityLevel::B;
  double tolerance_mm = 0.5;
  double scatter_pct = 1.0;  // virtual cell: the process's scatter of the bead area, per section
  std::string detector;      // id; empty: the cell's v-groove detector
  std::string optimiser;     // id; empty: the cell's optimiser that plans layers
};

// Reads and checks a job file: unknown keys, missing ones and bad values are refused with the key.
Result<WeldJob> read_weld_job(const std::filesystem::path& file);

struct WeldRun {
  bool resume = false;
  // A drill of the journal: end the process (as a kill would, without cleaning up) once this many
  // bead sections are welded. Negative: never.
  int crash_after_sections = -1;
};

// Runs the job; writes job-state.json, weld.html and its figures to `out_dir`. JSON: layers,
// beads, fill_error_max_pct, max_deviation_mm, inspection {level, passed, findings}, sections (per
// section: gap, speeds, fill), refused and findings when the plan is refused.
struct CellSession;
Result<nlohmann::json> run_weld_job(CellSession& session, const WeldJob& job,
                                    const std::filesystem::path& out_dir, const WeldRun& run,
                                    const Output& out);

}  // namespace seamtrack::cli
