// calibration-lm: the cone-plate calibration by Levenberg-Marquardt (Ceres) with a robust loss,
// optional priors, the paper's convergence rule and outlier rule, and the observability of the
// result (covariance, correlations, weak directions, pose diversity). The algorithm is in
// lm_calibration.hpp.
#include "lm_calibration.hpp"
#include "seamtrack/problems/cone_calibration.hpp"
#include "seamtrack/sdk.hpp"

namespace {

using namespace seamtrack;

constexpr lm::CalibrationOptions kDefaults{};

constexpr ParamSpec kParams[] = {
    param::string("loss", "huber", "huber|cauchy|none",
                  "robust loss on each observation's 3D deviation"),
    param::number("loss_scale_mm", "mm", kDefaults.loss_scale_mm, {1e-6, 100},
                  "deviation where the loss turns from quadratic to robust"),
    param::integer("threads", "", kDefaults.threads, {1, 256},
                   "Ceres threads (Jacobian evaluation, covariance)"),
    param::number("max_correlation", "", kDefaults.max_correlation, {1e-6, 1},
                  "warn about a correlation between two free parameters above this (absolute)"),
    param::number("min_singular_value", "", kDefaults.min_singular_value, {0, 0.999999},
                  "warn when the smallest singular value of the column-scaled Jacobian, relative "
                  "to the largest, is below this"),
};

class CalibrationLm final : public Optimiser {
 public:
  Status on_configure(const ParamSet& params) override {
    auto loss = params.get_string("loss");
    auto scale = params.get_number("loss_scale_mm");
    auto threads = params.get_integer("threads");
    auto correlation = params.get_number("max_correlation");
    auto singular = params.get_number("min_singular_value");
    if (Status s = first_error(loss, scale, threads, correlation, singular); !s) return s;
    const std::optional<lm::Loss> kind = lm::loss_from_string(*loss);
    if (!kind)
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("loss is `{}`: it must be huber, cauchy or none", *loss));
    lm::CalibrationOptions options;
    options.loss = *kind;
    options.loss_scale_mm = *scale;
    options.threads = static_cast<int>(*threads);
    options.max_correlation = *correlation;
    options.min_singular_value = *singular;
    if (Status s = options.validate(); !s) return s;
    options_ = options;
    return {};
  }
  [[nodiscard]] bool accepts(std::string_view type) const override {
    return type == ConeCalibrationProblem::kType;
  }
  Result<Summary> optimise(Problem& problem) override {
    if (!accepts(problem.type()))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("cannot solve a `{}` problem, only `{}`", problem.type(),
                                    ConeCalibrationProblem::kType));
    auto& calibration = static_cast<ConeCalibrationProblem&>(problem);
    log().info("{} observations, {} loss at {} mm, {} threads", calibration.observations.size(),
               lm::to_string(options_.loss), options_.loss_scale_mm, options_.threads);
    const std::size_t earlier = calibration.warnings.size();
    Result<Summary> summary = lm::solve(calibration, options_);
    if (!summary) return summary;
    log().info("{}", summary->brief_report());
    for (std::size_t i = earlier; i < calibration.warnings.size(); ++i)
      log().warn("{}", calibration.warnings[i]);
    return summary;
  }

 private:
  lm::CalibrationOptions options_;
};

}  // namespace

SEAMTRACK_PLUGIN(CalibrationLm, "calibration-lm", "0.1.0", "seamtrack",
                 "cone-plate calibration by Levenberg-Marquardt (Ceres) with a robust loss, "
                 "priors, outlier rejection and observability checks for calibration.cone-plate.v1",
                 kParams)
