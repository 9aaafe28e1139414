#include "powell_calibration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "mean_deviation.hpp"
#include "powell_minimiser.hpp"

namespace seamtrack::powell {

namespace {

using model::Parameters;
using Fixed = std::array<bool, model::kParamCount>;

// A Powell run stops when a sweep lowers DEV by less than this part of the restart tolerance, so
// that successive runs can agree to within it, or by less than this many mm (far below anything
// measurable; it only ends runs on noise-free data).
constexpr double kRunToleranceFraction = 0.1;
constexpr double kRunAbsoluteToleranceMm = 1e-9;
// Draws of a randomised start whose rays all meet the laser plane, before giving up on it.
constexpr int kMaxDraws = 100;

Parameters make_scales() {
  using namespace model;
  constexpr double kCornerRadiusPx = 800;  // about the image corner's distance from the centre
  Parameters s{};
  s[cu_px] = s[cv_px] = 1;
  // Each distortion term moves the image corner by about 1e-3 * 800 px = 0.8 px per unit.
  s[k1_per_px2] = 1e-3 / (kCornerRadiusPx * kCornerRadiusPx);
  s[k2_per_px4] = 1e-3 / std::pow(kCornerRadiusPx, 4);
  s[p1_per_px] = s[p2_per_px] = 1e-3 / kCornerRadiusPx;
  s[f_mm] = 0.01;              // scales the image by 1/800: about a pixel at the edge
  s[du_mm] = s[dv_mm] = 6e-6;  // the same relative change as f's (only f/dU and f/dV matter)
  s[l_mm] = 0.1;
  s[alpha_deg] = s[theta_deg] = 0.1;
  for (std::size_t i = hand_eye_x_mm; i <= hand_eye_z_mm; ++i) s[i] = 0.1;
  for (std::size_t i = hand_eye_rx_deg; i <= hand_eye_rz_deg; ++i) s[i] = 0.1;
  for (std::size_t i = user_x_mm; i <= user_z_mm; ++i) s[i] = 0.1;
  for (std::size_t i = user_rx_deg; i <= user_rz_deg; ++i) s[i] = 0.1;
  return s;
}

// The free parameters as a vector of scaled coordinates (value / scale), and back; the fixed ones
// keep the values of `base`.
class ScaledParameters {
 public:
  ScaledParameters(const Parameters& base, const Fixed& fixed) : base_(base) {
    for (std::size_t i = 0; i < model::kParamCount; ++i)
      if (!fixed[i]) free_.push_back(i);
  }
  [[nodiscard]] Eigen::VectorXd scaled(const Parameters& p) const {
    Eigen::VectorXd x(static_cast<Eigen::Index>(free_.size()));
    for (std::size_t j = 0; j < free_.size(); ++j)
      x[static_cast<Eigen::Index>(j)] = p[free_[j]] / parameter_scales()[free_[j]];
    return x;
  }
  // Writes into `p` (which then holds base's fixed values): no allocation.
  void unscale(const Eigen::VectorXd& x, Parameters& p) const {
    p = base_;
    for (std::size_t j = 0; j < free_.size(); ++j)
      p[free_[j]] = x[static_cast<Eigen::Index>(j)] * parameter_scales()[free_[j]];
  }
  [[nodiscard]] const std::vector<std::size_t>& free() const { return free_; }

 private:
  Parameters base_;
  std::vector<std::size_t> free_;
};

// Uniform in +-fraction of each free parameter's value; a value near zero would not move, so the
// interval is at least +-fraction of the parameter's scale.
Parameters randomised(const Parameters& centre, const std::vector<std::size_t>& free,
                      double fraction, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Parameters p = centre;
  for (std::size_t i : free)
    p[i] += unit(rng) * fraction * std::max(std::abs(centre[i]), parameter_scales()[i]);
  return p;
}

// A randomised start at which DEV is defined (every ray meets the laser plane); the centre itself
// if kMaxDraws draws all miss. Counts the DEV evaluations.
Parameters restart_point(const Parameters& centre, const std::vector<std::size_t>& free,
                         double fraction, const MeanDeviation& dev, std::mt19937_64& rng,
                         int& evaluations) {
  for (int draw = 0; draw < kMaxDraws; ++draw) {
    const Parameters p = randomised(centre, free, fraction, rng);
    ++evaluations;
    if (std::isfinite(dev(p))) return p;
  }
  return centre;
}

// The outcome of one multi-start search.
struct Search {
  Parameters best{};
  double dev_mm = 0;
  int runs = 0;
  int iterations = 0;
  int evaluations = 0;
  double last_change = 0;  // relative change of the best DEV in the last run
  bool converged = false;
};

Search multi_start(const ConeCalibrationProblem& problem, const std::vector<Rejection>& rejected,
                   const Parameters& start, const CalibrationOptions& options,
                   std::mt19937_64& rng) {
  const MeanDeviation dev(problem.observations, rejected);
  const ScaledParameters scaling(start, problem.fixed);
  Parameters trial = start;  // the objective's buffer
  const Objective objective = [&](const Eigen::VectorXd& x) {
    scaling.unscale(x, trial);
    return dev(trial);
  };
  const PowellOptions powell{.max_iterations = options.max_iterations,
                             .relative_tolerance = kRunToleranceFraction * problem.dev_tolerance,
                             .absolute_tolerance = kRunAbsoluteToleranceMm,
                             .line_tolerance = options.line_tolerance};

  Search search;
  search.best = start;
  search.dev_mm = dev(start);
  search.evaluations = 1;
  double previous = search.dev_mm;
  for (int run = 1; run <= options.max_restarts; ++run) {
    const Parameters from = run == 1
                                ? start
                                : restart_point(search.best, scaling.free(), options.randomisation,
                                                dev, rng, search.evaluations);
    const PowellResult result = minimise_powell(objective, scaling.scaled(from), powell);
    search.runs = run;
    search.iterations += result.iterations;
    search.evaluations += result.evaluations;
    if (result.f < search.dev_mm) {
      search.dev_mm = result.f;
      scaling.unscale(result.x, search.best);
    }
    search.last_change = previous > 0 ? std::abs(previous - search.dev_mm) / previous : 0;
    previous = search.dev_mm;
    // At least one randomised restart: convergence means that it found nothing better.
    if (run > 1 && search.last_change < problem.dev_tolerance &&
        search.dev_mm < problem.dev_threshold_mm) {
      search.converged = true;
      break;
    }
  }
  return search;
}

// Measured minus reference for every observation, by the problem's own definition.
std::vector<Eigen::Vector3d> deviations(const Parameters& p,
                                        const std::vector<ReferenceObservation>& observations) {
  std::vector<Eigen::Vector3d> d(observations.size());
  for (std::size_t i = 0; i < observations.size(); ++i)
    d[i] = reference_deviation(p.data(), observations[i]);
  return d;
}

}  // namespace

const Parameters& parameter_scales() {
  static const Parameters scales = make_scales();
  return scales;
}

Status CalibrationOptions::validate() const {
  auto refuse = [](std::string message) {
    return Status(make_error(ErrorCode::invalid_argument, std::move(message)));
  };
  if (max_restarts < 1)
    return refuse(fmt::format("max_restarts is {}: it must be at least 1", max_restarts));
  if (!(randomisation > 0 && randomisation <= 1))
    return refuse(fmt::format("randomisation is {}: it must be in (0, 1]", randomisation));
  if (max_iterations < 1)
    return refuse(fmt::format("max_iterations is {}: it must be at least 1", max_iterations));
  if (!(line_tolerance > 0 && line_tolerance < 1))
    return refuse(fmt::format("line_tolerance is {}: it must be in (0, 1)", line_tolerance));
  return {};
}

Result<Summary> solve(ConeCalibrationProblem& problem, const CalibrationOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  if (Status s = options.validate(); !s) return std::move(s).error();
  if (Status s = validate(problem); !s) return std::move(s).error();
  if (std::any_of(problem.prior_sigma.begin(), problem.prior_sigma.end(),
                  [](double sigma) { return sigma != 0; }))
    problem.warnings.emplace_back(
        "calibration-powell: priors (prior_sigma) are not part of the paper's algorithm and were "
        "ignored; calibration-lm uses them");

  const std::size_t n = problem.observations.size();
  std::mt19937_64 rng(problem.seed);
  std::vector<Rejection> rejected(n, Rejection::none);
  Summary summary;
  summary.initial_cost = mean_deviation_mm(search_start(problem), problem.observations);

  Search search = multi_start(problem, rejected, search_start(problem), options, rng);
  int runs = search.runs, iterations = search.iterations, evaluations = search.evaluations;
  std::size_t outliers = 0;
  if (search.converged && problem.outlier_sigmas > 0) {
    outliers = mark_outliers(deviations(search.best, problem.observations), problem.outlier_sigmas,
                             kMinOutlierMm, rejected);
    if (outliers > 0) {
      search = multi_start(problem, rejected, search.best, options, rng);
      runs += search.runs;
      iterations += search.iterations;
      evaluations += search.evaluations;
    }
  }

  problem.solution = search.best;
  problem.rejected = rejected;
  problem.dev_mm = mean_deviation_mm(search.best, problem.observations, rejected);
  problem.residuals_mm = deviations(search.best, problem.observations);
  problem.covariance.clear();
  problem.singular_values.clear();
  problem.weakest_direction.clear();
  problem.evaluations = evaluations;

  summary.iterations = iterations;
  summary.final_cost = problem.dev_mm;
  const std::string rejected_note =
      outliers > 0 ? fmt::format(
                         ", {} of {} observations rejected as outliers (beyond {} robust "
                         "sigmas and {} mm)",
                         outliers, n, problem.outlier_sigmas, kMinOutlierMm)
                   : std::string();
  if (search.converged) {
    summary.termination = Termination::converged;
    summary.message = fmt::format(
        "converged after {} Powell runs: DEV {:.4f} mm, the last run changed the best by {:.4f} % "
        "(tolerance {} %, threshold {} mm){}",
        runs, problem.dev_mm, 100 * search.last_change, 100 * problem.dev_tolerance,
        problem.dev_threshold_mm, rejected_note);
  } else {
    summary.termination = Termination::no_convergence;
    summary.message = fmt::format(
        "no convergence after {} Powell run{}: best DEV {:.4f} mm (threshold {} mm), the last run "
        "changed it by {:.4f} % (tolerance {} %){}: {}",
        runs, runs == 1 ? "" : "s", problem.dev_mm, problem.dev_threshold_mm,
        100 * search.last_change, 100 * problem.dev_tolerance, rejected_note, kServiceWarning);
  }
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace seamtrack::powell
