// multilayer-fill: the layer plan of a multilayer weld (layer-plan.multilayer.v1): layers of equal
// area, beads per layer, where each bead aims and the travel speed per section for constant fill,
// with the sections that cannot be welded named. The rules are in layer_planner.hpp and
// docs/welding.md.
#include "layer_planner.hpp"
#include "seamtrack/problems/layer_plan.hpp"
#include "seamtrack/sdk.hpp"

namespace {

using namespace seamtrack;

constexpr multilayer::PlannerOptions kDefaults{};

constexpr ParamSpec kParams[] = {
    param::integer("max_beads_per_layer", "", kDefaults.max_beads_per_layer, {1, 50},
                   "most beads in one layer"),
    param::integer("slice_samples", "", kDefaults.slice_samples, {20, 100000},
                   "samples across the groove when a layer is cut into beads of equal area"),
};

class MultilayerFill final : public Optimiser {
 public:
  Status on_configure(const ParamSet& params) override {
    auto beads = params.get_integer("max_beads_per_layer");
    auto samples = params.get_integer("slice_samples");
    if (Status s = first_error(beads, samples); !s) return s;
    options_.max_beads_per_layer = static_cast<int>(*beads);
    options_.slice_samples = static_cast<int>(*samples);
    return {};
  }
  [[nodiscard]] bool accepts(std::string_view type) const override {
    return type == LayerPlanProblem::kType;
  }
  Result<Summary> optimise(Problem& problem) override {
    if (!accepts(problem.type()))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("cannot solve a `{}` problem, only `{}`", problem.type(),
                                    LayerPlanProblem::kType));
    auto& plan = static_cast<LayerPlanProblem&>(problem);
    Result<Summary> summary = multilayer::plan_layers(plan, options_);
    if (!summary) return summary;
    log().info("{}", summary->message);
    for (const PlanFinding& f : plan.findings) log().warn("{}", f.message);
    return summary;
  }

 private:
  multilayer::PlannerOptions options_;
};

}  // namespace

SEAMTRACK_PLUGIN(MultilayerFill, "multilayer-fill", "0.1.0", "seamtrack",
                 "multilayer weld plan for layer-plan.multilayer.v1: equal-area layers, beads per "
                 "layer, placement, travel speed per section for constant fill, infeasible "
                 "sections named",
                 kParams)
