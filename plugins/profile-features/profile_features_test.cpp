// The profile-feature core on made-up profiles with known geometry.
#include "profile_features.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace seamtrack::profile_features {
namespace {

constexpr double kRadians = std::numbers::pi / 180.0;

// Points every `spacing` mm along y from y0 to y1 on z = z0 + slope (y - y0), with noise.
void add_line(std::vector<Point>& out, double y0, double y1, double z0, double slope,
              double spacing, double noise, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise);
  for (double y = y0; y <= y1 + 1e-9; y += spacing)
    out.emplace_back(y, z0 + slope * (y - y0) + (noise > 0 ? n(rng) : 0.0));
}

TEST(ProfileFeatures, FitLineIsExactOnALineAndGivesItsAngle) {
  std::vector<Point> points;
  for (int k = 0; k < 20; ++k)
    points.emplace_back(k * 0.5, 3.0 + std::tan(20 * kRadians) * k * 0.5);
  const auto fit = fit_line(points);
  ASSERT_TRUE(fit.has_value());
  EXPECT_NEAR(fit->line.angle_deg(), 20.0, 1e-9);
  EXPECT_LT(fit->rms, 1e-12);
  EXPECT_NEAR(fit->line.distance({0.0, 3.0}), 0.0, 1e-12);
  // One millimetre above the line (smaller z), at right angles to it.
  const Point off = Point(5.0, 3.0 + std::tan(20 * kRadians) * 5.0) +
                    Point(std::sin(20 * kRadians), -std::cos(20 * kRadians));
  EXPECT_NEAR(fit->line.signed_distance(off), -1.0, 1e-12);
  EXPECT_FALSE(fit_line(std::vector<Point>{{1, 1}}).has_value());
  EXPECT_FALSE(fit_line(std::vector<Point>{{1, 1}, {1, 1}}).has_value());
}

TEST(ProfileFeatures, LinesCrossWhereBothEquationsHold) {
  const Line a{{0, 0}, Point(1, 1).normalized()};
  const Line b{{4, 0}, Point(1, -1).normalized()};
  const auto at = intersect(a, b);
  ASSERT_TRUE(at.has_value());
  EXPECT_NEAR(at->x(), 2.0, 1e-12);
  EXPECT_NEAR(at->y(), 2.0, 1e-12);
  EXPECT_NEAR(angle_between_deg(a, b), 90.0, 1e-9);
  EXPECT_FALSE(intersect(a, Line{{0, 1}, Point(1, 1).normalized()}).has_value());  // parallel
}

// A V-groove's two flanks at 30° each, with 0.02 mm of noise: two segments, one corner at the root.
TEST(ProfileFeatures, AVIsTwoSegmentsMeetingAtItsRoot) {
  std::mt19937 rng(3);
  std::vector<Point> points;
  const double slope = std::tan(30 * kRadians);
  add_line(points, -10, 0, 0, slope, 0.06, 0.02, rng);  // down into the groove (z grows)
  add_line(points, 0.06, 10, 10 * slope - 0.06 * slope, -slope, 0.06, 0.02, rng);
  const std::vector<Segment> segments = segment_lines(points, {});
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_NEAR(segments[0].line.angle_deg(), 30.0, 0.3);
  EXPECT_NEAR(segments[1].line.angle_deg(), -30.0, 0.3);
  const std::vector<Corner> corners = find_corners(segments, 10.0, 1.0);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_NEAR(corners[0].point.x(), 0.0, 0.03);
  EXPECT_NEAR(corners[0].point.y(), 10 * slope, 0.03);
  EXPECT_NEAR(corners[0].angle_deg, 60.0, 0.5);
  EXPECT_TRUE(find_steps(segments, 0.5, 10.0, 4.0).empty());
}

// Two parallel surfaces 2 mm apart with 0.8 mm of missing data between them: one step of 2 mm.
TEST(ProfileFeatures, ParallelSurfacesAtTwoDepthsAreAStep) {
  std::mt19937 rng(4);
  std::vector<Point> points;
  add_line(points, -20, 0, 99, 0.05, 0.06, 0.02, rng);  // z = 100 + 0.05 y
  add_line(points, 0.8, 20, 102 + 0.05 * 0.8, 0.05, 0.06, 0.02, rng);
  const std::vector<Segment> segments = segment_lines(points, {});
  ASSERT_EQ(segments.size(), 2u);
  const std::vector<Step> steps = find_steps(segments, 0.5, 10.0, 4.0);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_NEAR(steps[0].height_mm, 2.0, 0.02);
  EXPECT_LT(steps[0].angle_deg, 0.5);
  // Too far apart along y for one step.
  EXPECT_TRUE(find_steps(segments, 0.5, 10.0, 0.5).empty());
  // Too low.
  EXPECT_TRUE(find_steps(segments, 2.5, 10.0, 4.0).empty());
}

TEST(ProfileFeatures, SpatterIsRemovedAndARealStepKept) {
  std::mt19937 rng(5);
  std::vector<Point> points;
  add_line(points, -10, 0, 50, 0, 0.1, 0.01, rng);
  add_line(points, 0.1, 10, 52, 0, 0.1, 0.01, rng);
  // Spatter: a single point 1.5 mm up at index 20, three points 3 mm down at 60..62.
  points[20].y() -= 1.5;
  for (int k = 60; k < 63; ++k) points[k].y() += 3.0;
  const std::vector<std::size_t> kept = remove_spikes(points, 0.35, 4);
  EXPECT_EQ(kept.size(), points.size() - 4);
  for (std::size_t k : kept) EXPECT_TRUE(k != 20 && (k < 60 || k > 62)) << k;
  // The step at index 101 stays: the profile never comes back.
  std::vector<Point> clean;
  for (std::size_t k : kept) clean.push_back(points[k]);
  const std::vector<Segment> segments = segment_lines(clean, {});
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_NEAR(find_steps(segments, 0.5, 10.0, 4.0).at(0).height_mm, 2.0, 0.02);
}

TEST(ProfileFeatures, NoiseWithoutStructureGivesNoSegments) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> z(90, 110);
  std::vector<Point> points;
  for (int k = 0; k < 500; ++k) points.emplace_back(-15 + k * 0.06, z(rng));
  EXPECT_TRUE(segment_lines(points, {}).empty());
}

TEST(ProfileFeatures, MedianSpacingIsTheTypicalNeighbourDistance) {
  std::vector<Point> points;
  for (int k = 0; k < 11; ++k) points.emplace_back(k * 0.06, 0);
  points.emplace_back(5.0, 0);  // one gap does not move the median
  EXPECT_NEAR(median_spacing(points), 0.06, 1e-12);
  EXPECT_EQ(median_spacing(std::vector<Point>{{0, 0}}), 0.0);
}

}  // namespace
}  // namespace seamtrack::profile_features
