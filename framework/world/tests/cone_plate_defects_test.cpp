// Defects on a cone plate: plugged holes are flat top surface, a burr hole's cavity is moved while
// its reference stays nominal; random defects are deterministic and never touch a large hole.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "seamtrack/world/cone_plate.hpp"

namespace seamtrack::world {
namespace {

using Defect = ConePlate::Defect;
const double kSqrt3 = std::sqrt(3.0);

std::shared_ptr<const ConePlate> make(const ConePlate::Geometry& g) {
  auto plate = ConePlate::create(g, "dirty-plate");
  EXPECT_TRUE(plate.ok()) << (plate.ok() ? "" : plate.error().what());
  return plate.value();
}

// The small plate with the README's two explicit defects: (3, 4) plugged, at (-32, -20); (5, 6) a
// burr moved by (0.3, -0.1) from (-24, -12).
ConePlate::Geometry explicit_defects() {
  ConePlate::Geometry g;
  g.defects.holes = {{{3, 4}, Defect::plugged, {0, 0}}, {{5, 6}, Defect::burr, {0.3, -0.1}}};
  return g;
}

std::shared_ptr<const ConePlate> dirty_plate() {
  static const auto plate = make(explicit_defects());
  return plate;
}

Ray down_at(double x, double y) {
  return Ray{{x, y, 50}, -Eigen::Vector3d::UnitZ()};
}

void expect_vector(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected,
                   double tolerance = 1e-12) {
  EXPECT_NEAR((actual - expected).norm(), 0.0, tolerance)
      << "actual " << actual.transpose() << ", expected " << expected.transpose();
}

std::string problems_of(const ConePlate::Geometry& g) {
  const Status s = g.validate();
  return s.ok() ? "(valid)" : s.error().message;
}

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

TEST(ConePlateDefects, NoDefectsByDefault) {
  const auto plate = make(ConePlate::Geometry{});
  for (const auto& h : plate->holes()) {
    EXPECT_EQ(h.defect, Defect::none);
    EXPECT_EQ(h.actual_centre, h.centre);
  }
}

TEST(ConePlateDefects, ReferenceStaysNominalAndNamesTheDefect) {
  const auto plate = dirty_plate();
  const auto& plugged = plate->hole(3, 4);
  EXPECT_EQ(plugged.defect, Defect::plugged);
  expect_vector(plugged.centre, {-32, -20, 0});
  expect_vector(plugged.actual_centre, {-32, -20, 0});
  const auto& burr = plate->hole(5, 6);
  EXPECT_EQ(burr.defect, Defect::burr);
  expect_vector(burr.centre, {-24, -12, 0});
  expect_vector(burr.actual_centre, {-23.7, -12.1, 0});
  EXPECT_DOUBLE_EQ(burr.diameter_mm, 2.5);
  EXPECT_EQ(plate->hole(4, 4).defect, Defect::none);
}

TEST(ConePlateDefects, RayDownAPluggedHoleHitsTheTopAtZero) {
  const auto plate = dirty_plate();
  const auto hit = plate->intersect(down_at(-32, -20), 0, 1000);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, ConePlate::top_face);
  EXPECT_EQ(hit->t, 50);
  EXPECT_EQ(hit->point, Eigen::Vector3d(-32, -20, 0));
  EXPECT_EQ(hit->normal, Eigen::Vector3d::UnitZ());
  // 1 mm inside the former opening: still flat.
  const auto rim = plate->intersect(down_at(-31, -20), 0, 1000);
  ASSERT_TRUE(rim);
  EXPECT_EQ(rim->surface, ConePlate::top_face);
  EXPECT_EQ(rim->point.z(), 0);
  // The neighbour (4, 4) still has its cone: apex at -1.25 / sqrt3.
  const auto next = plate->intersect(down_at(-28, -20), 0, 1000);
  ASSERT_TRUE(next);
  EXPECT_NEAR(next->point.z(), -1.25 / kSqrt3, 1e-12);
}

TEST(ConePlateDefects, PluggedHoleIsSolidForRaysAndDistance) {
  const auto plate = dirty_plate();
  // Sideways through the solid at z = -0.2 along row 4: past the plug, into hole (4, 4)'s wall,
  // whose radius there is 1.25 - 0.2 sqrt3 (without the plug it would be hole (3, 4)'s).
  const auto wall = plate->intersect(Ray{{-34.5, -20, -0.2}, Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(wall);
  EXPECT_EQ(wall->surface, ConePlate::cone_wall);
  EXPECT_NEAR(wall->point.x(), -28 - (1.25 - 0.2 * kSqrt3), 1e-12);
  // Inside the plug, straight up: the top face from below.
  const auto up = plate->intersect(Ray{{-32, -20, -0.3}, Eigen::Vector3d::UnitZ()}, 0, 1e3);
  ASSERT_TRUE(up);
  EXPECT_EQ(up->surface, ConePlate::top_face);
  EXPECT_NEAR(up->t, 0.3, 1e-15);
  // Over and inside the plug the top is the nearest surface (over an open hole the cone would be,
  // 0.625 + sqrt3 / 2 = 1.49 mm from the first point: see ConePlate.DistanceAtKnownOffsets).
  EXPECT_NEAR(plate->distance({-32, -20, 1}), 1, 1e-15);
  EXPECT_NEAR(plate->distance({-32, -20, -0.3}), 0.3, 1e-15);
  EXPECT_NEAR(plate->distance({-31, -20, 0}), 0, 1e-15);
}

TEST(ConePlateDefects, RayDownTheNominalAxisOfABurrHitsTheWallAtTheOffsetsDepth) {
  const auto plate = dirty_plate();
  // The nominal axis is e = |(0.3, -0.1)| = sqrt(0.1) from the displaced one; the cone's radius
  // 1.25 + sqrt3 z equals e at z = (e - 1.25) / sqrt3 = -0.5391 mm (the apex is at -0.7217 mm).
  const double e = std::sqrt(0.1);
  const double z = (e - 1.25) / kSqrt3;
  const auto hit = plate->intersect(down_at(-24, -12), 0, 1000);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, ConePlate::cone_wall);
  expect_vector(hit->point, {-24, -12, z});
  EXPECT_NEAR(hit->t, 50 - z, 1e-12);
  // The normal: 30 deg from +Z, leaning toward the displaced axis, (0.3, -0.1) / e.
  expect_vector(hit->normal, {0.5 * 0.3 / e, 0.5 * -0.1 / e, kSqrt3 / 2});
}

TEST(ConePlateDefects, RayDownTheDisplacedAxisOfABurrReachesTheApex) {
  const auto hit = dirty_plate()->intersect(down_at(-23.7, -12.1), 0, 1000);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, ConePlate::cone_wall);
  expect_vector(hit->point, {-23.7, -12.1, -1.25 / kSqrt3});
  EXPECT_NEAR(hit->t, 50 + 1.25 / kSqrt3, 1e-12);
  expect_vector(hit->normal, {0, 0, 1});
}

TEST(ConePlateDefects, BurrMovesTheOpening) {
  const auto plate = dirty_plate();
  // 1.2 mm to -X of the nominal centre: inside the nominal opening, but 1.5033 mm from the
  // displaced centre (-23.7, -12.1): the top surface.
  const auto top = plate->intersect(down_at(-25.2, -12), 0, 1000);
  ASSERT_TRUE(top);
  EXPECT_EQ(top->surface, ConePlate::top_face);
  EXPECT_EQ(top->point.z(), 0);
  // 1.4 mm to +X: outside the nominal opening, 1.1045 mm from the displaced centre: the cone.
  const auto cone = plate->intersect(down_at(-22.6, -12), 0, 1000);
  ASSERT_TRUE(cone);
  EXPECT_EQ(cone->surface, ConePlate::cone_wall);
  EXPECT_NEAR(cone->point.z(), (std::hypot(1.1, 0.1) - 1.25) / kSqrt3, 1e-12);
}

TEST(ConePlateDefects, DistanceNearABurrAgreesWithIntersect) {
  const auto plate = dirty_plate();
  const auto hit = plate->intersect(down_at(-24, -12), 0, 1000);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(plate->distance(hit->point), 0, 1e-12);
  // 0.01 mm off the displaced wall along its normal, on either side.
  EXPECT_NEAR(plate->distance(hit->point + 0.01 * hit->normal), 0.01, 1e-12);
  EXPECT_NEAR(plate->distance(hit->point - 0.01 * hit->normal), 0.01, 1e-12);
  // On the displaced axis at the top's level: the cone's generator, 1.25 * sin(30 deg) away.
  EXPECT_NEAR(plate->distance({-23.7, -12.1, 0}), 0.625, 1e-12);
  // On the nominal rim, 1.25 mm to -X: solid top now, 0.3 mm from the moved rim.
  EXPECT_NEAR(plate->distance({-25.25, -12, 0}), 0, 1e-15);
  EXPECT_NEAR(plate->distance({-25.25, -12, 0.1}), 0.1, 1e-15);
  // Straight up from the wall hit (inside the cavity), the distance shrinks to 0 at the hit.
  for (const double h : {0.2, 0.1, 0.05}) {
    const Eigen::Vector3d p = hit->point + h * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(plate->distance(p), h * kSqrt3 / 2, 1e-12);  // its normal is 30 deg from +Z
  }
}

TEST(ConePlateDefects, RandomDefectsAreAFractionOfTheRegularHoles) {
  ConePlate::Geometry g;
  g.defects.random = ConePlate::RandomDefects{0.05, 3, 0.3};
  const auto plate = make(g);
  int plugged = 0, burr = 0;
  for (const auto& h : plate->holes()) {
    if (h.defect == Defect::none) {
      EXPECT_EQ(h.actual_centre, h.centre);
      continue;
    }
    EXPECT_FALSE(h.large) << "(" << h.i << ", " << h.j << ")";
    if (h.defect == Defect::plugged) {
      ++plugged;
      EXPECT_EQ(h.actual_centre, h.centre);
    } else {
      ++burr;
      EXPECT_NEAR((h.actual_centre - h.centre).norm(), 0.3, 1e-13);  // centres up to 48 mm
      EXPECT_EQ(h.actual_centre.z(), 0);
    }
  }
  // round(0.05 * (437 - 3)) = round(21.7) = 22, half plugged, half burr.
  EXPECT_EQ(plugged, 11);
  EXPECT_EQ(burr, 11);
  for (const auto& large : plate->large_holes())
    EXPECT_EQ(plate->hole(large.i, large.j).defect, Defect::none);

  // The large plate: round(0.05 * 140) = 7, the odd one plugged; half the holes at most.
  ConePlate::Geometry big = ConePlate::Geometry::large_plate();
  big.defects.random = ConePlate::RandomDefects{0.05, 1, 2};
  const auto drawn = big.resolved_defects();
  EXPECT_EQ(drawn.size(), 7u);
  EXPECT_EQ(std::count_if(drawn.begin(), drawn.end(),
                          [](const auto& d) { return d.kind == Defect::plugged; }),
            4);
  g.defects.random->fraction = 0.5;
  EXPECT_EQ(g.resolved_defects().size(), 217u);
  g.defects.random->fraction = 0;
  EXPECT_TRUE(g.resolved_defects().empty());
}

TEST(ConePlateDefects, RandomDefectsAreDeterministicForASeed) {
  ConePlate::Geometry g;
  g.defects.random = ConePlate::RandomDefects{0.05, 3, 0.3};
  const auto a = g.resolved_defects(), b = g.resolved_defects();
  ASSERT_EQ(a.size(), 22u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].hole, b[k].hole);
    EXPECT_EQ(a[k].kind, b[k].kind);
    EXPECT_EQ(a[k].offset_mm, b[k].offset_mm);
  }
  // Sorted row by row; another seed draws other holes.
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end(), [](const auto& x, const auto& y) {
    return std::pair(x.hole.j, x.hole.i) < std::pair(y.hole.j, y.hole.i);
  }));
  g.defects.random->seed = 4;
  const auto c = g.resolved_defects();
  ASSERT_EQ(c.size(), 22u);
  int same = 0;
  for (const auto& d : c)
    same += std::any_of(a.begin(), a.end(), [&](const auto& x) { return x.hole == d.hole; });
  EXPECT_LT(same, 22);
}

TEST(ConePlateDefects, RandomDefectsSpareTheExplicitOnes) {
  ConePlate::Geometry g = explicit_defects();
  g.defects.random = ConePlate::RandomDefects{0.5, 3, 0.3};
  const auto all = g.resolved_defects();
  ASSERT_EQ(all.size(), 2u + 217u);  // the explicit two, then round(0.5 * 434) others
  EXPECT_EQ(all[0].hole, (ConePlate::GridIndex{3, 4}));
  EXPECT_EQ(all[1].hole, (ConePlate::GridIndex{5, 6}));
  for (std::size_t k = 2; k < all.size(); ++k) {
    EXPECT_FALSE(all[k].hole == all[0].hole || all[k].hole == all[1].hole);
  }
  const auto plate = make(g);
  expect_vector(plate->hole(5, 6).actual_centre, {-23.7, -12.1, 0});
}

TEST(ConePlateDefects, InvalidExplicitDefectsAreRefusedWithTheirKeyPath) {
  ConePlate::Geometry g = explicit_defects();
  EXPECT_EQ(problems_of(g), "(valid)");
  g.defects.holes[1].hole = {23, 4};
  EXPECT_CONTAINS(problems_of(g),
                  "defects.holes[1].hole: (23, 4) is outside the 23 x 19 grid (i in 0..22, j in "
                  "0..18)");
  g.defects.holes[1].hole = {14, 9};
  EXPECT_CONTAINS(problems_of(g),
                  "defects.holes[1].hole: (14, 9) is the second large hole (+X): the three large "
                  "holes fix the plate's frame, with one of them defective the plate could not be "
                  "indexed; pick a regular hole");
  g.defects.holes[1].hole = {3, 4};
  EXPECT_CONTAINS(problems_of(g),
                  "defects.holes[1].hole: (3, 4) already has a defect (defects.holes[0])");

  g = explicit_defects();
  g.defects.holes[0].kind = Defect::none;
  EXPECT_CONTAINS(problems_of(g), "defects.holes[0].kind: must be plugged or burr, got none");
  g = explicit_defects();
  g.defects.holes[0].offset_mm = {0.1, 0};
  EXPECT_CONTAINS(problems_of(g),
                  "defects.holes[0].offset_mm: only a burr has an offset; this hole is plugged");
  g = explicit_defects();
  g.defects.holes[1].offset_mm = {0.6, 0.45};  // 0.75 mm: cavities could touch
  EXPECT_EQ(problems_of(g),
            "cone-plate geometry: defects.holes[1].offset_mm: must be shorter than 0.75 mm "
            "((raster - hole diameter) / 2) so that neighbouring cavities never overlap, got "
            "0.75 mm");
  g.defects.holes[1].offset_mm = {std::numeric_limits<double>::quiet_NaN(), 0};
  EXPECT_CONTAINS(problems_of(g), "defects.holes[1].offset_mm: must be finite, got [nan, 0]");
  g.defects.holes[1].offset_mm = {0, 0};
  EXPECT_CONTAINS(problems_of(g), "defects.holes[1].offset_mm: must not be zero");
}

TEST(ConePlateDefects, BurrOffsetIsLimitedByTheLargeHolesAndTheEdges) {
  // 5.4 mm large holes leave 4 - (5.4 + 2.5) / 2 = 0.05 mm to their regular neighbours.
  ConePlate::Geometry g = explicit_defects();
  g.large_hole_diameter_mm = 5.4;
  EXPECT_CONTAINS(problems_of(g),
                  "defects.holes[1].offset_mm: must be shorter than 0.05 mm (the clearance "
                  "between the regular holes and the large ones), got 0.316228 mm");
  // A 91 mm plate leaves 45.5 - 44 - 1.25 = 0.25 mm between the outer holes and its sides.
  g = explicit_defects();
  g.size_mm.x() = 91;
  EXPECT_CONTAINS(problems_of(g),
                  "must be shorter than 0.25 mm (the clearance between the outer holes and the "
                  "plate's edges), got 0.316228 mm");
}

TEST(ConePlateDefects, InvalidRandomDefectsAreRefusedWithTheirKeyPath) {
  ConePlate::Geometry g;
  g.defects.random = ConePlate::RandomDefects{0.6, 1, 0.3};
  EXPECT_EQ(problems_of(g),
            "cone-plate geometry: defects.random.fraction: must be in [0, 0.5], got 0.6");
  g.defects.random->fraction = -0.01;
  EXPECT_CONTAINS(problems_of(g), "defects.random.fraction: must be in [0, 0.5], got -0.01");
  g.defects.random->fraction = std::numeric_limits<double>::quiet_NaN();
  EXPECT_CONTAINS(problems_of(g), "defects.random.fraction: must be in [0, 0.5], got nan");
  g.defects.random = ConePlate::RandomDefects{0.5, 1, 0};
  EXPECT_CONTAINS(problems_of(g), "defects.random.burr_offset_mm: must be > 0, got 0");
  g.defects.random->burr_offset_mm = 0.75;
  EXPECT_CONTAINS(problems_of(g),
                  "defects.random.burr_offset_mm: must be shorter than 0.75 mm ((raster - hole "
                  "diameter) / 2) so that neighbouring cavities never overlap, got 0.75 mm");
  g.defects.random->burr_offset_mm = 0.7499;
  EXPECT_EQ(problems_of(g), "(valid)");
}

}  // namespace
}  // namespace seamtrack::world
