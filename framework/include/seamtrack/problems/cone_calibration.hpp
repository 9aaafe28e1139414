// The cone-plate calibration problem (paper: "System calibration"): the observation table of
// reference points, one row per cone centre seen in one scan, and the 24 parameters of the
// measurement model that bring every row onto its reference point. Posed by `seamtrack calibrate`,
// solved by an optimiser plugin (calibration-lm, calibration-powell). Data only; a change is a
// new problem type, never an edit of this one.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/error.hpp"
#include "seamtrack/model.hpp"
#include "seamtrack/optimiser.hpp"
#include "seamtrack/pose.hpp"

namespace seamtrack {

// One row of the paper's observation table: the image point (u, v) of a reference point, the
// robot pose it was seen from, and where it is on the plate.
struct ReferenceObservation {
  double u_px = 0;  // image point as extracted (distorted pixels)
  double v_px = 0;
  Pose flange_in_base = Pose::Identity();                  // at the reference point's trigger time
  Eigen::Vector3d reference_mm = Eigen::Vector3d::Zero();  // plate (reference) frame
  int scan = 0;                                            // which scan of the plan
  int hole_i = 0, hole_j = 0;                              // grid index of the cone
};

// Why an observation was left out of the final solution.
enum class Rejection : std::uint8_t {
  none,
  outlier,  // its deviation is far beyond the others' scatter (dirt, a burr, a misdetection)
};

class ConeCalibrationProblem final : public Problem {
 public:
  static constexpr std::string_view kType = "calibration.cone-plate.v1";
  [[nodiscard]] std::string_view type() const override { return kType; }

  // ---- inputs ----
  std::vector<ReferenceObservation> observations;
  model::Parameters start{};  // the starting point (datasheet, or the last calibration)
  // Held at their start value. By default dU and dV: only f/dU and f/dV are observable.
  std::array<bool, model::kParamCount> fixed = default_fixed();
  // Optional Gaussian priors about the start value, in the parameter's unit; 0: none.
  std::array<double, model::kParamCount> prior_sigma{};
  // The paper's convergence rule: relative change of DEV below `dev_tolerance` and DEV below
  // `dev_threshold_mm`.
  double dev_threshold_mm = 0.1;
  double dev_tolerance = 0.0002;
  int max_iterations = 200;
  // An observation deviating more than this many robust standard deviations (per axis) from
  // the others is rejected as an outlier and the problem solved again without it. 0: never.
  double outlier_sigmas = 5.0;
  std::uint64_t seed = 1;  // for optimisers that randomise (multi-start)
  // Where the search begins, when set: the previous round's solution, so that a re-detection
  // round starts near its answer. Priors stay about `start`, and fixed parameters keep their
  // `start` values.
  std::optional<model::Parameters> initial;
  // Whether to compute the covariance, the singular values and their warnings. The rounds of a
  // calibration before the last skip them; the outputs are then left empty.
  bool analyse = true;

  // ---- outputs ----
  model::Parameters solution{};
  double dev_mm = std::numeric_limits<double>::quiet_NaN();  // eq. 12 over the used rows
  // Measured minus reference, plate frame, for every observation (used or not).
  std::vector<Eigen::Vector3d> residuals_mm;
  std::vector<Rejection> rejected;  // per observation
  // Covariance of the estimated parameters (row-major 24 x 24, parameter units; zero rows and
  // columns for fixed ones), empty when it could not be computed.
  std::vector<double> covariance;
  // Singular values of the column-scaled Jacobian at the solution, largest first (free
  // parameters only), and the parameter combination of the smallest, as (name, weight) pairs.
  std::vector<double> singular_values;
  std::vector<std::pair<std::string, double>> weakest_direction;
  std::vector<std::string> warnings;  // weak directions, strong correlations, ...
  int evaluations = 0;                // cost (DEV) evaluations, or residual-block evaluations

  static std::array<bool, model::kParamCount> default_fixed() {
    std::array<bool, model::kParamCount> f{};
    f[model::du_mm] = f[model::dv_mm] = true;
    return f;
  }
};

// The deviation of one observation through the whole chain: measured minus reference, in the
// plate frame (the user frame of `p` is the plate's pose in the base frame).
template <typename T>
model::Vec3<T> reference_deviation(const T* p, const ReferenceObservation& o) {
  return model::user_point(p, o.flange_in_base, T(o.u_px), T(o.v_px)) - o.reference_mm.cast<T>();
}

// Eq. 12: DEV, the mean 3D distance of the measured reference points to the plate's, over the
// observations not rejected (all when `rejected` is empty).
inline double mean_deviation_mm(const model::Parameters& p,
                                const std::vector<ReferenceObservation>& observations,
                                const std::vector<Rejection>& rejected = {}) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    if (!rejected.empty() && rejected[i] != Rejection::none) continue;
    sum += reference_deviation(p.data(), observations[i]).norm();
    ++n;
  }
  return n ? sum / double(n) : std::numeric_limits<double>::quiet_NaN();
}

// ---- Shared by every optimiser of this problem ----

// Where the search begins: `initial` when set, with the fixed parameters at their `start`
// values; else `start`.
inline model::Parameters search_start(const ConeCalibrationProblem& problem) {
  if (!problem.initial) return problem.start;
  model::Parameters p = *problem.initial;
  for (std::size_t i = 0; i < model::kParamCount; ++i)
    if (problem.fixed[i]) p[i] = problem.start[i];
  return p;
}

// The paper's service warning, for a DEV above the threshold or no convergence.
inline constexpr std::string_view kCalibrationServiceWarning =
    "check the robot's accuracy, clean the optics, check the exposure, refocus";

// Every input of the problem that an optimiser relies on: observations present and finite,
// start finite with every viewing ray on the laser plane, priors >= 0, something free, the
// convergence rule's values in range. The message names the field.
Status validate(const ConeCalibrationProblem& problem);

// The outlier rule: per axis of the plate frame, the robust standard deviation of the residuals
// over the rows in use (1.4826 times the median absolute deviation from the median: sigma for
// Gaussian scatter, unmoved by a few wild rows). A row with any axis more than `sigmas` of those
// and more than `min_mm` from that axis's median is an outlier (dirt, a burr, a misdetection).
// The floor keeps near-perfect data, whose tiny scatter would make any row an outlier, whole.
inline constexpr double kMinOutlierMm = 0.02;

struct AxisScatter {
  Eigen::Vector3d median = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
};

// Over the rows whose `rejected` entry is none (all rows when `rejected` is empty); zeros when no
// row is in use. The median of an even count is the upper of the middle two.
AxisScatter robust_scatter(const std::vector<Eigen::Vector3d>& residuals,
                           const std::vector<Rejection>& rejected);

// Marks the rows in use that break the rule as Rejection::outlier (`rejected` is sized to the
// residuals if it is not); returns how many it marked.
std::size_t mark_outliers(const std::vector<Eigen::Vector3d>& residuals, double sigmas,
                          double min_mm, std::vector<Rejection>& rejected);

}  // namespace seamtrack
