// The multilayer fill problem (paper: "Multilayer welding"): the groove measured at sections all
// round the circumference and the welding process, in; the layer plan (layers, beads, where each
// bead aims, the travel speed per section for constant fill), out. Posed by the weld job, solved
// by an optimiser plugin (multilayer-fill). Data only; a change is a new problem type, never an
// edit of this one. The rules are in docs/welding.md.
#pragma once

#include <cstddef>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/optimiser.hpp"

namespace seamtrack {

// The groove at one section, across the weld: what is left to fill, as its bottom's depth below
// the chord of the top corners. Points (lateral_mm, depth_mm): lateral from the groove's centre,
// increasing; depth positive downwards; the first and last points are the top corners (depth 0).
struct GrooveSection {
  double angle_deg = 0;  // where the section is centred, around the circumference
  double length_mm = 0;  // its length along the weld
  std::vector<Eigen::Vector2d> profile;
};

// The process. Bead area = deposition efficiency x wire feed x pi d^2 / 4 / travel speed; heat
// input = arc efficiency x voltage x current / travel speed.
struct WeldProcess {
  double wire_diameter_mm = 1.2;
  double wire_feed_m_min = 6.0;
  double deposition_efficiency = 0.95;
  double min_travel_mm_s = 3.0;
  double max_travel_mm_s = 12.0;
  double voltage_v = 24.0;
  double current_a = 220.0;
  double arc_efficiency = 0.8;  // thermal efficiency (EN 1011-1: 0.8 for MIG/MAG)
  double min_heat_input_kj_mm = 0.3;
  double max_heat_input_kj_mm = 2.5;
  double max_bead_width_mm = 9.0;  // a layer wider than n of these needs more than n beads
  double wall_angle_deg = 10.0;    // a wall bead's torch leans this far towards its wall
  double overlap_mm = 15.0;        // each bead runs on past its start by this
  double start_shift_deg = 45.0;   // layer i starts at i x this

  // mm^3 of weld metal per second.
  [[nodiscard]] double deposition_mm3_s() const {
    return deposition_efficiency * (wire_feed_m_min * 1000.0 / 60.0) * std::numbers::pi *
           wire_diameter_mm * wire_diameter_mm / 4;
  }
};

struct PlannedBead {
  int layer = 0;
  int slice = 0;              // across the layer, 0 at the left (smaller lateral)
  int order = 0;              // welding order within the layer, 0 first (wall beads first)
  double work_angle_deg = 0;  // across the weld; + leans towards the right wall
  double start_deg = 0;       // around the circumference
  double end_deg = 0;         // start + 360 + the overlap
  // Per section (the problem's order):
  std::vector<double> lateral_mm;  // where the bead aims: its slice's centroid
  std::vector<double> depth_mm;    // below the chord (negative above it: the cap)
  std::vector<double> area_mm2;    // its cross-section
  std::vector<double> speed_mm_s;
  std::vector<double> heat_input_kj_mm;
};

struct PlannedLayer {
  int index = 0;                   // 0 is the root layer
  double bottom_depth_mm = 0;      // the layer fills from here (below the chord; the root layer:
  double top_depth_mm = 0;         // the groove's bottom) up to here (the cap: -cap_height_mm)
  std::vector<double> area_mm2;    // per section: the layer's cross-section
  std::vector<PlannedBead> beads;  // in welding order
};

// Why the plan cannot be welded, at one section.
struct PlanFinding {
  int layer = 0;
  std::size_t section = 0;
  std::string message;  // names the section by index and angle
};

class LayerPlanProblem final : public Problem {
 public:
  static constexpr std::string_view kType = "layer-plan.multilayer.v1";
  [[nodiscard]] std::string_view type() const override { return kType; }

  // ---- inputs ----
  std::vector<GrooveSection> sections;  // all round, in angle order
  WeldProcess process;
  int layers = 5;                // to fill what is left, the cap included
  int layers_done = 0;           // already welded (re-planning): the start shift goes on from here
  double cap_height_mm = 1.0;    // the cap's crown above the chord
  double cap_overhang_mm = 1.0;  // how far the cap reaches past each top corner

  // ---- outputs ----
  std::vector<PlannedLayer> plan;
  std::vector<PlanFinding> findings;    // empty: the plan can be welded
  std::vector<double> target_area_mm2;  // per section: everything left to fill, crown included
};

}  // namespace seamtrack
