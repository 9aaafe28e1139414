#include "seamtrack/world/lap_joint.hpp"

#include <gtest/gtest.h>

namespace seamtrack::world {
namespace {

std::shared_ptr<const LapJoint> make(const LapJoint::Geometry& g = {}) {
  auto joint = LapJoint::create(g, "test-joint");
  EXPECT_TRUE(joint.ok()) << (joint.ok() ? "" : joint.error().what());
  return joint.value();
}

Ray down_at(double x, double y) {
  return Ray{{x, y, 50}, -Eigen::Vector3d::UnitZ()};
}

TEST(LapJoint, DefaultsAreThePapersSheets) {
  EXPECT_TRUE(LapJoint::Geometry{}.validate().ok());
  const auto joint = make();
  EXPECT_EQ(joint->lower_sheet().min(), Eigen::Vector3d(0, -40, -2));
  EXPECT_EQ(joint->lower_sheet().max(), Eigen::Vector3d(300, 60, 0));
  EXPECT_EQ(joint->upper_sheet().min(), Eigen::Vector3d(0, -100, 0));
  EXPECT_EQ(joint->upper_sheet().max(), Eigen::Vector3d(300, 0, 2));
  EXPECT_EQ(joint->edge_top(120), Eigen::Vector3d(120, 0, 2));
  EXPECT_EQ(joint->edge_root(120), Eigen::Vector3d(120, 0, 0));
  ASSERT_EQ(joint->scan_passes().size(), 1u);
  EXPECT_EQ(joint->scan_passes()[0].from, Eigen::Vector3d(10, 0, 2));
  EXPECT_EQ(joint->scan_passes()[0].to, Eigen::Vector3d(290, 0, 2));
  EXPECT_EQ(joint->scan_passes()[0].up, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(joint->scan_passes()[0].speed_mm_s, 30);
}

TEST(LapJoint, RaysDownHitUpperSheetLowerSheetAndFloor) {
  const auto joint = make();
  const auto upper = joint->intersect(down_at(100, -50), 0, 1e3);
  ASSERT_TRUE(upper);
  EXPECT_EQ(upper->surface, LapJoint::upper_top);
  EXPECT_EQ(upper->t, 48);
  EXPECT_EQ(upper->point, Eigen::Vector3d(100, -50, 2));
  EXPECT_EQ(upper->normal, Eigen::Vector3d::UnitZ());
  const auto lower = joint->intersect(down_at(100, 20), 0, 1e3);
  ASSERT_TRUE(lower);
  EXPECT_EQ(lower->surface, LapJoint::lower_top);
  EXPECT_EQ(lower->t, 50);
  const auto table = joint->intersect(down_at(100, 80), 0, 1e3);
  ASSERT_TRUE(table);
  EXPECT_EQ(table->surface, LapJoint::floor_plane);
  EXPECT_EQ(table->t, 52);
  // Beyond the sheets' ends the table too.
  EXPECT_EQ(joint->intersect(down_at(-5, -50), 0, 1e3)->surface, LapJoint::floor_plane);
}

TEST(LapJoint, HorizontalRayHitsTheEdgeFace) {
  const auto joint = make();
  const auto edge = joint->intersect(Ray{{100, 10, 1}, -Eigen::Vector3d::UnitY()}, 0, 1e3);
  ASSERT_TRUE(edge);
  EXPECT_EQ(edge->surface, LapJoint::upper_edge);
  EXPECT_EQ(edge->t, 10);
  EXPECT_EQ(edge->point, Eigen::Vector3d(100, 0, 1));
  EXPECT_EQ(edge->normal, Eigen::Vector3d::UnitY());
  // A slanted ray aimed 1 nm over the edge's top corner lands on the top just behind it; 1 nm
  // under, on the edge face just below the corner.
  const Eigen::Vector3d d = Eigen::Vector3d(0, -1, -1).normalized();
  const auto over = joint->intersect(Ray{{100, 3, 5 + 1e-6}, d}, 0, 1e3);
  ASSERT_TRUE(over);
  EXPECT_EQ(over->surface, LapJoint::upper_top);
  EXPECT_NEAR(over->point.y(), -1e-6, 1e-12);
  const auto under = joint->intersect(Ray{{100, 3, 5 - 1e-6}, d}, 0, 1e3);
  ASSERT_TRUE(under);
  EXPECT_EQ(under->surface, LapJoint::upper_edge);
  EXPECT_NEAR(under->point.z(), 2 - 1e-6, 1e-12);
}

TEST(LapJoint, GapBetweenTheSheetsIsOpen) {
  LapJoint::Geometry g;
  g.gap_mm = 0.5;
  const auto joint = make(g);
  EXPECT_EQ(joint->edge_top(0), Eigen::Vector3d(0, 0, 2.5));
  // In the gap, under the upper sheet and over the lower: nothing along -Y.
  EXPECT_FALSE(joint->intersect(Ray{{100, 10, 0.25}, -Eigen::Vector3d::UnitY()}, 0, 1e3));
  const auto edge = joint->intersect(Ray{{100, 10, 1}, -Eigen::Vector3d::UnitY()}, 0, 1e3);
  ASSERT_TRUE(edge);
  EXPECT_EQ(edge->surface, LapJoint::upper_edge);
  // The upper sheet seen from below, through the gap.
  const auto below = joint->intersect(Ray{{100, -20, 0.25}, Eigen::Vector3d::UnitZ()}, 0, 1e3);
  ASSERT_TRUE(below);
  EXPECT_EQ(below->surface, LapJoint::other_face);
  EXPECT_EQ(below->t, 0.25);
  EXPECT_EQ(below->normal, -Eigen::Vector3d::UnitZ());
}

TEST(LapJoint, RayFromInsideASheetHitsTheFaceItLeavesBy) {
  const auto joint = make();
  const auto hit = joint->intersect(Ray{{100, -50, 1}, Eigen::Vector3d::UnitZ()}, 0, 1e3);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->surface, LapJoint::upper_top);
  EXPECT_EQ(hit->t, 1);
  EXPECT_EQ(hit->normal, -Eigen::Vector3d::UnitZ());
}

TEST(LapJoint, DistanceNearTheEdge) {
  const auto joint = make();
  EXPECT_NEAR(joint->distance({100, 0.3, 2.4}), 0.5, 1e-12);  // to the edge's top corner
  EXPECT_NEAR(joint->distance({100, 0.5, 1}), 0.5, 1e-12);    // in front of the edge face
  EXPECT_NEAR(joint->distance({100, 5, 0.7}), 0.7, 1e-12);    // over the lower sheet
  EXPECT_NEAR(joint->distance({100, -50, 5}), 3, 1e-12);      // over the upper sheet
  EXPECT_NEAR(joint->distance({100, 70, 1}), 3, 1e-12);       // over the table, 10 mm beyond
  EXPECT_NEAR(joint->distance(joint->edge_top(42)), 0, 1e-12);
}

TEST(LapJoint, InvalidGeometryIsRefusedWithTheKey) {
  LapJoint::Geometry g;
  g.overlap_mm = 120;
  Status s = g.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("sheets.overlap_mm"), std::string::npos);
  g = {};
  g.thickness_mm = 0;
  EXPECT_FALSE(g.validate().ok());
  g = {};
  g.gap_mm = -0.1;
  EXPECT_FALSE(g.validate().ok());
}

}  // namespace
}  // namespace seamtrack::world
