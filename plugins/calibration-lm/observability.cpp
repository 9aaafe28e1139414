#include "observability.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace seamtrack::lm {
namespace {

constexpr double kDegree = std::numbers::pi / 180;
constexpr double kMinRotation = 2 * kDegree;    // smaller: the same orientation
constexpr double kSameAxis = 1 * kDegree;       // closer: the same rotation axis
constexpr double kSeparateAxes = 20 * kDegree;  // farther: a second axis
constexpr double kDirectionWeight = 0.2;        // listed in the weakest direction above it
// A weak direction correlates every pair of its parameters: the strongest pairs are named, the
// rest counted.
constexpr std::size_t kNamedCorrelations = 10;

// "0.71 cu_px - 0.70 hand_eye_y_mm"
std::string combination(const std::vector<std::pair<std::string, double>>& terms) {
  std::string text;
  for (const auto& [name, weight] : terms) {
    if (text.empty())
      text = fmt::format("{:.2f} {}", weight, name);
    else
      text += fmt::format(" {} {:.2f} {}", weight < 0 ? '-' : '+', std::abs(weight), name);
  }
  return text;
}

void add_singular_values(const Eigen::MatrixXd& jacobian, const std::vector<std::size_t>& free,
                         const ObservabilityLimits& limits, Observability& out) {
  // Columns to unit norm, so that the singular values compare directions, not units.
  Eigen::MatrixXd scaled = jacobian;
  for (Eigen::Index c = 0; c < scaled.cols(); ++c) {
    const double norm = scaled.col(c).norm();
    if (norm > 0) scaled.col(c) /= norm;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (sigma.size() == 0 || !(sigma[0] > 0)) return;
  for (Eigen::Index k = 0; k < sigma.size(); ++k)
    out.singular_values.push_back(sigma[k] / sigma[0]);

  // A singular vector's sign is arbitrary: the largest weight is made positive.
  Eigen::VectorXd weakest = svd.matrixV().col(sigma.size() - 1);
  Eigen::Index largest = 0;
  weakest.cwiseAbs().maxCoeff(&largest);
  if (weakest[largest] < 0) weakest = -weakest;
  for (Eigen::Index k = 0; k < weakest.size(); ++k)
    if (std::abs(weakest[k]) > kDirectionWeight)
      out.weakest_direction.emplace_back(std::string(model::kParamNames[free[k]]), weakest[k]);
  std::sort(out.weakest_direction.begin(), out.weakest_direction.end(),
            [](const auto& a, const auto& b) { return std::abs(a.second) > std::abs(b.second); });

  const double smallest = out.singular_values.back();
  if (smallest < limits.min_singular_value)
    out.warnings.push_back(fmt::format(
        "weak direction: the smallest normalised singular value of the Jacobian is {:.1e} (below "
        "{:.0e}): the data hardly constrain {}; fix one of these parameters, give it a prior, or "
        "add poses",
        smallest, limits.min_singular_value, combination(out.weakest_direction)));
}

// Ceres' DENSE_SVD covariance, from the Jacobian already evaluated: (J^T J)^+ = V S^-2 V^T, with
// the directions whose singular value is below 1e-7 of the largest (in block units, where the
// columns have about unit norm) dropped instead of failing, as Ceres' null_space_rank = -1 and
// min_reciprocal_condition_number = 1e-14 (a ratio of eigenvalues of J^T J) do.
void add_covariance(const Eigen::MatrixXd& jacobian, const LeastSquares& solved,
                    double residual_variance_mm2, const ObservabilityLimits& limits,
                    Observability& out) {
  constexpr double kMinSingularRatio = 1e-7;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (sigma.size() == 0 || !(sigma[0] > 0) || !sigma.allFinite()) {
    out.warnings.emplace_back(
        "the covariance could not be computed (the Jacobian is zero or not finite)");
    return;
  }
  Eigen::VectorXd inverse_square = Eigen::VectorXd::Zero(sigma.size());
  for (Eigen::Index k = 0; k < sigma.size(); ++k)
    if (sigma[k] >= kMinSingularRatio * sigma[0]) inverse_square[k] = 1 / (sigma[k] * sigma[k]);
  const Eigen::MatrixXd in_free_units =
      svd.matrixV() * inverse_square.asDiagonal() * svd.matrixV().transpose();
  const std::vector<std::size_t>& free = solved.free();
  const Units& u = solved.units();
  out.covariance.assign(model::kParamCount * model::kParamCount, 0.0);
  for (std::size_t a = 0; a < free.size(); ++a)
    for (std::size_t b = 0; b < free.size(); ++b) {
      const std::size_t i = free[a], j = free[b];
      out.covariance[i * model::kParamCount + j] =
          residual_variance_mm2 * u[i] * u[j] *
          in_free_units(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
    }

  struct Pair {
    std::size_t i, j;
    double rho;
  };
  std::vector<Pair> strong;
  const auto at = [&](std::size_t i, std::size_t j) {
    return out.covariance[i * model::kParamCount + j];
  };
  for (std::size_t a = 0; a < free.size(); ++a) {
    for (std::size_t b = a + 1; b < free.size(); ++b) {
      const std::size_t i = free[a], j = free[b];
      if (!(at(i, i) > 0 && at(j, j) > 0)) continue;
      const double rho = at(i, j) / std::sqrt(at(i, i) * at(j, j));
      if (std::abs(rho) > limits.max_correlation) strong.push_back({i, j, rho});
    }
  }
  std::sort(strong.begin(), strong.end(),
            [](const Pair& a, const Pair& b) { return std::abs(a.rho) > std::abs(b.rho); });
  const std::size_t named = std::min(strong.size(), kNamedCorrelations);
  for (std::size_t k = 0; k < named; ++k)
    out.warnings.push_back(fmt::format(
        "strong correlation {:.2f} between {} and {}: the data cannot tell them apart; add poses "
        "with more rotation or a prior",
        strong[k].rho, model::kParamNames[strong[k].i], model::kParamNames[strong[k].j]));
  if (strong.size() > named)
    out.warnings.push_back(fmt::format(
        "{} more pairs of parameters correlate beyond {} (the covariance holds them all)",
        strong.size() - named, limits.max_correlation));
}

}  // namespace

Observability analyse(LeastSquares& solved, double residual_variance_mm2,
                      const ObservabilityLimits& limits) {
  Observability out;
  const Eigen::MatrixXd jacobian = solved.jacobian(true, limits.threads);
  if (jacobian.cols() != static_cast<Eigen::Index>(solved.free().size())) {
    out.warnings.emplace_back("the Jacobian could not be evaluated at the solution");
    return out;
  }
  add_singular_values(jacobian, solved.free(), limits, out);
  add_covariance(jacobian, solved, residual_variance_mm2, limits, out);
  return out;
}

std::vector<Eigen::Vector3d> relative_rotation_axes(
    const std::vector<ReferenceObservation>& observations, const std::vector<Rejection>& rejected) {
  std::vector<Eigen::Vector3d> axes;
  std::optional<Eigen::Matrix3d> first;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    if (!rejected.empty() && rejected[i] != Rejection::none) continue;
    const Eigen::Matrix3d r = observations[i].flange_in_base.linear();
    if (!first) {
      first = r;
      continue;
    }
    const Eigen::AngleAxisd relative(r * first->transpose());
    if (relative.angle() <= kMinRotation) continue;
    const Eigen::Vector3d axis = relative.axis();
    const bool known = std::any_of(axes.begin(), axes.end(), [&](const Eigen::Vector3d& a) {
      return std::abs(a.dot(axis)) > std::cos(kSameAxis);
    });
    if (!known) axes.push_back(axis);
  }
  return axes;
}

std::optional<std::string> pose_diversity_warning(
    const std::vector<ReferenceObservation>& observations, const std::vector<Rejection>& rejected) {
  const std::vector<Eigen::Vector3d> axes = relative_rotation_axes(observations, rejected);
  for (std::size_t a = 0; a < axes.size(); ++a)
    for (std::size_t b = a + 1; b < axes.size(); ++b)
      if (std::abs(axes[a].dot(axes[b])) < std::cos(kSeparateAxes)) return std::nullopt;
  return "the poses rotate about one axis only (or not at all): hand-eye and user frame cannot be "
         "separated; add rotations about a second axis";
}

}  // namespace seamtrack::lm
