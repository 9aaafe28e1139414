#include "outlier_rule.hpp"

#include <algorithm>
#include <cmath>

namespace seamtrack::lm {
namespace {

// The median of the values (reordered); the upper one of the middle two for an even count.
double median_of(std::vector<double>& values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

AxisScatter robust_scatter(const std::vector<Eigen::Vector3d>& residuals,
                           const std::vector<Rejection>& rejected) {
  AxisScatter scatter;
  std::vector<double> values;
  values.reserve(residuals.size());
  for (int axis = 0; axis < 3; ++axis) {
    values.clear();
    for (std::size_t i = 0; i < residuals.size(); ++i)
      if (rejected[i] == Rejection::none) values.push_back(residuals[i][axis]);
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

}  // namespace seamtrack::lm
