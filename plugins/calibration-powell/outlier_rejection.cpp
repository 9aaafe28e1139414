#include "outlier_rejection.hpp"

#include <algorithm>
#include <cmath>

namespace seamtrack::powell {

namespace {

constexpr double kMadToSigma = 1.4826;  // 1 / Phi^-1(3/4)

// The median of `values` (reordered); the upper of the two middle ones for an even count, as
// calibration-lm takes it, so that both optimisers reject the same rows.
double median(std::vector<double>& values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

RobustSpread robust_spread(const std::vector<Eigen::Vector3d>& residuals,
                           const std::vector<Rejection>& rejected) {
  RobustSpread spread;
  std::vector<double> values;
  values.reserve(residuals.size());
  for (int axis = 0; axis < 3; ++axis) {
    values.clear();
    for (std::size_t i = 0; i < residuals.size(); ++i)
      if (rejected.empty() || rejected[i] == Rejection::none) values.push_back(residuals[i][axis]);
    if (values.empty()) continue;
    spread.median[axis] = median(values);
    for (double& v : values) v = std::abs(v - spread.median[axis]);
    spread.sigma[axis] = kMadToSigma * median(values);
  }
  return spread;
}

std::size_t mark_outliers(const std::vector<Eigen::Vector3d>& residuals, double sigmas,
                          double min_mm, std::vector<Rejection>& rejected) {
  rejected.resize(residuals.size(), Rejection::none);
  const RobustSpread spread = robust_spread(residuals, rejected);
  const Eigen::Vector3d limit = (sigmas * spread.sigma).cwiseMax(min_mm);
  std::size_t marked = 0;
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    if (rejected[i] != Rejection::none) continue;
    if (((residuals[i] - spread.median).cwiseAbs().array() > limit.array()).any()) {
      rejected[i] = Rejection::outlier;
      ++marked;
    }
  }
  return marked;
}

}  // namespace seamtrack::powell
