#include "seamtrack/world/v_groove_pipe.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace seamtrack::world {
namespace {

constexpr double kPi = std::numbers::pi;
const double kTan30 = std::tan(kPi / 6);
const double kCos30 = std::cos(kPi / 6);

std::shared_ptr<const VGroovePipe> make(const VGroovePipe::Geometry& g = {}) {
  auto pipe = VGroovePipe::create(g, "test-pipe");
  EXPECT_TRUE(pipe.ok()) << (pipe.ok() ? "" : pipe.error().what());
  return pipe.value();
}

// A radial ray toward the axis at section phi, from radius 200.
Ray radial_at(double x, double phi) {
  const Eigen::Vector3d e_r(0, std::sin(phi), std::cos(phi));
  return Ray{Eigen::Vector3d(x, 0, 0) + 200 * e_r, -e_r};
}

void expect_vector(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected,
                   double tolerance = 1e-9) {
  EXPECT_NEAR((actual - expected).norm(), 0.0, tolerance)
      << "actual " << actual.transpose() << ", expected " << expected.transpose();
}

TEST(VGroovePipe, DefaultsAreValidAndTheGapFollowsItsHarmonic) {
  EXPECT_TRUE(VGroovePipe::Geometry{}.validate().ok());
  const auto pipe = make();
  EXPECT_DOUBLE_EQ(pipe->outer_radius_mm(), 100);
  EXPECT_DOUBLE_EQ(pipe->inner_radius_mm(), 90);
  EXPECT_NEAR(pipe->bevel_width_mm(), 9 * kTan30, 1e-12);
  EXPECT_NEAR(pipe->gap_at(0), 2.5, 1e-15);
  EXPECT_NEAR(pipe->gap_at(kPi / 2), 2.0, 1e-15);
  EXPECT_NEAR(pipe->gap_at(kPi), 1.5, 1e-15);
  EXPECT_NEAR(pipe->gap_slope_at(kPi / 2), -0.5, 1e-15);
  EXPECT_NEAR(pipe->min_gap_mm(), 1.5, 1e-9);
  EXPECT_NEAR(pipe->max_gap_mm(), 2.5, 1e-9);
  EXPECT_NEAR(VGroovePipe::phi_of({0, 100, 0}), kPi / 2, 1e-15);  // phi grows from +Z toward +Y

  VGroovePipe::Geometry g;
  g.gap_mm = 1;
  g.harmonics = {{1, 0.5, kPi / 2}, {3, 0.25, 0}};
  const auto two = make(g);
  EXPECT_NEAR(two->gap_at(kPi / 2), 1 + 0.5 + 0.25 * std::cos(1.5 * kPi), 1e-15);
  EXPECT_NEAR(two->gap_at(0), 1 + 0 + 0.25, 1e-15);
}

TEST(VGroovePipe, ProfileHasTheGroovesCorners) {
  const auto pipe = make();
  const auto profile = pipe->profile_at(0);  // gap 2.5
  const double w = 9 * kTan30;
  const std::vector<Eigen::Vector2d> expected{{-100, 100},     {-1.25 - w, 100}, {-1.25, 91},
                                              {-1.25, 90},     {1.25, 90},       {1.25, 91},
                                              {1.25 + w, 100}, {100, 100}};
  ASSERT_EQ(profile.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_NEAR((profile[i] - expected[i]).norm(), 0, 1e-12) << "point " << i;
  VGroovePipe::Geometry g;
  g.root_face_mm = 0;
  g.harmonics.clear();
  EXPECT_EQ(make(g)->profile_at(1.0).size(), 6u);  // no lands: the corners coincide
}

TEST(VGroovePipe, RadialRaysHitCylinderBevelsAndRing) {
  const auto pipe = make();
  const auto outer = pipe->intersect(radial_at(-30, 0), 0, 1e3);
  ASSERT_TRUE(outer);
  EXPECT_EQ(outer->surface, VGroovePipe::pipe_outer);
  EXPECT_NEAR(outer->t, 100, 1e-12);
  expect_vector(outer->normal, {0, 0, 1}, 1e-15);

  const auto ring = pipe->intersect(radial_at(0, 0), 0, 1e3);  // through the 2.5 mm gap
  ASSERT_TRUE(ring);
  EXPECT_EQ(ring->surface, VGroovePipe::backing_ring);
  EXPECT_NEAR(ring->t, 110, 1e-9);
  expect_vector(ring->normal, {0, 0, 1});

  // 0.5 mm beyond the root face at phi = 0: r = 91 + 0.5 / tan(30 deg).
  const auto bevel = pipe->intersect(radial_at(-1.75, 0), 0, 1e3);
  ASSERT_TRUE(bevel);
  EXPECT_EQ(bevel->surface, VGroovePipe::pipe_bevel);
  EXPECT_NEAR(bevel->t, 200 - (91 + 0.5 / kTan30), 1e-9);
  expect_vector(bevel->normal, {kCos30, 0, 0.5});
  const auto adapter = pipe->intersect(radial_at(1.75, 0), 0, 1e3);
  ASSERT_TRUE(adapter);
  EXPECT_EQ(adapter->surface, VGroovePipe::adapter_bevel);
  EXPECT_NEAR(adapter->t, bevel->t, 1e-9);
  expect_vector(adapter->normal, {-kCos30, 0, 0.5});
  const auto high = pipe->intersect(radial_at(-6, 0), 0, 1e3);
  ASSERT_TRUE(high);
  EXPECT_NEAR(high->t, 200 - (91 + 4.75 / kTan30), 1e-9);
}

TEST(VGroovePipe, TheGapNarrowsAroundTheCircumference) {
  const auto pipe = make();
  // phi = 180 deg: gap 1.5 mm; x = -1 is 0.25 mm beyond the root face.
  const auto ring = pipe->intersect(radial_at(0, kPi), 0, 1e3);
  ASSERT_TRUE(ring);
  EXPECT_EQ(ring->surface, VGroovePipe::backing_ring);
  EXPECT_NEAR(ring->t, 110, 1e-9);
  const auto bevel = pipe->intersect(radial_at(-1, kPi), 0, 1e3);
  ASSERT_TRUE(bevel);
  EXPECT_EQ(bevel->surface, VGroovePipe::pipe_bevel);
  EXPECT_NEAR(bevel->t, 200 - (91 + 0.25 / kTan30), 1e-9);
  expect_vector(bevel->normal, {kCos30, 0, -0.5});
  // phi = 90 deg: gap 2 mm, where it changes fastest (the normal tilts toward -phi a little).
  const auto side = pipe->intersect(radial_at(-1.5, kPi / 2), 0, 1e3);
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->t, 200 - (91 + 0.5 / kTan30), 1e-9);
  EXPECT_GT(side->normal.y(), 0.49);
  EXPECT_LT(std::abs(side->normal.z()), 0.01);
  // At 2.5 mm the ray passes the bevel at phi = 90 deg but not at phi = 0.
  EXPECT_EQ(pipe->intersect(radial_at(-1.2, kPi / 2), 0, 1e3)->surface, VGroovePipe::pipe_bevel);
  EXPECT_EQ(pipe->intersect(radial_at(-1.2, 0), 0, 1e3)->surface, VGroovePipe::backing_ring);
}

TEST(VGroovePipe, RayAlongTheAxisInTheGapHitsTheRootFace) {
  const auto pipe = make();
  const auto adapter = pipe->intersect(Ray{{-1, 0, 90.5}, Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(adapter);
  EXPECT_EQ(adapter->surface, VGroovePipe::adapter_root_face);
  EXPECT_NEAR(adapter->t, 2.25, 1e-9);
  expect_vector(adapter->normal, {-1, 0, 0});
  const auto own = pipe->intersect(Ray{{-1, 0, 90.5}, -Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(own);
  EXPECT_EQ(own->surface, VGroovePipe::pipe_root_face);
  EXPECT_NEAR(own->t, 0.25, 1e-9);
}

TEST(VGroovePipe, RaysFromInsideTheWall) {
  const auto pipe = make();
  const auto out = pipe->intersect(Ray{{-50, 0, 95}, Eigen::Vector3d::UnitZ()}, 0, 1e3);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->surface, VGroovePipe::pipe_outer);
  EXPECT_NEAR(out->t, 5, 1e-12);
  expect_vector(out->normal, {0, 0, -1}, 1e-15);
  // Along the wall toward the groove: out through the pipe's bevel.
  const auto bevel = pipe->intersect(Ray{{-50, 0, 95}, Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(bevel);
  EXPECT_EQ(bevel->surface, VGroovePipe::pipe_bevel);
  EXPECT_NEAR(bevel->point.x(), -1.25 - 4 * kTan30, 1e-9);
  expect_vector(bevel->normal, {-kCos30, 0, -0.5});
}

TEST(VGroovePipe, TangentRaysAndMisses) {
  const auto pipe = make();
  EXPECT_FALSE(pipe->intersect(Ray{{-30, -50, 100 + 1e-6}, Eigen::Vector3d::UnitY()}, 0, 1e3));
  const auto graze = pipe->intersect(Ray{{-30, -50, 100 - 1e-3}, Eigen::Vector3d::UnitY()}, 0, 1e3);
  ASSERT_TRUE(graze);
  EXPECT_NEAR(graze->t, 50 - std::sqrt(100 * 100 - (100 - 1e-3) * (100 - 1e-3)), 1e-9);
  // Over the groove, tangent at r = 100 + 1e-6: the bevels' tops are at 100, so nothing.
  EXPECT_FALSE(pipe->intersect(Ray{{0, -50, 100 + 1e-6}, Eigen::Vector3d::UnitY()}, 0, 1e3));
  // Beyond the far ends, and parallel to the axis outside.
  EXPECT_FALSE(pipe->intersect(radial_at(-100.5, 0), 0, 1e3));
  EXPECT_FALSE(pipe->intersect(Ray{{-200, 0, 101}, Eigen::Vector3d::UnitX()}, 0, 1e3));
}

TEST(VGroovePipe, MismatchRaisesTheAdapter) {
  VGroovePipe::Geometry g;
  g.mismatch_mm = 1;
  const auto pipe = make(g);
  EXPECT_DOUBLE_EQ(pipe->adapter_outer_radius_mm(), 101);
  const auto outer = pipe->intersect(radial_at(30, 0), 0, 1e3);
  ASSERT_TRUE(outer);
  EXPECT_EQ(outer->surface, VGroovePipe::adapter_outer);
  EXPECT_NEAR(outer->t, 99, 1e-12);
  const auto bevel = pipe->intersect(radial_at(1.26, 0), 0, 1e3);
  ASSERT_TRUE(bevel);
  EXPECT_EQ(bevel->surface, VGroovePipe::adapter_bevel);
  EXPECT_NEAR(bevel->t, 200 - (92 + 0.01 / kTan30), 1e-9);
  const auto profile = pipe->profile_at(0);
  EXPECT_NEAR((profile[5] - Eigen::Vector2d(1.25, 92)).norm(), 0, 1e-12);
  EXPECT_NEAR((profile.back() - Eigen::Vector2d(100, 101)).norm(), 0, 1e-12);
}

TEST(VGroovePipe, DistanceAboveThePipeAndInTheGroove) {
  const auto pipe = make();
  EXPECT_NEAR(pipe->distance({-50, 0, 103}), 3, 1e-12);
  EXPECT_NEAR(pipe->distance({-50, 103, 0}), 3, 1e-12);
  // On the groove's centre line at r = 95: 1.25 cos 30 + 4 sin 30 to either bevel.
  EXPECT_NEAR(pipe->distance({0, 0, 95}), 1.25 * kCos30 + 2, 1e-12);
  EXPECT_NEAR(pipe->distance({0, 0, 90.2}), 0.2, 1e-12);  // over the backing ring
  EXPECT_NEAR(pipe->distance({0, 0, -90.2}), 0.2, 1e-12);
  // On a hit point: zero.
  const auto hit = pipe->intersect(radial_at(-1.75, 0.3), 0, 1e3);
  ASSERT_TRUE(hit);
  EXPECT_LT(pipe->distance(hit->point), 1e-9);
}

// Where the gap changes with phi the surface is not one of revolution, and distance() works in the
// point's own section: compare it with the true distance, a dense search over nearby sections.
TEST(VGroovePipe, DistanceInTheSectionIsWithinAMicrometreOfTheTrueDistance) {
  const auto pipe = make();
  const double phi = kPi / 2;  // the steepest change of the gap
  const Eigen::Vector3d e_r(0, std::sin(phi), std::cos(phi));
  for (const double offset : {0.02, 0.1, 0.2}) {
    // Off the pipe's bevel along its section's normal.
    const Eigen::Vector2d on(-1 - 4 * kTan30, 95), n(kCos30, 0.5);
    const Eigen::Vector2d q = on + offset * n;
    const Eigen::Vector3d p = Eigen::Vector3d(q.x(), 0, 0) + q.y() * e_r;
    double truth = 1e9;
    for (int s = -20000; s <= 20000; ++s) {
      const double f = phi + s * 1e-7;
      const auto profile = pipe->profile_at(f);
      const Eigen::Vector3d er(0, std::sin(f), std::cos(f));
      for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
        const Eigen::Vector3d a = Eigen::Vector3d(profile[i].x(), 0, 0) + profile[i].y() * er;
        const Eigen::Vector3d b =
            Eigen::Vector3d(profile[i + 1].x(), 0, 0) + profile[i + 1].y() * er;
        const double u = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        truth = std::min(truth, (a + u * (b - a) - p).norm());
      }
    }
    EXPECT_NEAR(pipe->distance(p), offset, 1e-12);
    EXPECT_NEAR(pipe->distance(p), truth, 1e-6) << "offset " << offset;
  }
}

TEST(VGroovePipe, DefaultScanHasOnePassPerSection) {
  const auto pipe = make();
  const auto& passes = pipe->scan_passes();
  ASSERT_EQ(passes.size(), 8u);
  expect_vector(passes[0].from, {0, -15, 100}, 1e-12);
  expect_vector(passes[0].to, {0, 15, 100}, 1e-12);
  expect_vector(passes[0].up, {0, 0, 1}, 1e-15);
  expect_vector(passes[2].from, {0, 100, 15}, 1e-12);  // phi = 90 deg, travelling toward -Z
  expect_vector(passes[2].to, {0, 100, -15}, 1e-12);
  expect_vector(passes[2].up, {0, 1, 0}, 1e-15);
  EXPECT_EQ(passes[7].speed_mm_s, 30);
}

TEST(VGroovePipe, InvalidGeometryIsRefusedWithTheKey) {
  VGroovePipe::Geometry g;
  g.gap_mm = 0.3;  // 0.3 - 0.5 < 0 at phi = 180 deg
  Status s = g.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("groove.gap_mm: the gap goes down to -0.2 mm at phi = 180.0"),
            std::string::npos)
      << s.error().message;
  g = {};
  g.root_face_mm = 10;
  EXPECT_FALSE(g.validate().ok());
  g = {};
  g.length_mm = 5;  // the groove is 12.9 mm wide
  s = g.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("groove.included_angle_deg: the groove is 12.89 mm wide"),
            std::string::npos)
      << s.error().message;
  g = {};
  g.mismatch_mm = -2;
  EXPECT_FALSE(g.validate().ok());
  g = {};
  g.harmonics = {{0, 0.1, 0}};
  EXPECT_FALSE(g.validate().ok());
}

}  // namespace
}  // namespace seamtrack::world
