#include "seamtrack/world/weld_metal.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace seamtrack::world {
namespace {

constexpr double kPi = std::numbers::pi;

std::shared_ptr<const VGroovePipe> make_pipe() {
  VGroovePipe::Geometry g;
  g.harmonics = {};  // a constant 2 mm gap: the areas have closed forms
  auto pipe = VGroovePipe::create(g, "test-pipe");
  EXPECT_TRUE(pipe.ok());
  return pipe.value();
}

Ray radial_at(double x, double phi) {
  const Eigen::Vector3d e_r(0, std::sin(phi), std::cos(phi));
  return Ray{Eigen::Vector3d(x, 0, 0) + 200 * e_r, -e_r};
}

// A flat bead (no crown) of 12 mm^2 all round: it fills the groove's bottom to the level where the
// V's area below it is 12 mm^2, exactly as the closed form says, and the ray sees its top.
TEST(WeldMetal, AFlatBeadFillsTheGrooveToItsLevel) {
  const auto pipe = make_pipe();
  WeldMetal metal(*pipe);
  EXPECT_TRUE(metal.empty());
  metal.deposit(*pipe, [](double) { return BeadAt{0, 12, 30, 0}; });
  EXPECT_FALSE(metal.empty());
  // Above the ring: 2 mm x 1 mm of root face, then the V widens by 2 tan30 per mm of height.
  const double t = std::tan(kPi / 6), rest = 12 - 2;
  const double h = (-2 + std::sqrt(4 + 4 * t * rest)) / (2 * t);  // 2h + t h^2 = rest
  const double level = 91 + h;
  for (double phi : {0.0, 1.0, 3.0, 5.5}) {
    EXPECT_NEAR(metal.area_at(*pipe, phi), 12, 0.02) << phi;
    EXPECT_NEAR(metal.top(phi, 0.3), level, 0.01) << phi;
    EXPECT_NEAR(metal.surface(*pipe, phi, 50), 100, 1e-12);  // the outer surface beside it
  }
  const WeldedPipe welded(pipe, metal);
  const auto hit = welded.intersect(radial_at(0.3, 1.0), 0, 500);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, WeldedPipe::weld_metal);
  EXPECT_NEAR(200 - hit->t, level, 0.01);
  EXPECT_NEAR(hit->normal.dot(Eigen::Vector3d(0, std::sin(1.0), std::cos(1.0))), 1, 1e-6);
  EXPECT_NEAR(welded.distance(hit->point), 0, 1e-6);
  // Beside the groove the pipe's own surface, with its own id.
  const auto outer = welded.intersect(radial_at(-20, 1.0), 0, 500);
  ASSERT_TRUE(outer);
  EXPECT_EQ(outer->surface, VGroovePipe::pipe_outer);
  EXPECT_NEAR(200 - outer->t, 100, 1e-9);
  // The bevel above the metal is still the bevel.
  const double x_bevel = -1 - (h + 2) * t;  // 2 mm above the metal, on the pipe's bevel
  const auto bevel = welded.intersect(radial_at(x_bevel, 1.0), 0, 500);
  ASSERT_TRUE(bevel);
  EXPECT_EQ(bevel->surface, VGroovePipe::pipe_bevel);
}

// A crowned bead keeps its area, and a second one stacks on the first: the areas add.
TEST(WeldMetal, BeadsStackAndTheirAreasAdd) {
  const auto pipe = make_pipe();
  WeldMetal metal(*pipe);
  metal.deposit(*pipe, [](double) { return BeadAt{0, 15, 6, 0.5}; });
  metal.deposit(*pipe, [](double) { return BeadAt{0.5, 15, 9, 0.5}; });
  EXPECT_NEAR(metal.area_at(*pipe, 2.0), 30, 0.05);
  // The crown: the middle is higher than near the walls at the same phi.
  EXPECT_GT(metal.top(2.0, 0.5), metal.top(2.0, 3.5));
}

// A bead laid over part of the circumference only: the rest stays bare, and a ray there sees the
// backing ring at the bottom of the gap.
TEST(WeldMetal, APartBeadLeavesTheRestBare) {
  const auto pipe = make_pipe();
  WeldMetal metal(*pipe);
  metal.deposit(*pipe, [](double phi) {
    return phi < kPi ? BeadAt{0, 10, 30, 0} : BeadAt{0, 0, 30, 0};
  });
  EXPECT_NEAR(metal.area_at(*pipe, 1.0), 10, 0.02);
  EXPECT_EQ(metal.area_at(*pipe, 4.0), 0);
  const WeldedPipe welded(pipe, metal);
  const auto bare = welded.intersect(radial_at(0, 4.0), 0, 500);
  ASSERT_TRUE(bare);
  EXPECT_EQ(bare->surface, VGroovePipe::backing_ring);
  EXPECT_NEAR(200 - bare->t, 90, 1e-9);
  EXPECT_EQ(pipe_of(std::make_shared<WeldedPipe>(welded)).get(), pipe.get());
}

// The cap: a bead wider than the groove with a 1 mm crown rises above the outer surface.
TEST(WeldMetal, ACapRisesAboveTheSurface) {
  const auto pipe = make_pipe();
  WeldMetal metal(*pipe);
  const double groove = 2 + 9 * std::tan(kPi / 6) * 2 + 2 * 1;  // corners apart, plus 2 x 1 mm
  // The whole V below the surface plus the crown's area above it.
  const double v = 2 * 10 + 9 * 9 * std::tan(kPi / 6), crown = 2.0 / 3 * groove * 1.0;
  metal.deposit(*pipe, [&](double) { return BeadAt{0, v + crown, groove, 1.0}; });
  EXPECT_NEAR(metal.top(0.5, 0), 101, 0.02);
  EXPECT_NEAR(metal.surface(*pipe, 0.5, groove / 2 - 0.5),
              100 + 1 - std::pow(1 - 1 / groove, 2) * 1, 0.03);
}

}  // namespace
}  // namespace seamtrack::world
