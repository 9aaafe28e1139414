#include "lm_calibration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <ceres/solver.h>
#include <fmt/format.h>

#include "observability.hpp"

namespace seamtrack::lm {
namespace {

constexpr int kMaxSolves = 4;  // the first, and up to 3 more after new rejections
// The priors are weighed against the deviations' standard deviation, which only a solve
// measures: before the first, a typical one; never below a micrometre, which no real table
// reaches (on perfect data the priors would otherwise vanish). A solve whose estimate moves by
// more than a quarter is repeated with the new weighting.
constexpr double kFirstNoiseMm = 0.05;
constexpr double kNoiseFloorMm = 0.001;
constexpr double kReweighChange = 0.25;

Error refuse(std::string message) {
  return make_error(ErrorCode::invalid_argument, std::move(message));
}

ceres::Solver::Options solver_options(const ConeCalibrationProblem& problem,
                                      const CalibrationOptions& options) {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_QR;  // 24 parameters, a few thousand rows: dense
  o.jacobi_scaling = true;                 // Ceres' default, stated: columns scaled per step
  o.max_num_iterations = problem.max_iterations;
  // The paper stops when DEV changes by less than dev_tolerance (relative). The cost goes with
  // DEV squared, so its relative change is twice DEV's.
  o.function_tolerance = 2 * problem.dev_tolerance;
  o.num_threads = options.threads;
  o.logging_type = ceres::SILENT;
  return o;
}

std::vector<Eigen::Vector3d> deviations(const model::Parameters& p,
                                        const std::vector<ReferenceObservation>& observations) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(observations.size());
  for (const ReferenceObservation& o : observations)
    out.push_back(reference_deviation(p.data(), o));
  return out;
}

// The sum of squared deviations of the rows in use over its degrees of freedom; NaN without any.
double residual_variance(const std::vector<Eigen::Vector3d>& residuals,
                         const std::vector<Rejection>& rejected, std::size_t free) {
  double sum = 0;
  std::size_t rows = 0;
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    if (rejected[i] != Rejection::none) continue;
    sum += residuals[i].squaredNorm();
    rows += 3;
  }
  return rows > free ? sum / double(rows - free) : std::nan("");
}

// Ceres could not produce a result (as opposed to running out of iterations).
bool failed(const ceres::Solver::Summary& summary) {
  return summary.termination_type == ceres::FAILURE ||
         summary.termination_type == ceres::USER_FAILURE;
}

// The solves with the outlier rule between them.
struct Passes {
  std::unique_ptr<LeastSquares> last_problem;  // its block holds the solution
  ceres::Solver::Summary last;
  model::Parameters solution{};
  std::vector<Rejection> rejected;
  std::vector<Eigen::Vector3d> residuals;  // of every row at the solution
  double initial_cost = 0;
  int solves = 0, iterations = 0, evaluations = 0;
  std::size_t outliers = 0;
};

Passes solve_with_outlier_rule(const ConeCalibrationProblem& problem,
                               const CalibrationOptions& options) {
  Passes passes;
  passes.rejected.assign(problem.observations.size(), Rejection::none);
  passes.solution = search_start(problem);
  const Units units = jacobi_units(problem, passes.rejected, passes.solution);
  bool has_priors = false;
  for (std::size_t i = 0; i < model::kParamCount; ++i)
    has_priors = has_priors || (!problem.fixed[i] && problem.prior_sigma[i] > 0);
  Weighting weighting{
      .loss = options.loss, .loss_scale_mm = options.loss_scale_mm, .noise_mm = kFirstNoiseMm};
  const ceres::Solver::Options solver = solver_options(problem, options);
  for (;;) {
    passes.last_problem =
        std::make_unique<LeastSquares>(problem, passes.rejected, passes.solution, units, weighting);
    ceres::Solve(solver, &passes.last_problem->ceres(), &passes.last);
    if (passes.solves++ == 0) passes.initial_cost = passes.last.initial_cost;
    // Ceres counts the start as iteration 0.
    passes.iterations += static_cast<int>(passes.last.iterations.size()) - 1;
    passes.evaluations +=
        passes.last.num_residual_evaluations + passes.last.num_jacobian_evaluations;
    passes.solution = passes.last_problem->parameters();
    passes.residuals = deviations(passes.solution, problem.observations);
    if (passes.solves == kMaxSolves || failed(passes.last)) break;

    const std::size_t marked = problem.outlier_sigmas > 0
                                   ? mark_outliers(passes.residuals, problem.outlier_sigmas,
                                                   kMinOutlierMm, passes.rejected)
                                   : 0;
    passes.outliers += marked;
    const double noise = std::max(std::sqrt(residual_variance(passes.residuals, passes.rejected,
                                                              passes.last_problem->free().size())),
                                  kNoiseFloorMm);
    const bool reweigh = has_priors && std::abs(noise / weighting.noise_mm - 1) > kReweighChange;
    if (marked == 0 && !reweigh) break;
    weighting.noise_mm = noise;
  }
  return passes;
}

}  // namespace

std::string_view to_string(Loss loss) noexcept {
  switch (loss) {
    case Loss::huber:
      return "huber";
    case Loss::cauchy:
      return "cauchy";
    case Loss::none:
      return "none";
  }
  return "?";
}

std::optional<Loss> loss_from_string(std::string_view name) noexcept {
  for (Loss loss : {Loss::huber, Loss::cauchy, Loss::none})
    if (name == to_string(loss)) return loss;
  return std::nullopt;
}

Status CalibrationOptions::validate() const {
  if (!(loss_scale_mm > 0 && std::isfinite(loss_scale_mm)))
    return refuse(fmt::format("loss_scale_mm is {}: it must be positive", loss_scale_mm));
  if (threads < 1) return refuse(fmt::format("threads is {}: it must be at least 1", threads));
  if (!(max_correlation > 0 && max_correlation <= 1))
    return refuse(fmt::format("max_correlation is {}: it must be in (0, 1]", max_correlation));
  if (!(min_singular_value >= 0 && min_singular_value < 1))
    return refuse(
        fmt::format("min_singular_value is {}: it must be in [0, 1)", min_singular_value));
  return {};
}

Result<Summary> solve(ConeCalibrationProblem& problem, const CalibrationOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  if (Status s = options.validate(); !s) return std::move(s).error();
  if (Status s = validate(problem); !s) return std::move(s).error();

  Passes passes = solve_with_outlier_rule(problem, options);
  problem.solution = passes.solution;
  problem.rejected = passes.rejected;
  problem.residuals_mm = passes.residuals;
  problem.dev_mm = mean_deviation_mm(passes.solution, problem.observations, passes.rejected);
  problem.evaluations = passes.evaluations;

  const auto analysis_started = std::chrono::steady_clock::now();
  problem.covariance.clear();
  problem.singular_values.clear();
  problem.weakest_direction.clear();
  if (problem.analyse) {
    const double variance =
        residual_variance(passes.residuals, passes.rejected, passes.last_problem->free().size());
    Observability observability = analyse(*passes.last_problem, variance,
                                          {.max_correlation = options.max_correlation,
                                           .min_singular_value = options.min_singular_value,
                                           .threads = options.threads});
    problem.covariance = std::move(observability.covariance);
    problem.singular_values = std::move(observability.singular_values);
    problem.weakest_direction = std::move(observability.weakest_direction);
    for (std::string& warning : observability.warnings)
      problem.warnings.push_back(std::move(warning));
  }
  if (auto warning = pose_diversity_warning(problem.observations, passes.rejected))
    problem.warnings.push_back(std::move(*warning));
  const double analysis_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - analysis_started).count();

  // The paper's rule: converged only if the solver converged and DEV is below the threshold.
  const bool solver_converged = passes.last.termination_type == ceres::CONVERGENCE;
  const bool below = problem.dev_mm < problem.dev_threshold_mm;
  // Three decimals as in the service warning; near-perfect data in exponent form.
  const std::string dev = problem.dev_mm >= 0.001 ? fmt::format("{:.3f}", problem.dev_mm)
                                                  : fmt::format("{:.1e}", problem.dev_mm);
  std::string verdict = fmt::format("DEV {} mm {} the {:.3f} mm threshold", dev,
                                    below ? "below" : "above", problem.dev_threshold_mm);
  const std::string details =
      fmt::format("{} solve{}, {} of {} observations rejected as outliers, {}; {}", passes.solves,
                  passes.solves == 1 ? "" : "s", passes.outliers, problem.observations.size(),
                  problem.analyse ? fmt::format("observability {:.2f} s", analysis_seconds)
                                  : std::string("observability not analysed"),
                  passes.last.BriefReport());
  Summary summary;
  if (solver_converged && below) {
    summary.termination = Termination::converged;
    summary.message = fmt::format("converged: {}, {}", verdict, details);
  } else {
    summary.termination = failed(passes.last) ? Termination::failure : Termination::no_convergence;
    if (!solver_converged)
      verdict +=
          fmt::format(" {} no convergence (Ceres: {})", below ? "but" : "and", passes.last.message);
    problem.warnings.push_back(fmt::format("{}: {}", verdict, kServiceWarning));
    summary.message = fmt::format("{}; {}", verdict, details);
  }
  summary.iterations = passes.iterations;
  summary.initial_cost = passes.initial_cost;
  summary.final_cost = passes.last.final_cost;
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace seamtrack::lm
