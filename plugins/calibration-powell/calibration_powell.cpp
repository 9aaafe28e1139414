// calibration-powell: the paper's calibration optimiser (multi-start Powell on DEV) for the
// cone-plate problem, the baseline the Levenberg-Marquardt optimiser is measured against. The
// algorithm is in powell_calibration.hpp.
#include "powell_calibration.hpp"
#include "seamtrack/problems/cone_calibration.hpp"
#include "seamtrack/sdk.hpp"

namespace {

using namespace seamtrack;

constexpr powell::CalibrationOptions kDefaults{};

constexpr ParamSpec kParams[] = {
    param::integer("max_restarts", "", kDefaults.max_restarts, {1, 10000},
                   "most Powell runs (the first and the randomised restarts) before giving up"),
    param::number("randomisation", "", kDefaults.randomisation, {1e-6, 1.0},
                  "restart interval: +-this fraction of each free parameter's value (at least "
                  "of its scale)"),
    param::integer("max_iterations", "", kDefaults.max_iterations, {1, 100000},
                   "Powell iterations (sweeps over the direction set) per run"),
    param::number("line_tolerance", "", kDefaults.line_tolerance, {1e-12, 0.1},
                  "relative tolerance of Brent's method along each direction"),
};

class CalibrationPowell final : public Optimiser {
 public:
  Status on_configure(const ParamSet& params) override {
    auto restarts = params.get_integer("max_restarts");
    auto randomisation = params.get_number("randomisation");
    auto iterations = params.get_integer("max_iterations");
    auto line_tolerance = params.get_number("line_tolerance");
    if (Status s = first_error(restarts, randomisation, iterations, line_tolerance); !s) return s;
    powell::CalibrationOptions options;
    options.max_restarts = static_cast<int>(*restarts);
    options.randomisation = *randomisation;
    options.max_iterations = static_cast<int>(*iterations);
    options.line_tolerance = *line_tolerance;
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
    log().info("{} observations, {} Powell runs at most", calibration.observations.size(),
               options_.max_restarts);
    Result<Summary> summary = powell::solve(calibration, options_);
    if (!summary) return summary;
    log().info("{}", summary->brief_report());
    for (const std::string& warning : calibration.warnings) log().warn("{}", warning);
    return summary;
  }

 private:
  powell::CalibrationOptions options_;
};

}  // namespace

SEAMTRACK_PLUGIN(CalibrationPowell, "calibration-powell", "0.1.0", "seamtrack",
                 "the paper's calibration: multi-start Powell minimisation of DEV for "
                 "calibration.cone-plate.v1",
                 kParams)
