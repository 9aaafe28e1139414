// The paper's calibration algorithm (section "System calibration"): DEV (eq. 12) minimised over the
// free parameters by Powell's method with bracketing and Brent line minimisations, repeated from
// starts randomised about the best solution so far until the best DEV stops changing and is below
// the threshold; then the outlier rule, and once more without the outliers. Apart from the plugin
// boundary so that the tests need no plugin loading.
#pragma once

#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/model.hpp"
#include "seamtrack/optimiser.hpp"
#include "seamtrack/problems/cone_calibration.hpp"

namespace seamtrack::powell {

// The paper's service warning, in every no_convergence message.
inline constexpr std::string_view kServiceWarning = kCalibrationServiceWarning;

struct CalibrationOptions {
  int max_restarts = 20;         // Powell runs, the first one included
  double randomisation = 0.10;   // restart interval: +-this fraction of each free parameter's value
  int max_iterations = 200;      // Powell iterations (sweeps over the direction set) per run
  double line_tolerance = 1e-4;  // relative tolerance of Brent's method along a direction

  // Each message names the field, its value and the rule it breaks.
  [[nodiscard]] Status validate() const;
};

// The step of each parameter that the optimiser treats as 1, so that all have comparable effect
// (about 0.1 mm on the plate, or a pixel in the image); see README.md.
const model::Parameters& parameter_scales();

// (The problem itself is checked by seamtrack::validate, cone_calibration.hpp.)

// Solves in place: writes solution, dev_mm, residuals_mm, rejected, evaluations and warnings, and
// clears the covariance and singular-value outputs (this optimiser does not compute them).
Result<Summary> solve(ConeCalibrationProblem& problem, const CalibrationOptions& options);

}  // namespace seamtrack::powell
