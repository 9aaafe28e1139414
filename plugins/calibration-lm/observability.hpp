// What the data determine at the solution: the covariance of the parameters, their strong
// correlations, the singular values of the column-scaled Jacobian with its weakest direction, and
// whether the poses rotate about two axes (without that, hand-eye and user frame trade places).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "least_squares.hpp"
#include "seamtrack/problems/cone_calibration.hpp"

namespace seamtrack::lm {

struct ObservabilityLimits {
  double max_correlation = 0.9;      // |rho| above it between two free parameters: a warning
  double min_singular_value = 1e-6;  // normalised singular value below it: a warning
  int threads = 1;
};

struct Observability {
  // Row-major 24 x 24 in parameter units, zero rows and columns for fixed parameters; empty when
  // the Jacobian could not be evaluated or is zero or not finite.
  std::vector<double> covariance;
  std::vector<double> singular_values;                            // largest first, the largest 1
  std::vector<std::pair<std::string, double>> weakest_direction;  // |weight| > 0.2, largest first
  std::vector<std::string> warnings;
};

// At the current block of `solved` (priors included: they are residuals too), from one evaluation
// of its Jacobian on `limits.threads` threads. The covariance is (J^T J)^-1 (a pseudo-inverse from
// the SVD of J, as Ceres' DENSE_SVD covariance) times `residual_variance_mm2`, the sum of squared
// deviations over the degrees of freedom.
Observability analyse(LeastSquares& solved, double residual_variance_mm2,
                      const ObservabilityLimits& limits);

// The rotation axes (base frame) of the flange orientations of the rows in use relative to the
// first one's, for those rotated by more than 2 degrees; one per direction (within 1 degree).
std::vector<Eigen::Vector3d> relative_rotation_axes(
    const std::vector<ReferenceObservation>& observations, const std::vector<Rejection>& rejected);

// A warning unless the rotation axes include two directions more than 20 degrees apart.
std::optional<std::string> pose_diversity_warning(
    const std::vector<ReferenceObservation>& observations, const std::vector<Rejection>& rejected);

}  // namespace seamtrack::lm
