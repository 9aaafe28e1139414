// The outlier rule: a row whose deviation along any axis lies far outside the others' scatter on
// that axis (dirt, a burr, a misdetected cone) is left out and the problem solved again.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/problems/cone_calibration.hpp"

namespace seamtrack::lm {

// The robust standard deviation of each axis: 1.4826 times the median absolute deviation from
// the median (the standard deviation for Gaussian scatter, unmoved by a few wild rows).
struct AxisScatter {
  Eigen::Vector3d median = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
};

// Over the rows with rejected[i] == none; zeros when there are none.
AxisScatter robust_scatter(const std::vector<Eigen::Vector3d>& residuals,
                           const std::vector<Rejection>& rejected);

// Marks as Rejection::outlier each row in use whose residual along some axis is more than
// `sigmas` robust standard deviations and more than `min_mm` (so that near-perfect data keeps
// all its rows) from that axis' median. Returns how many rows it marked.
std::size_t mark_outliers(const std::vector<Eigen::Vector3d>& residuals, double sigmas,
                          double min_mm, std::vector<Rejection>& rejected);

}  // namespace seamtrack::lm
