// The outlier rule (the same as calibration-lm's): per axis of the plate frame, the robust standard
// deviation of the residuals (1.4826 times their median absolute deviation from the median, which
// equals sigma for a normal distribution) over the observations in use; an observation with any
// axis more than `sigmas` of those AND more than `min_mm` from that axis's median is an outlier
// (dirt, a burr, a misdetection). The floor keeps near-perfect data, whose tiny scatter would make
// any row an outlier, whole.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/problems/cone_calibration.hpp"

namespace seamtrack::powell {

// calibration-lm's floor: never an outlier closer than this to the median.
inline constexpr double kMinOutlierMm = 0.02;

struct RobustSpread {
  Eigen::Vector3d median = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();  // 1.4826 MAD
};

// Over the residuals whose `rejected` entry is none (all when `rejected` is empty).
RobustSpread robust_spread(const std::vector<Eigen::Vector3d>& residuals,
                           const std::vector<Rejection>& rejected);

// Marks the observations in use that break the rule as Rejection::outlier in `rejected` (sized to
// the residuals if it is not); returns how many it marked.
std::size_t mark_outliers(const std::vector<Eigen::Vector3d>& residuals, double sigmas,
                          double min_mm, std::vector<Rejection>& rejected);

}  // namespace seamtrack::powell
