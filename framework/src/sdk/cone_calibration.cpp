#include "seamtrack/problems/cone_calibration.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace seamtrack {
namespace {

Status refuse(std::string message) {
  return make_error(ErrorCode::invalid_argument, std::move(message));
}

bool finite(const ReferenceObservation& o) {
  return std::isfinite(o.u_px) && std::isfinite(o.v_px) && o.reference_mm.allFinite() &&
         o.flange_in_base.matrix().allFinite();
}

// The median of the values (reordered); the upper one of the middle two for an even count.
double median_of(std::vector<double>& values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

Status validate(const ConeCalibrationProblem& problem) {
  if (problem.observations.empty())
    return refuse("the problem has no observations: detect the plate's cones first");
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    const ReferenceObservation& o = problem.observations[i];
    if (!finite(o))
      return refuse(fmt::format(
          "observation {} (scan {}, cone {},{}) has a value that is not finite: u {}, v {}, "
          "reference [{}, {}, {}], or its flange pose",
          i, o.scan, o.hole_i, o.hole_j, o.u_px, o.v_px, o.reference_mm.x(), o.reference_mm.y(),
          o.reference_mm.z()));
  }
  for (std::size_t i = 0; i < model::kParamCount; ++i) {
    if (!std::isfinite(problem.start[i]))
      return refuse(fmt::format("start.{} is {}: it must be finite", model::kParamNames[i],
                                problem.start[i]));
    if (problem.initial && !std::isfinite((*problem.initial)[i]))
      return refuse(fmt::format("initial.{} is {}: it must be finite", model::kParamNames[i],
                                (*problem.initial)[i]));
    if (!(problem.prior_sigma[i] >= 0 && std::isfinite(problem.prior_sigma[i])))
      return refuse(fmt::format("prior_sigma.{} is {}: it must be 0 (no prior) or positive",
                                model::kParamNames[i], problem.prior_sigma[i]));
  }
  if (std::all_of(problem.fixed.begin(), problem.fixed.end(), [](bool f) { return f; }))
    return refuse("every parameter is fixed: nothing to estimate");
  if (!(problem.dev_threshold_mm > 0 && std::isfinite(problem.dev_threshold_mm)))
    return refuse(
        fmt::format("dev_threshold_mm is {}: it must be positive", problem.dev_threshold_mm));
  if (!(problem.dev_tolerance > 0 && problem.dev_tolerance < 1))
    return refuse(fmt::format("dev_tolerance is {}: it must be in (0, 1)", problem.dev_tolerance));
  if (problem.max_iterations < 1)
    return refuse(
        fmt::format("max_iterations is {}: it must be at least 1", problem.max_iterations));
  if (!(problem.outlier_sigmas >= 0 && std::isfinite(problem.outlier_sigmas)))
    return refuse(fmt::format("outlier_sigmas is {}: it must be 0 (never) or positive",
                              problem.outlier_sigmas));
  const model::Triangulator start(problem.start);
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    const ReferenceObservation& o = problem.observations[i];
    if (!start.sensor_point(o.u_px, o.v_px).allFinite())
      return refuse(fmt::format(
          "with the start parameters the viewing ray of observation {} (u {}, v {}) misses the "
          "laser plane: check the start values (f_mm, l_mm, alpha_deg)",
          i, o.u_px, o.v_px));
  }
  return {};
}

AxisScatter robust_scatter(const std::vector<Eigen::Vector3d>& residuals,
                           const std::vector<Rejection>& rejected) {
  AxisScatter scatter;
  std::vector<double> values;
  values.reserve(residuals.size());
  for (int axis = 0; axis < 3; ++axis) {
    values.clear();
    for (std::size_t i = 0; i < residuals.size(); ++i)
      if (rejected.empty() || rejected[i] == Rejection::none) values.push_back(residuals[i][axis]);
    if (values.empty()) return {};
    const double median = median_of(values);
    for (double& v : values) v = std::abs(v - median);
    scatter.median[axis] = median;
    scatter.sigma[axis] = 1.4826 * median_of(values);
  }
  return scatter;
}

std::size_t mark_outliers(const std::vector<Eigen::Vector3d>& residuals, double sigmas,
                          double min_mm, std::vector<Rejection>& rejected) {
  if (rejected.size() != residuals.size()) rejected.assign(residuals.size(), Rejection::none);
  const AxisScatter scatter = robust_scatter(residuals, rejected);
  const Eigen::Vector3d limit = (sigmas * scatter.sigma).cwiseMax(min_mm);
  std::size_t marked = 0;
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    if (rejected[i] != Rejection::none) continue;
    if (((residuals[i] - scatter.median).cwiseAbs().array() > limit.array()).any()) {
      rejected[i] = Rejection::outlier;
      ++marked;
    }
  }
  return marked;
}

}  // namespace seamtrack
