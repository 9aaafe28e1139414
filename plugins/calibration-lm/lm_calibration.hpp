// The cone-plate calibration by Levenberg-Marquardt (Ceres): least squares over every row's 3D
// deviation with a robust loss and optional priors, the paper's convergence rule and service
// warning, the outlier rule, and the observability of the result. Apart from the plugin boundary
// so that the tests need no plugin loading.
#pragma once

#include <optional>
#include <string_view>

#include "least_squares.hpp"
#include "seamtrack/error.hpp"
#include "seamtrack/optimiser.hpp"
#include "seamtrack/problems/cone_calibration.hpp"

namespace seamtrack::lm {

// The paper's service advice, at the end of the no-convergence warning.
inline constexpr std::string_view kServiceWarning = kCalibrationServiceWarning;

std::string_view to_string(Loss loss) noexcept;
std::optional<Loss> loss_from_string(std::string_view name) noexcept;

struct CalibrationOptions {
  Loss loss = Loss::huber;
  double loss_scale_mm = 0.1;
  int threads = 2;                   // Ceres' num_threads (Jacobian evaluation, covariance)
  double max_correlation = 0.9;      // warn about |rho| above it
  double min_singular_value = 1e-6;  // warn about a normalised singular value below it

  // Each message names the field, its value and the rule it breaks.
  [[nodiscard]] Status validate() const;
};

// (The problem itself is checked by seamtrack::validate, cone_calibration.hpp.)

// Solves in place: writes solution, dev_mm, residuals_mm, rejected, evaluations, covariance,
// singular_values and weakest_direction, and appends to warnings.
Result<Summary> solve(ConeCalibrationProblem& problem, const CalibrationOptions& options);

}  // namespace seamtrack::lm
