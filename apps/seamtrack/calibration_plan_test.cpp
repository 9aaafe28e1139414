#include "calibration_plan.hpp"

#include <cmath>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace seamtrack::cli {
namespace {

const Eigen::Vector2d kPlate(160, 120);
constexpr double kCentreY = 4, kNear = 55, kFar = 60, kTilt = 15;

// +1 when the pass runs along the sensor's +X, -1 along its -X.
int travel_in_sensor(const PlannedPose& p) {
  const Eigen::Vector3d travel = p.sensor_to.translation() - p.sensor_from.translation();
  return travel.dot(p.sensor_from.linear().col(0)) > 0 ? 1 : -1;
}

TEST(CalibrationPlan, ThePapersPlanIsFifteenPassesAlongXNeverTurned) {
  const auto plan = plan_calibration_poses(kPlate, kCentreY, kNear, kFar, kTilt, 4);
  ASSERT_EQ(plan.size(), 19u);
  std::set<int> directions;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const PlannedPose& p = plan[i];
    EXPECT_FALSE(p.turned) << p.name;
    EXPECT_EQ(p.holdout, i >= 15) << p.name;
    EXPECT_EQ(p.name.find("turned"), std::string::npos);
    // The laser line (Y_S) across the travel, which is along X through the large holes' line.
    const Eigen::Vector3d travel = p.sensor_to.translation() - p.sensor_from.translation();
    EXPECT_NEAR(travel.normalized().x(), i < 15 && i % 2 == 1 ? -1.0 : 1.0, 1e-12) << p.name;
    if (i < 15) {  // (the hold-out passes are tilted about both axes at once)
      EXPECT_NEAR(p.sensor_from.linear().col(1).dot(Eigen::Vector3d::UnitX()), 0, 1e-12);
      directions.insert(travel_in_sensor(p));
    }
    // The working point `distance` back along the view (Z_S) from the surface at the pass's line.
    const Eigen::Vector3d on_surface =
        p.sensor_from.translation() + p.distance_mm * p.sensor_from.linear().col(2);
    EXPECT_NEAR(on_surface.y(), kCentreY, 1e-9) << p.name;
    EXPECT_NEAR(on_surface.z(), 0, 1e-9) << p.name;
  }
  // Never turned, the sensor's own X alternates with the travel.
  EXPECT_EQ(directions, (std::set<int>{-1, 1}));
  EXPECT_EQ(plan[0].name, "d-55 level");
  EXPECT_EQ(plan[6].name, "d+0 rx+15");
  // Level: X_S along +X, Z_S down.
  EXPECT_TRUE(plan[0].sensor_from.linear().isApprox(
      Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
}

TEST(CalibrationPlan, TurnedHalfTheTiltsGoEachWayRoundInBothDirections) {
  const auto plan = plan_calibration_poses(kPlate, kCentreY, kNear, kFar, kTilt, 4, true);
  ASSERT_EQ(plan.size(), 19u);
  std::vector<std::size_t> turned;
  std::set<std::pair<double, double>> tilts_turned, tilts_not;
  std::set<int> travel_turned, travel_not;
  for (std::size_t i = 0; i < 15; ++i) {
    const PlannedPose& p = plan[i];
    if (p.turned) turned.push_back(i + 1);
    (p.turned ? tilts_turned : tilts_not).insert({p.rx_deg, p.ry_deg});
    (p.turned ? travel_turned : travel_not).insert(travel_in_sensor(p));
    EXPECT_EQ(p.name.find("turned") != std::string::npos, p.turned) << p.name;
    // Turned about the plate's normal: X_S against the plate's X when level, the line still
    // across the travel, the view still tilted by the tilt's angle.
    EXPECT_NEAR(p.sensor_from.linear().col(1).dot(Eigen::Vector3d::UnitX()), 0, 1e-12);
    const double view = std::acos(-p.sensor_from.linear().col(2).z()) * 180 / std::numbers::pi;
    EXPECT_NEAR(view, std::hypot(p.rx_deg, p.ry_deg), 1e-9) << p.name;
    const Eigen::Vector3d on_surface =
        p.sensor_from.translation() + p.distance_mm * p.sensor_from.linear().col(2);
    EXPECT_NEAR(on_surface.y(), kCentreY, 1e-9) << p.name;
    EXPECT_NEAR(on_surface.z(), 0, 1e-9) << p.name;
  }
  EXPECT_EQ(turned, (std::vector<std::size_t>{2, 3, 6, 7, 10, 11, 14, 15}));
  EXPECT_EQ(tilts_turned.size(), 5u);  // every tilt both ways round
  EXPECT_EQ(tilts_not.size(), 5u);
  EXPECT_EQ(travel_turned, (std::set<int>{-1, 1}));
  EXPECT_EQ(travel_not, (std::set<int>{-1, 1}));
  EXPECT_EQ(plan[5].name, "d+0 level turned");
  EXPECT_TRUE(plan[5].sensor_from.linear().isApprox(
      Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix()));
  // The hold-out passes are the same as without turning.
  const auto paper = plan_calibration_poses(kPlate, kCentreY, kNear, kFar, kTilt, 4);
  for (std::size_t i = 15; i < plan.size(); ++i) {
    EXPECT_FALSE(plan[i].turned);
    EXPECT_TRUE(plan[i].sensor_from.isApprox(paper[i].sensor_from)) << plan[i].name;
  }
}

}  // namespace
}  // namespace seamtrack::cli
