#include "seamtrack/world/cone_plate.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace seamtrack::world {
namespace {

const double kSqrt3 = std::sqrt(3.0);

std::shared_ptr<const ConePlate> make(const ConePlate::Geometry& g) {
  auto plate = ConePlate::create(g, "test-plate");
  EXPECT_TRUE(plate.ok()) << (plate.ok() ? "" : plate.error().what());
  return plate.value();
}

std::shared_ptr<const ConePlate> small_plate() {
  static const auto plate = make(ConePlate::Geometry::small_plate());
  return plate;
}

Ray down_at(double x, double y, double z = 50) {
  return Ray{{x, y, z}, -Eigen::Vector3d::UnitZ()};
}

void expect_vector(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected,
                   double tolerance = 1e-12) {
  EXPECT_NEAR((actual - expected).norm(), 0.0, tolerance)
      << "actual " << actual.transpose() << ", expected " << expected.transpose();
}

TEST(ConePlate, DefaultGeometriesAreTheSmallAndLargePlatesAndValid) {
  EXPECT_TRUE(ConePlate::Geometry{}.validate().ok());
  EXPECT_TRUE(ConePlate::Geometry::large_plate().validate().ok());
  const auto plate = small_plate();
  EXPECT_EQ(plate->holes().size(), 437u);
  EXPECT_EQ(plate->hole_count(), Eigen::Vector2i(23, 19));
  EXPECT_DOUBLE_EQ(plate->raster_mm(), 4);
  EXPECT_NEAR(plate->beta_rad(), std::numbers::pi / 3, 1e-15);
  EXPECT_NEAR(plate->apex_depth_mm(2.5), 1.25 / kSqrt3, 1e-15);
  const auto large = make(ConePlate::Geometry::large_plate());
  EXPECT_EQ(large->holes().size(), 143u);
  EXPECT_EQ(large->large_holes()[0], (ConePlate::GridIndex{6, 5}));
}

TEST(ConePlate, ReferenceFrameSitsOnTheOriginLargeHole) {
  const auto plate = small_plate();
  const auto& large = plate->large_holes();
  EXPECT_EQ(large[0], (ConePlate::GridIndex{11, 9}));
  EXPECT_EQ(large[1], (ConePlate::GridIndex{14, 9}));
  EXPECT_EQ(large[2], (ConePlate::GridIndex{11, 11}));
  expect_vector(plate->hole(11, 9).centre, {0, 0, 0});
  expect_vector(plate->hole(14, 9).centre, {12, 0, 0});
  expect_vector(plate->hole(11, 11).centre, {0, 8, 0});
  expect_vector(plate->hole(0, 0).centre, {-44, -36, 0});
  EXPECT_TRUE(plate->hole(14, 9).large);
  EXPECT_FALSE(plate->hole(12, 9).large);
  EXPECT_DOUBLE_EQ(plate->hole(11, 11).diameter_mm, 4);
  EXPECT_DOUBLE_EQ(plate->hole(0, 0).diameter_mm, 2.5);
  expect_vector(plate->body().min(), {-50, -40, -15});
  expect_vector(plate->body().max(), {50, 40, 0});
}

TEST(ConePlate, OffCentreOriginMovesTheFrameNotThePlate) {
  ConePlate::Geometry g;
  g.origin_hole = ConePlate::GridIndex{5, 4};
  const auto plate = make(g);
  expect_vector(plate->hole(5, 4).centre, {0, 0, 0});
  expect_vector(plate->hole(11, 9).centre, {24, 20, 0});  // the grid's centre
  expect_vector(plate->body().min(), {-26, -20, -15});
  ASSERT_EQ(plate->scan_passes().size(), 1u);
  expect_vector(plate->scan_passes()[0].from, {-31, 0, 0});
  expect_vector(plate->scan_passes()[0].to, {79, 0, 0});
}

TEST(ConePlate, RayDownOntoTheTopHitsAtZeroExactly) {
  const auto hit = small_plate()->intersect(down_at(2, 2), 0, 1000);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->t, 50);
  EXPECT_EQ(hit->point, Eigen::Vector3d(2, 2, 0));
  EXPECT_EQ(hit->normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(hit->surface, ConePlate::top_face);
}

TEST(ConePlate, RayIntoAConeCentreHitsTheApex) {
  const auto plate = small_plate();
  const auto regular = plate->intersect(down_at(4, 0), 0, 1000);  // hole (12, 9)
  ASSERT_TRUE(regular);
  EXPECT_NEAR(regular->t, 50 + 1.25 / kSqrt3, 1e-12);
  expect_vector(regular->point, {4, 0, -1.25 / kSqrt3});
  EXPECT_EQ(regular->surface, ConePlate::cone_wall);
  expect_vector(regular->normal, {0, 0, 1});
  const auto large = plate->intersect(down_at(0, 8), 0, 1000);  // the third large hole
  ASSERT_TRUE(large);
  EXPECT_NEAR(large->point.z(), -2 / kSqrt3, 1e-12);
}

TEST(ConePlate, RayOntoAConeWallHitsAtTheDepthOfItsRadius) {
  // 0.5 mm from the axis of a 2.5 mm, 120 degree cone: z = (0.5 - 1.25) / tan(60 deg).
  const auto hit = small_plate()->intersect(down_at(4.5, 0), 0, 1000);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, ConePlate::cone_wall);
  EXPECT_NEAR(hit->point.z(), -0.75 / kSqrt3, 1e-12);
  EXPECT_NEAR(hit->t, 50 + 0.75 / kSqrt3, 1e-12);
  expect_vector(hit->normal, {-0.5, 0, kSqrt3 / 2});  // toward the axis and up, 30 deg from +Z
  // The same on the large plate: 90 degree cones, 8 mm holes; 1 mm from the axis of hole (7, 5).
  const auto large = make(ConePlate::Geometry::large_plate());
  const auto h2 = large->intersect(Ray{{15, -1, 30}, -Eigen::Vector3d::UnitZ()}, 0, 1000);
  ASSERT_TRUE(h2);
  EXPECT_NEAR(h2->point.z(), -3, 1e-12);
  expect_vector(h2->normal, {0, std::sqrt(0.5), std::sqrt(0.5)});
}

TEST(ConePlate, SlantedRayInsideAConeHitsTheFarWall) {
  // Enters hole (12, 9) at x = 3 (0.25 mm inside the rim), 26.6 degrees down toward +X: flatter
  // than the 30 degree walls, so it crosses the axis and meets the far wall.
  const Eigen::Vector3d d = Eigen::Vector3d(2, 0, -1).normalized();
  const auto plate = small_plate();
  const auto hit = plate->intersect(Ray{{3 - 10, 0, 5}, d}, 0, 1000);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, ConePlate::cone_wall);
  // Far wall: x - 4 = 1.25 + sqrt3 z with x = 3 - 2z: z = -2.25 / (2 + sqrt3).
  const double z = -2.25 / (2 + kSqrt3);
  expect_vector(hit->point, {3 - 2 * z, 0, z}, 1e-12);
  expect_vector(hit->normal, {-0.5, 0, kSqrt3 / 2});
  // 45 degrees down: steeper than the walls, the near wall catches it (x = 4 - r(z)).
  const Eigen::Vector3d steep = Eigen::Vector3d(1, 0, -1).normalized();
  const auto near = plate->intersect(Ray{{3 - 5, 0, 5}, steep}, 0, 1000);
  ASSERT_TRUE(near);
  const double zn = -0.25 / (kSqrt3 - 1);
  expect_vector(near->point, {3 - zn, 0, zn}, 1e-12);
  expect_vector(near->normal, {0.5, 0, kSqrt3 / 2});
}

TEST(ConePlate, RayOffThePlateHitsTheFloorOrNothing) {
  const auto hit = small_plate()->intersect(down_at(60, 0), 0, 1000);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, ConePlate::floor_plane);
  EXPECT_EQ(hit->t, 65);
  EXPECT_EQ(hit->point, Eigen::Vector3d(60, 0, -15));
  EXPECT_EQ(hit->normal, Eigen::Vector3d::UnitZ());
  ConePlate::Geometry g;
  g.floor = false;
  EXPECT_FALSE(make(g)->intersect(down_at(60, 0), 0, 1000));
  EXPECT_FALSE(small_plate()->intersect(down_at(60, 0), 0, 64.9));    // t_max
  EXPECT_FALSE(small_plate()->intersect(down_at(2, 2), 50.1, 64.9));  // t_min
}

TEST(ConePlate, HorizontalRayHitsTheSideFace) {
  const auto hit = small_plate()->intersect(Ray{{-100, 2, -5}, Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, ConePlate::side_face);
  EXPECT_EQ(hit->t, 50);
  EXPECT_EQ(hit->point, Eigen::Vector3d(-50, 2, -5));
  EXPECT_EQ(hit->normal, -Eigen::Vector3d::UnitX());
}

TEST(ConePlate, GrazingAndParallelRays) {
  const auto plate = small_plate();
  // Parallel to the top just above it: nothing (the floor is parallel too).
  EXPECT_FALSE(plate->intersect(Ray{{-100, 0, 1e-9}, Eigen::Vector3d::UnitX()}, 0, 1e3));
  // Just below the top: the side face.
  const auto side = plate->intersect(Ray{{-100, 2, -1e-3}, Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(side);
  EXPECT_EQ(side->surface, ConePlate::side_face);
  // A shallow ray (1.15 degrees) over the side lands on the top at x = -10.
  const Eigen::Vector3d d = Eigen::Vector3d(1, 0, -0.02).normalized();
  const auto top = plate->intersect(Ray{{-60, 2, 1}, d}, 0, 1e3);
  ASSERT_TRUE(top);
  EXPECT_EQ(top->surface, ConePlate::top_face);
  expect_vector(top->point, {-10, 2, 0}, 1e-12);
  EXPECT_NEAR(top->t, 50 * std::sqrt(1 + 0.0004), 1e-12);
}

TEST(ConePlate, RaysFromBelowAndFromInside) {
  const auto plate = small_plate();
  const Ray up{{2, 2, -50}, Eigen::Vector3d::UnitZ()};
  const auto floor_hit = plate->intersect(up, 0, 1e3);
  ASSERT_TRUE(floor_hit);
  EXPECT_EQ(floor_hit->surface, ConePlate::floor_plane);
  EXPECT_EQ(floor_hit->t, 35);
  EXPECT_EQ(floor_hit->normal, -Eigen::Vector3d::UnitZ());
  ConePlate::Geometry no_floor;
  no_floor.floor = false;
  const auto bottom = make(no_floor)->intersect(up, 0, 1e3);
  ASSERT_TRUE(bottom);
  EXPECT_EQ(bottom->surface, ConePlate::bottom_face);
  EXPECT_EQ(bottom->t, 35);

  // From inside the solid: up to the top face, seen from below.
  const auto top = plate->intersect(Ray{{2, 2, -5}, Eigen::Vector3d::UnitZ()}, 0, 1e3);
  ASSERT_TRUE(top);
  EXPECT_EQ(top->surface, ConePlate::top_face);
  EXPECT_EQ(top->t, 5);
  EXPECT_EQ(top->normal, -Eigen::Vector3d::UnitZ());
  // From inside the solid sideways into the back of hole (12, 9): radius 1.25 - 0.2 sqrt3 there.
  const auto wall = plate->intersect(Ray{{2.5, 0, -0.2}, Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(wall);
  EXPECT_EQ(wall->surface, ConePlate::cone_wall);
  EXPECT_NEAR(wall->point.x(), 4 - (1.25 - 0.2 * kSqrt3), 1e-12);
  expect_vector(wall->normal, {-0.5, 0, -kSqrt3 / 2});
  // From inside a cone's cavity: up through the opening (nothing), sideways onto the wall.
  EXPECT_FALSE(plate->intersect(Ray{{4, 0, -0.3}, Eigen::Vector3d::UnitZ()}, 0, 1e3));
  const auto cavity = plate->intersect(Ray{{4, 0, -0.3}, Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(cavity);
  EXPECT_NEAR(cavity->t, 1.25 - 0.3 * kSqrt3, 1e-12);
  expect_vector(cavity->normal, {-0.5, 0, kSqrt3 / 2});
}

TEST(ConePlate, BoreLetsRaysThroughToTheFloor) {
  ConePlate::Geometry g;
  g.bore_diameter_mm = 1;
  const auto plate = make(g);
  // Down the axis of hole (12, 9): through the bore onto the table.
  const auto through = plate->intersect(down_at(4, 0), 0, 1e3);
  ASSERT_TRUE(through);
  EXPECT_EQ(through->surface, ConePlate::floor_plane);
  EXPECT_EQ(through->t, 65);
  // Outside the bore's radius, still the cone: 0.7 mm from the axis.
  const auto cone = plate->intersect(down_at(4.7, 0), 0, 1e3);
  ASSERT_TRUE(cone);
  EXPECT_EQ(cone->surface, ConePlate::cone_wall);
  EXPECT_NEAR(cone->point.z(), -0.55 / kSqrt3, 1e-12);
  // Inside the bore sideways: its wall, 0.5 mm away.
  const auto wall = plate->intersect(Ray{{4, 0, -5}, Eigen::Vector3d::UnitX()}, 0, 1e3);
  ASSERT_TRUE(wall);
  EXPECT_EQ(wall->surface, ConePlate::bore_wall);
  EXPECT_NEAR(wall->t, 0.5, 1e-12);
  expect_vector(wall->normal, -Eigen::Vector3d::UnitX());
  // Slanted down through the cone into the bore: hits the bore wall 2 mm below the cone's end.
  const Eigen::Vector3d d = Eigen::Vector3d(0.25, 0, -2).normalized();
  const double z_b = -0.75 / kSqrt3;
  const auto slanted = plate->intersect(Ray{{4 - 0.25 - 0.25 * (50 - z_b) / 2, 0, 50}, d}, 0, 1e3);
  ASSERT_TRUE(slanted);
  EXPECT_EQ(slanted->surface, ConePlate::bore_wall);
  EXPECT_NEAR(slanted->point.z(), z_b - 6, 1e-9);
  EXPECT_NEAR(slanted->point.x(), 4.5, 1e-12);
  // From below, up the bore without a floor: into the cone, out through the opening.
  g.floor = false;
  EXPECT_FALSE(make(g)->intersect(Ray{{4, 0, -50}, Eigen::Vector3d::UnitZ()}, 0, 1e3));
}

TEST(ConePlate, DistanceAtKnownOffsets) {
  const auto plate = small_plate();
  EXPECT_NEAR(plate->distance({2, 2, 3}), 3, 1e-15);
  EXPECT_NEAR(plate->distance({2, 2, -0.5}), 0.5, 1e-15);    // inside the solid, under the top
  EXPECT_NEAR(plate->distance({60, 0, -10}), 5, 1e-15);      // over the floor, 10 mm from the side
  EXPECT_NEAR(plate->distance({-50.5, 2, -7}), 0.5, 1e-15);  // beside the side face
  // Above a cone's centre: the cone's generator is closer than the rim.
  EXPECT_NEAR(plate->distance({4, 0, 1}), 0.625 + kSqrt3 / 2, 1e-12);
  // 0.01 mm off a cone wall along its normal, on either side.
  const Eigen::Vector3d on_wall(4.5, 0, -0.75 / kSqrt3), normal(-0.5, 0, kSqrt3 / 2);
  EXPECT_NEAR(plate->distance(on_wall), 0, 1e-15);
  EXPECT_NEAR(plate->distance(on_wall + 0.01 * normal), 0.01, 1e-12);
  EXPECT_NEAR(plate->distance(on_wall - 0.01 * normal), 0.01, 1e-12);
  // Over the centre of the origin hole at the top's level: 1 mm to the cone (2 mm * sin 30 deg).
  EXPECT_NEAR(plate->distance({0, 0, 0}), 1, 1e-12);
}

TEST(ConePlate, InvalidGeometryIsRefusedWithTheKey) {
  ConePlate::Geometry g;
  g.raster_mm = -4;
  Status s = g.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("plate.raster_mm: must be > 0, got -4"), std::string::npos)
      << s.error().message;
  g = {};
  g.hole_diameter_mm = 4;
  s = g.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("neighbouring holes overlap"), std::string::npos);
  g = {};
  g.large_hole_diameter_mm = 5.6;  // (5.6 + 2.5) / 2 > 4
  EXPECT_FALSE(g.validate().ok());
  g = {};
  g.x_offset = 12;
  s = g.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("plate.x_offset: the second large hole (23, 9) is outside"),
            std::string::npos)
      << s.error().message;
  g = {};
  g.size_mm = {90, 80};
  EXPECT_FALSE(g.validate().ok());  // the holes reach 45.25 mm from the centre
  g = {};
  g.thickness_mm = 1;  // the large cones are 1.15 mm deep
  s = g.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("plate.large_hole_diameter_mm"), std::string::npos);
  EXPECT_FALSE(ConePlate::create(ConePlate::Geometry{}, "x", {ScanPass{}}).ok());  // from == to
}

}  // namespace
}  // namespace seamtrack::world
