// The multilayer fill planner: LayerPlanProblem in, the layer plan out (docs/welding.md, "The layer
// plan"). Pure functions, no state: any thread.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/error.hpp"
#include "seamtrack/problems/layer_plan.hpp"

namespace seamtrack::multilayer {

struct PlannerOptions {
  int max_beads_per_layer = 8;
  int slice_samples = 400;  // across the groove, to cut a layer into beads of equal area
};

// The part of a section's groove between two depths below the chord (0 <= from < to): the
// integral over the profile of clamp(depth(y) - from, 0, to - from). Exact for the polyline.
double band_area(const std::vector<Eigen::Vector2d>& profile, double from, double to);

// The outermost lateral positions where the groove is at least `depth` deep: its width there.
std::pair<double, double> span_at(const std::vector<Eigen::Vector2d>& profile, double depth);

// The cap's crown above the chord: a parabola `height` high over `width`, its area and its height
// at `lateral` from the middle.
double crown_area(double width, double height);
double crown_height_at(double width, double height, double lateral);

// Every input the planner relies on, the field named in the message.
Status validate(const LayerPlanProblem& problem);

// Fills the problem's outputs. The summary is `converged` when the plan can be welded, `failure`
// (with the findings counted in its message) when some section cannot.
Result<Summary> plan_layers(LayerPlanProblem& problem, const PlannerOptions& options = {});

}  // namespace seamtrack::multilayer
