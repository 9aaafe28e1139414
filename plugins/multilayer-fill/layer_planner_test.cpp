// The layer planner on the paper's pipe groove (10 mm wall, 60° V, 1 mm root face, the gap
// varying around the circumference): equal layers, constant fill, the start shift, bead
// placement, and the refusals that name the sections.
#include "layer_planner.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

namespace seamtrack::multilayer {
namespace {

constexpr double kTan30 = 0.57735026918962573;

// The empty groove across: top corners at depth 0, the bevels down to the root faces 9 mm deep,
// the root faces down to the backing ring at 10 mm.
std::vector<Eigen::Vector2d> groove(double gap) {
  const double half = gap / 2, top = half + 9 * kTan30;
  return {{-top, 0}, {-half, 9}, {-half, 10}, {half, 10}, {half, 9}, {top, 0}};
}

double exact_area(double gap) {
  return 10 * gap + 81 * kTan30;
}

// 72 sections of 5° around a Ø200 mm pipe, the gap 2 + amplitude cos(phi).
LayerPlanProblem pipe(double amplitude, int sections = 72, double mean_gap = 2) {
  LayerPlanProblem p;
  const double length = std::numbers::pi * 200 / sections;
  for (int s = 0; s < sections; ++s) {
    const double phi = 360.0 * s / sections;
    p.sections.push_back(
        {phi, length, groove(mean_gap + amplitude * std::cos(phi * std::numbers::pi / 180))});
  }
  return p;
}

TEST(LayerPlanner, BandAreaIsExactForTheGroove) {
  const auto g = groove(2);
  EXPECT_NEAR(band_area(g, 0, 10), exact_area(2), 1e-9);
  // The root region below the bevels: the gap times the root face.
  EXPECT_NEAR(band_area(g, 9, 10), 2.0, 1e-9);
  // A band of the bevels: a trapezoid.
  const double w4 = 2 + 2 * 5 * kTan30, w6 = 2 + 2 * 3 * kTan30;  // widths at depths 4 and 6
  EXPECT_NEAR(band_area(g, 4, 6), 0.5 * (w4 + w6) * 2, 1e-9);
  const auto [l, r] = span_at(g, 4);
  EXPECT_NEAR(r - l, w4, 1e-9);
}

TEST(LayerPlanner, FiveEqualLayersFillTheGrooveAndTheCap) {
  LayerPlanProblem p = pipe(0);
  const auto summary = plan_layers(p);
  ASSERT_TRUE(summary.ok()) << summary.error().what();
  EXPECT_EQ(summary->termination, Termination::converged) << summary->message;
  for (const PlanFinding& f : p.findings) ADD_FAILURE() << f.message;
  ASSERT_EQ(p.plan.size(), 5u);
  const double crown = crown_area(2 + 18 * kTan30 + 2, 1.0);
  double total = 0;
  for (const PlannedLayer& l : p.plan) {
    total += l.area_mm2[0];
    EXPECT_NEAR(l.area_mm2[0], (exact_area(2) + crown) / 5, 1e-6) << l.index;
    for (const PlannedBead& b : l.beads)
      for (std::size_t s = 0; s < p.sections.size(); ++s)
        // Constant fill: the beads of a layer deposit exactly its area, at a speed in the limits.
        EXPECT_NEAR(b.area_mm2[s] * double(l.beads.size()), l.area_mm2[s], 1e-9);
  }
  EXPECT_NEAR(total, exact_area(2) + crown, 1e-6);
  // 1.2 mm wire at 6 m/min, efficiency 0.95: 107.4 mm³/s, so 15.3 mm² layers take one bead each
  // at 7.0 mm/s (two would be 7.6 mm², below the 9.0 mm² the fastest travel allows).
  for (const PlannedLayer& l : p.plan) {
    ASSERT_EQ(l.beads.size(), 1u) << l.index;
    EXPECT_NEAR(l.beads[0].speed_mm_s[0], p.process.deposition_mm3_s() / l.area_mm2[0], 1e-9);
    EXPECT_NEAR(l.beads[0].speed_mm_s[0], 7.03, 0.01);
  }
  EXPECT_NEAR(p.target_area_mm2[0], total, 1e-6);
  EXPECT_DOUBLE_EQ(p.plan.front().bottom_depth_mm, 10);
  EXPECT_DOUBLE_EQ(p.plan.back().top_depth_mm, -1);
  for (std::size_t k = 1; k < 5; ++k)
    EXPECT_DOUBLE_EQ(p.plan[k].bottom_depth_mm, p.plan[k - 1].top_depth_mm);
}

// The travel speed follows the gap: bead area x speed is the deposition rate everywhere, so the
// wide sections are welded slowly, and each section's layer is filled exactly.
TEST(LayerPlanner, TheTravelSpeedAdaptsToTheGapForConstantFill) {
  LayerPlanProblem p = pipe(1.0);  // gap 1 mm at 180°, 3 mm at 0°
  const auto summary = plan_layers(p);
  ASSERT_TRUE(summary.ok() && summary->usable()) << p.findings.size();
  const double deposition = p.process.deposition_mm3_s();
  const PlannedLayer& root = p.plan.front();
  const PlannedBead& bead = root.beads.front();
  for (std::size_t s = 0; s < p.sections.size(); ++s) {
    EXPECT_NEAR(bead.area_mm2[s] * bead.speed_mm_s[s], deposition, 1e-9);
    EXPECT_GE(bead.speed_mm_s[s], p.process.min_travel_mm_s);
    EXPECT_LE(bead.speed_mm_s[s], p.process.max_travel_mm_s);
  }
  // 0° (gap 3) is slower than 180° (gap 1), in every layer.
  for (const PlannedLayer& l : p.plan)
    EXPECT_LT(l.beads.front().speed_mm_s[0], l.beads.front().speed_mm_s[36]) << l.index;
  // The root layer's area differs by the gap times its height.
  const double height = root.bottom_depth_mm - root.top_depth_mm;
  EXPECT_NEAR(root.area_mm2[0] - root.area_mm2[36], 2.0 * height, 1e-6);
}

TEST(LayerPlanner, EachLayerStartsOneSectionOnAndOverlapsItsStart) {
  LayerPlanProblem p = pipe(0.5);
  ASSERT_TRUE(plan_layers(p).ok());
  const double overlap_deg = p.process.overlap_mm / (std::numbers::pi * 200) * 360;
  for (const PlannedLayer& l : p.plan)
    for (const PlannedBead& b : l.beads) {
      EXPECT_NEAR(b.start_deg, 45.0 * l.index, 1e-9);
      EXPECT_NEAR(b.end_deg - b.start_deg, 360 + overlap_deg, 1e-9);
    }
  // Re-planning after two layers: the shift goes on from the third.
  p.layers = 3;
  p.layers_done = 2;
  ASSERT_TRUE(plan_layers(p).ok());
  EXPECT_NEAR(p.plan.front().beads.front().start_deg, 90.0, 1e-9);
}

// The wide layers take two beads: side by side, equal areas, the wall beads leaning towards their
// walls, the left wall's first.
TEST(LayerPlanner, WideLayersAreSplitIntoBeadsSideBySide) {
  LayerPlanProblem p = pipe(0);
  p.process.max_bead_width_mm = 7.0;
  p.process.max_travel_mm_s = 20;  // beads down to 5.4 mm²
  ASSERT_TRUE(plan_layers(p).ok());
  const PlannedLayer& cap = p.plan.back();
  ASSERT_GE(cap.beads.size(), 2u);
  const PlannedBead& first = cap.beads[0];
  const PlannedBead& second = cap.beads[1];
  EXPECT_EQ(first.slice, 0);
  EXPECT_EQ(second.slice, int(cap.beads.size()) - 1);
  EXPECT_LT(first.lateral_mm[0], 0);
  EXPECT_GT(second.lateral_mm[0], 0);
  EXPECT_NEAR(first.lateral_mm[0], -second.lateral_mm[0], 0.1);  // a symmetric groove
  EXPECT_LT(first.work_angle_deg, 0);
  EXPECT_GT(second.work_angle_deg, 0);
  EXPECT_DOUBLE_EQ(p.plan.front().beads.size(), 1);  // the root is narrow: one bead, upright
  EXPECT_DOUBLE_EQ(p.plan.front().beads.front().work_angle_deg, 0);
  EXPECT_NEAR(p.plan.front().beads.front().lateral_mm[0], 0, 1e-6);
}

// Every finding names its section; `named` is among those that say `why`, `spared` is not.
void expect_findings(const LayerPlanProblem& p, const std::string& why, std::size_t named,
                     std::size_t spared) {
  ASSERT_FALSE(p.findings.empty());
  bool found_named = false, found_spared = false;
  for (const PlanFinding& f : p.findings) {
    EXPECT_NE(f.message.find("section " + std::to_string(f.section) + " ("), std::string::npos)
        << f.message;
    if (f.message.find(why) == std::string::npos) continue;
    found_named |= f.section == named;
    found_spared |= f.section == spared;
  }
  EXPECT_TRUE(found_named) << why << ": section " << named;
  EXPECT_FALSE(found_spared) << why << ": section " << spared;
}

// A gap from 0.5 to 7.5 mm: no bead count lets the speed limits fill both the narrow and the wide
// sections. Refused before welding, naming the narrow sections (around 180°), which even the
// fastest travel would overfill.
TEST(LayerPlanner, AGapTheSpeedLimitsCannotFillIsRefusedNamingTheSections) {
  LayerPlanProblem p = pipe(3.5, 72, 4.0);
  const auto summary = plan_layers(p);
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary->termination, Termination::failure);
  EXPECT_NE(summary->message.find("cannot be welded"), std::string::npos);
  expect_findings(p, "too little to fill", 36, 0);  // 180° named, 0° not
}

// One bead per layer and a slow wire: the wide sections (around 0°) would need a travel speed
// below the slowest.
TEST(LayerPlanner, AGapTooWideForTheSlowestSpeedIsNamed) {
  LayerPlanProblem p = pipe(3.0, 72, 4.0);
  p.process.wire_feed_m_min = 4;
  PlannerOptions one;
  one.max_beads_per_layer = 1;
  const auto summary = plan_layers(p, one);
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary->termination, Termination::failure);
  expect_findings(p, "too wide", 0, 36);  // 0° named, 180° not
}

TEST(LayerPlanner, HeatInputOutsideTheWindowIsNamed) {
  LayerPlanProblem p = pipe(0);
  p.process.max_heat_input_kj_mm = 0.5;  // the root bead's slow speed gives more
  ASSERT_TRUE(plan_layers(p).ok());
  ASSERT_FALSE(p.findings.empty());
  EXPECT_NE(p.findings.front().message.find("heat input"), std::string::npos)
      << p.findings.front().message;
}

TEST(LayerPlanner, BadInputsAreRefusedNamingTheField) {
  LayerPlanProblem p = pipe(0, 8);
  p.process.min_travel_mm_s = 20;
  auto r = plan_layers(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what().find("min_travel_mm_s"), std::string::npos) << r.error().what();
  p = pipe(0, 8);
  p.sections[3].profile = {{1, 0}, {0, 5}, {2, 0}};
  r = plan_layers(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what().find("sections[3].profile"), std::string::npos) << r.error().what();
  p = pipe(0, 8);
  p.sections.clear();
  EXPECT_FALSE(plan_layers(p).ok());
}

}  // namespace
}  // namespace seamtrack::multilayer
