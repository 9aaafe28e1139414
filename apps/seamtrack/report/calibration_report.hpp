// The calibration report: a self-contained report.html with the paper's Fig. 5 statistics (mean,
// stdev, min, max of the final deviations along X, Y, Z), a histogram per axis and the deviations
// per pose as PNGs, the parameter table and the command's JSON summary. The report is data: the
// caller fills it from the solved problem, this library only draws and writes.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "seamtrack/error.hpp"

namespace seamtrack::report {

// One of the 24 parameters of the measurement model, in its unit (model::kParamNames).
struct ParameterRow {
  std::string name;
  double start = 0;
  double solution = 0;
  std::optional<double> truth;  // the virtual cell's true value
  std::optional<double> stdev;  // from the covariance, when it could be computed
  bool fixed = false;           // held at its start value
};

// A strong correlation between two estimated parameters.
struct Correlation {
  std::string first, second;
  double coefficient = 0;  // -1 .. 1
};

struct CalibrationReport {
  std::string title;  // "virtual-small-plate: cone-plate-small, 15 poses"
  std::string created_utc;
  bool converged = false;
  std::string termination_message;
  std::vector<std::string> warnings;
  double dev_mm = 0;        // eq. 12 over the used reference points
  double processing_s = 0;  // wall time of the calibration
  // Final deviations (measured minus reference, plate frame) of the used reference points, and
  // the pose (scan) index of each; same length, at least one.
  std::vector<Eigen::Vector3d> residuals_mm;
  std::vector<int> residual_pose;
  std::vector<std::string> rejected;  // "hole (3, -2) in scan 7: 0.41 mm"
  std::vector<ParameterRow> parameters;
  std::vector<Correlation> correlations;
  std::optional<Eigen::Vector3d> holdout_rms_mm;  // per axis; the virtual cell only
  std::string plate_ply;   // relative to the report directory, written by the caller; empty: none
  nlohmann::json summary;  // the command's JSON result, shown verbatim; null: left out
};

// Why a report cannot be written, naming the field and the rule it breaks; ok when it can.
Status validate(const CalibrationReport& report);

struct AxisStats {
  double mean = 0;
  double stdev = 0;  // sample standard deviation (divides by n - 1); 0 for a single value
  double min = 0;
  double max = 0;
};

// Fig. 5's table: the statistics of X, Y and Z of `deviations`; all NaN when it is empty.
std::array<AxisStats, 3> axis_statistics(const std::vector<Eigen::Vector3d>& deviations);

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};
// One colour per axis in every figure: X red, Y green, Z blue.
inline constexpr std::array<Rgb, 3> kAxisColours = {{{214, 39, 40}, {44, 160, 44}, {31, 119, 180}}};

// The Freedman-Diaconis bin count (bin width 2 IQR / cbrt(n)), sqrt(n) when the interquartile range
// is zero, bounded to 10..60.
int histogram_bin_count(const std::vector<double>& values);

struct FigureSize {
  int width = 800;  // pixels; at least 320 x 240
  int height = 500;
};

// A histogram of deviations along one axis ("X"), with the mean and +-1 sigma marked and the title
// "Deviation along X (mm): mean ..., σ ..., n ...". Values must be finite, at least one.
Status write_histogram_png(const std::filesystem::path& file, const std::vector<double>& values_mm,
                           std::string_view axis_label, Rgb colour, FigureSize size = {});

// Per pose index, the distribution of |deviation|: a min-max whisker, the interquartile box and
// the median, against the mean |deviation| of all poses. The figure widens with many poses.
Status write_pose_deviation_png(const std::filesystem::path& file,
                                const std::vector<Eigen::Vector3d>& deviations_mm,
                                const std::vector<int>& pose, FigureSize size = {});

// Writes into `dir` (created when missing) histogram-x.png, histogram-y.png, histogram-z.png,
// residuals-by-pose.png and, last, report.html, each atomically. Returns the paths written. An
// invalid report (see validate) writes nothing.
Result<std::vector<std::filesystem::path>> write_calibration_report(
    const std::filesystem::path& dir, const CalibrationReport& report);

}  // namespace seamtrack::report
