// The V-groove detector on pipe profiles rendered by the virtual cell (image mode: rendered, then
// extracted), against the scene's exact groove, and on synthetic profiles: a partly filled
// groove, hi-lo, either profile direction, spatter, and profiles that hold no groove.
#include "v_groove_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "layer_planner.hpp"
#include "line_extraction.hpp"
#include "seamtrack/model.hpp"
#include "seamtrack/virtual/renderer.hpp"
#include "seamtrack/virtual/world.hpp"
#include "seamtrack/world/scene.hpp"
#include "seamtrack/world/v_groove_pipe.hpp"

namespace seamtrack::v_groove {
namespace {

constexpr double kRadians = std::numbers::pi / 180.0;

std::shared_ptr<const world::VGroovePipe> pipe(const std::string& groove_yaml = "") {
  auto scene = groove_yaml.empty()
                   ? world::load_scene("v-groove-pipe")
                   : world::parse_scene(
                         "seamtrack_scene: 1\nkind: v-groove-pipe\nname: test\npipe: "
                         "{outer_diameter_mm: 200, wall_mm: 10, length_mm: 100}\ngroove: " +
                             groove_yaml + "\n",
                         "test");
  EXPECT_TRUE(scene.ok()) << scene.error().what();
  auto p = std::dynamic_pointer_cast<const world::VGroovePipe>(*scene);
  EXPECT_TRUE(p);
  return p;
}

// The sensor looking at the groove at phi, square to the surface, the laser line along the
// pipe's axis, `lateral` mm along it off the groove's centre.
Pose pose_at(double phi_deg, double lateral = 0) {
  const double phi = phi_deg * kRadians;
  const Eigen::Vector3d radial(0, std::sin(phi), std::cos(phi));
  const Eigen::Vector3d along(0, std::cos(phi), -std::sin(phi));
  Pose p = Pose::Identity();
  p.linear().col(0) = along;
  p.linear().col(1) = (-radial).cross(along);  // +X of the scene
  p.linear().col(2) = -radial;
  p.translation() = 100.0 * radial + Eigen::Vector3d(lateral, 0, 0);
  return p;
}

// The exact groove at the sensor's phi, in the sensor frame of pose_at(phi, lateral): y = x −
// lateral, z = R − r.
struct Truth {
  Point top_left, top_right, bottom_left, bottom_right;
  double gap = 0, width = 0, depth = 0, area = 0, mismatch = 0;
};
Truth truth_at(const world::VGroovePipe& scene, double phi_deg, double lateral = 0) {
  const double phi = phi_deg * kRadians, R = scene.outer_radius_mm();
  const double gap = scene.gap_at(phi), bw = scene.bevel_width_mm(), m = scene.mismatch_mm();
  const double ri = scene.inner_radius_mm(), rf = scene.root_face_mm();
  auto s = [&](double x, double r) { return Point(x - lateral, R - r); };
  Truth t;
  t.gap = gap;
  t.top_left = s(-gap / 2 - bw, R);
  t.top_right = s(gap / 2 + bw, R + m);
  t.bottom_left = s(-gap / 2, ri + rf);
  t.bottom_right = s(gap / 2, ri + rf + m);
  t.width = (t.top_right - t.top_left).norm();
  t.mismatch = m;
  // Area between the chord and the groove's polyline (shoelace), depth to the backing ring.
  const std::vector<Point> poly = {t.top_left,     t.bottom_left,  s(-gap / 2, ri),
                                   s(gap / 2, ri), t.bottom_right, t.top_right};
  double area = 0;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Point& a = poly[k];
    const Point& b = poly[(k + 1) % poly.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  t.area = std::abs(area) / 2;
  t.depth = R - ri;
  return t;
}

class RenderedPipe {
 public:
  explicit RenderedPipe(std::shared_ptr<const world::VGroovePipe> scene,
                        virtual_cell::NoiseModel noise = virtual_cell::NoiseModel::paper())
      : scene_(std::move(scene)),
        truth_(virtual_cell::virtual_head_datasheet()),
        renderer_(scene_, truth_, camera_, noise, 5) {}

  std::vector<Point> profile(const Pose& pose) {
    renderer_.trace(pose, columns_);
    renderer_.render(columns_, frame_++, image_);
    std::vector<Point> points;
    for (const ProfilePoint& p :
         extractor_.extract({image_.data(), camera_.width, camera_.height, camera_.width})) {
      const Eigen::Vector3d s = model::sensor_point(truth_.data(), p.u, p.v);
      points.emplace_back(s.y(), s.z());
    }
    return points;
  }
  const world::VGroovePipe& scene() const { return *scene_; }

 private:
  std::shared_ptr<const world::VGroovePipe> scene_;
  model::Parameters truth_;
  virtual_cell::CameraSettings camera_;
  virtual_cell::LaserRenderer renderer_;
  sensors::LineExtractor extractor_;
  std::vector<virtual_cell::StripeColumn> columns_;
  std::vector<std::uint8_t> image_;
  std::uint64_t frame_ = 0;
};

Options joint_options() {
  Options o;
  o.expected_bevel_deg = 30;  // the scene's 60° included angle
  return o;
}

// All round the pipe (the gap 1.5–2.5 mm), with the sensor off the groove's centre by up to
// ±2 mm: every measure against the scene's exact groove.
TEST(VGrooveDetector, MeasuresRenderedGroovesAllRoundThePipe) {
  RenderedPipe cell(pipe());
  double worst_gap = 0, worst_width = 0, worst_depth = 0, worst_area = 0, worst_bevel = 0,
         worst_corner = 0;
  for (int section = 0; section < 16; ++section) {
    const double phi = 22.5 * section, lateral = -2.0 + 0.25 * section;
    const Truth t = truth_at(cell.scene(), phi, lateral);
    const Result r = detect_groove(cell.profile(pose_at(phi, lateral)), joint_options());
    ASSERT_TRUE(r.groove) << phi << ": " << r.message;
    const Groove& g = *r.groove;
    EXPECT_EQ(r.message, "v-groove") << phi;
    EXPECT_GT(g.confidence, 0.8) << phi << ": " << r.message;
    worst_gap = std::max(worst_gap, std::abs(g.root_gap_mm - t.gap));
    worst_width = std::max(worst_width, std::abs(g.width_mm - t.width));
    worst_depth = std::max(worst_depth, std::abs(g.depth_mm - t.depth));
    worst_area = std::max(worst_area, std::abs(g.area_mm2 / t.area - 1));
    worst_bevel =
        std::max({worst_bevel, std::abs(g.left_bevel_deg - 30), std::abs(g.right_bevel_deg - 30)});
    for (auto [found, exact] : {std::pair{g.top_left, t.top_left},
                                {g.top_right, t.top_right},
                                {g.bottom_left, t.bottom_left},
                                {g.bottom_right, t.bottom_right}})
      worst_corner = std::max(worst_corner, (found - exact).norm());
    EXPECT_NEAR(g.mismatch_mm, 0.0, 0.03) << phi;
    EXPECT_GT(g.coverage, 0.95) << phi;
  }
  std::printf(
      "16 sections: worst error root gap %.3f mm, width %.3f mm, depth %.3f mm, area "
      "%.2f %%, bevel %.2f deg, corner %.3f mm\n",
      worst_gap, worst_width, worst_depth, 100 * worst_area, worst_bevel, worst_corner);
  EXPECT_LT(worst_gap, 0.1);
  EXPECT_LT(worst_width, 0.1);
  EXPECT_LT(worst_depth, 0.1);
  EXPECT_LT(worst_area, 0.01);
  EXPECT_LT(worst_bevel, 0.5);
  EXPECT_LT(worst_corner, 0.12);  // a bottom corner is known to a column: 0.18 mm along the flank
}

// What the planner gets: the remaining profile across the groove, from corner to corner.
TEST(VGrooveDetector, TheRemainingProfileRunsFromCornerToCornerBelowTheChord) {
  RenderedPipe cell(pipe());
  const Result r = detect_groove(cell.profile(pose_at(90)), joint_options());
  ASSERT_TRUE(r.groove) << r.message;
  const std::vector<Point>& q = r.groove->profile;
  ASSERT_GT(q.size(), 100u);
  EXPECT_NEAR(q.front().x(), -r.groove->width_mm / 2, 1e-9);
  EXPECT_NEAR(q.back().x(), r.groove->width_mm / 2, 1e-9);
  EXPECT_EQ(q.front().y(), 0);
  EXPECT_EQ(q.back().y(), 0);
  for (std::size_t k = 1; k < q.size(); ++k) EXPECT_GT(q[k].x(), q[k - 1].x());
  EXPECT_NEAR(multilayer::band_area(q, 0, 20), r.groove->area_mm2, 0.005 * r.groove->area_mm2);
}

// The measured grooves of 16 sections, planned, against the plan of the exact grooves: the layers'
// areas, so the travel speeds, within 1.5 % in every section (the fill error the measurement alone
// would cause, against the 3 % target).
TEST(VGrooveDetector, TheMeasuredGroovesPlanLikeTheExactOnes) {
  RenderedPipe cell(pipe());
  LayerPlanProblem measured, exact;
  const double length = 2 * std::numbers::pi * 100 / 16;
  for (int section = 0; section < 16; ++section) {
    const double phi = 22.5 * section;
    const Result r = detect_groove(cell.profile(pose_at(phi)), joint_options());
    ASSERT_TRUE(r.groove) << phi << ": " << r.message;
    GrooveSection m{phi, length, {}};
    for (const Point& p : r.groove->profile) m.profile.emplace_back(p.x(), p.y());
    measured.sections.push_back(m);
    const Truth t = truth_at(cell.scene(), phi);
    const double half = t.width / 2;
    GrooveSection e{phi, length, {}};
    const double x0 = t.top_left.x() + half;  // the chord's middle
    for (const Point& p : {t.top_left, t.bottom_left, Point(-t.gap / 2, t.depth),
                           Point(t.gap / 2, t.depth), t.bottom_right, t.top_right})
      e.profile.emplace_back(p.x() - x0, p.y());
    exact.sections.push_back(e);
  }
  ASSERT_TRUE(multilayer::plan_layers(measured).ok());
  ASSERT_TRUE(multilayer::plan_layers(exact).ok());
  ASSERT_EQ(measured.plan.size(), exact.plan.size());
  double worst = 0;
  std::printf("plan from measured grooves, worst layer area error per layer:");
  for (std::size_t k = 0; k < exact.plan.size(); ++k) {
    EXPECT_EQ(measured.plan[k].beads.size(), exact.plan[k].beads.size()) << k;
    double layer = 0;
    for (std::size_t s = 0; s < 16; ++s) {
      const double e = exact.plan[k].area_mm2[s], m = measured.plan[k].area_mm2[s];
      layer = std::max(layer, std::abs(m / e - 1));
    }
    std::printf(" %.2f %%", 100 * layer);
    worst = std::max(worst, layer);
  }
  std::printf("\n");
  EXPECT_LT(worst, 0.015);  // against the 3 % fill target
}

// The gap's variation around the pipe is what the fill adapts to: the measured gaps follow it.
TEST(VGrooveDetector, TheRootGapFollowsTheGapAroundThePipe) {
  RenderedPipe cell(
      pipe("{included_angle_deg: 60, root_face_mm: 1, gap_mm: 2, harmonics: [{k: "
           "1, amplitude_mm: 1.0, phase_deg: 90}]}"));
  for (double phi : {0.0, 90.0, 180.0, 270.0}) {
    const Result r = detect_groove(cell.profile(pose_at(phi)), joint_options());
    ASSERT_TRUE(r.groove) << phi << ": " << r.message;
    EXPECT_NEAR(r.groove->root_gap_mm, cell.scene().gap_at(phi * kRadians), 0.1) << phi;
  }
}

// Hi-lo: the adapter (on +y here) stands 1 mm proud of the pipe.
TEST(VGrooveDetector, MismatchIsTheRightSurfaceAboveTheLeft) {
  RenderedPipe cell(
      pipe("{included_angle_deg: 60, root_face_mm: 1, gap_mm: 2, harmonics: [], "
           "mismatch_mm: 1.0}"));
  const Truth t = truth_at(cell.scene(), 45);
  const Result r = detect_groove(cell.profile(pose_at(45)), joint_options());
  ASSERT_TRUE(r.groove) << r.message;
  EXPECT_NEAR(r.groove->mismatch_mm, 1.0, 0.05);
  EXPECT_NEAR((r.groove->top_right - t.top_right).norm(), 0.0, 0.1);
}

// A synthetic profile along `corners` (y, z), sampled every 0.09 mm of y, with noise.
std::vector<Point> polyline(const std::vector<Point>& corners, double noise_mm, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_mm);
  std::vector<Point> points;
  for (double y = corners.front().x(); y <= corners.back().x(); y += 0.09) {
    std::size_t k = 1;
    while (k + 1 < corners.size() && corners[k].x() < y) ++k;
    const Point& a = corners[k - 1];
    const Point& b = corners[k];
    const double f = b.x() > a.x() ? (y - a.x()) / (b.x() - a.x()) : 0.0;
    points.emplace_back(y, a.y() + f * (b.y() - a.y()) + noise(rng));
  }
  return points;
}

// Three layers in: the bottom is the last layer's surface, 5 mm below the top. The flanks above
// it are what is left of the V; the "root gap" is then the width of the layer's surface.
TEST(VGrooveDetector, APartlyFilledGrooveEndsAtItsLastLayer) {
  const double tan30 = std::tan(30 * kRadians), half_top = 7.0;
  const double half_bottom = half_top - 5 * tan30;
  const std::vector<Point> corners = {{-25, 0}, {-half_top, 0},   {-half_bottom, 5},
                                      {0, 5.3}, {half_bottom, 5}, {half_top, 0},
                                      {25, 0}};
  const Result r = detect_groove(polyline(corners, 0.01, 3), joint_options());
  ASSERT_TRUE(r.groove) << r.message;
  const Groove& g = *r.groove;
  EXPECT_NEAR(g.width_mm, 2 * half_top, 0.05);
  EXPECT_NEAR(g.depth_mm, 5.3, 0.05);
  EXPECT_NEAR(g.root_gap_mm, 2 * half_bottom, 0.3);  // the layer's crown blurs the flank's end
  // Trapezoid plus the crown's shallow triangle below its edges.
  const double area = 5 * (half_top + half_bottom) + 0.3 * half_bottom;
  EXPECT_NEAR(g.area_mm2, area, 0.01 * area);
  EXPECT_NEAR(g.left_bevel_deg, 30, 0.5);
}

TEST(VGrooveDetector, EitherProfileDirectionGivesTheSameGroove) {
  const std::vector<Point> corners = {{-25, 0}, {-7, 0}, {-1, 9}, {-1, 10},
                                      {1, 10},  {1, 9},  {7, 0},  {25, 0}};
  std::vector<Point> points = polyline(corners, 0.01, 4);
  const Result forward = detect_groove(points, {});
  std::reverse(points.begin(), points.end());
  const Result backward = detect_groove(points, {});
  ASSERT_TRUE(forward.groove && backward.groove) << forward.message << " / " << backward.message;
  // The segmentation splits from either end, so a corner's point may go to the other side.
  EXPECT_NEAR((forward.groove->top_left - backward.groove->top_left).norm(), 0, 0.01);
  EXPECT_NEAR((forward.groove->bottom_right - backward.groove->bottom_right).norm(), 0, 0.01);
  EXPECT_NEAR(forward.groove->area_mm2, backward.groove->area_mm2, 1e-3 * forward.groove->area_mm2);
  EXPECT_NEAR(forward.groove->mismatch_mm, backward.groove->mismatch_mm, 0.002);
  EXPECT_LT(forward.groove->top_left.x(), forward.groove->top_right.x());
}

TEST(VGrooveDetector, SpatterDoesNotMoveTheCorners) {
  const std::vector<Point> corners = {{-25, 0}, {-7, 0}, {-1, 9}, {-1, 10},
                                      {1, 10},  {1, 9},  {7, 0},  {25, 0}};
  const std::vector<Point> clean = polyline(corners, 0.01, 5);
  std::vector<Point> dirty = clean;
  for (std::size_t k : {30u, 31u, 120u, 180u, 300u, 420u}) dirty[k].y() -= 3.0;  // above
  const Result a = detect_groove(clean, {}), b = detect_groove(dirty, {});
  ASSERT_TRUE(a.groove && b.groove) << b.message;
  EXPECT_NEAR((a.groove->top_left - b.groove->top_left).norm(), 0, 0.02);
  EXPECT_NEAR((a.groove->bottom_left - b.groove->bottom_left).norm(), 0, 0.02);
  EXPECT_NEAR(a.groove->area_mm2, b.groove->area_mm2, 0.02 * a.groove->area_mm2);
}

TEST(VGrooveDetector, NoGrooveInAFlatSheetOrALapJoint) {
  const Result flat = detect_groove(polyline({{-20, 0}, {20, 0}}, 0.01, 6), {});
  EXPECT_FALSE(flat.groove);
  EXPECT_NE(flat.message.find("no groove"), std::string::npos) << flat.message;
  const Result lap = detect_groove(polyline({{-20, 0}, {0, 0}, {0.05, 2}, {20, 2}}, 0.01, 7), {});
  EXPECT_FALSE(lap.groove) << lap.message;
  EXPECT_FALSE(detect_groove(std::vector<Point>{}, {}).groove);
}

// A flank far from the joint's bevel is doubted, by name.
TEST(VGrooveDetector, AFlankOffTheJointsBevelLowersTheConfidence) {
  const std::vector<Point> corners = {{-25, 0}, {-4, 0}, {-1, 9}, {-1, 10},
                                      {1, 10},  {1, 9},  {7, 0},  {25, 0}};  // left flank at 18.4°
  const Result r = detect_groove(polyline(corners, 0.01, 8), joint_options());
  ASSERT_TRUE(r.groove) << r.message;
  EXPECT_LT(r.groove->confidence, 0.6);
  EXPECT_NE(r.message.find("left flank"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace seamtrack::v_groove
