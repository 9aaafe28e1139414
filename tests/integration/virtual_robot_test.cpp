// The simulated robot plugin inside a virtual world, through the plugin host: simulated time, the
// robot clock's offset and jitter, the true motion it publishes, and determinism for a seed.
#include <cmath>

#include <gtest/gtest.h>

#include "fixture_paths.hpp"
#include "seamtrack/host/instance.hpp"
#include "seamtrack/virtual/world.hpp"

namespace seamtrack::host {
namespace {

using namespace std::chrono_literals;
using virtual_cell::NoiseModel;
using virtual_cell::World;

ParamSet robot_params(bool positioner = false) {
  ParamSet p;
  p.set("home", std::vector<double>{600, 0, 300, 180, 0, 0});
  p.set("max_speed_mm_s", 250.0);
  p.set("max_rotation_speed_deg_s", 90.0);
  p.set("repeatability_mm", 0.02);
  p.set("repeatability_deg", 0.002);
  p.set("seed", std::int64_t{1});
  p.set("max_path_offset_mm", 10.0);
  p.set("interpolation_cycle_ms", 4.0);
  p.set("positioner", positioner);
  p.set("positioner_max_speed_deg_s", 90.0);
  return p;
}

// A world with `noise` made current, and the simulated robot configured and active in it.
struct VirtualRobot {
  explicit VirtualRobot(const NoiseModel& noise, std::uint64_t seed = 3, bool positioner = false) {
    virtual_cell::WorldConfig config;
    config.noise = noise;
    config.seed = seed;
    world = World::create(config).value();
    virtual_cell::set_current_world(world);
    auto lib = PluginLibrary::open(testpaths::kPluginDir / "simulated-robot.so");
    robot = instantiate<RobotLinkInstance>(lib.value(), "r1").value();
    EXPECT_TRUE(robot->configure(robot_params(positioner)));
    EXPECT_TRUE(robot->activate());
  }
  ~VirtualRobot() {
    robot.reset();
    virtual_cell::set_current_world(nullptr);
  }
  std::shared_ptr<World> world;
  std::unique_ptr<RobotLinkInstance> robot;
};

TEST(SimulatedRobotInAWorld, StampsCarryTheRobotClockOffsetAndJitter) {
  NoiseModel noise;
  noise.time_offset_ms = 2.0;
  noise.time_jitter_ms = 0.5;
  VirtualRobot cell(noise);
  double sum = 0, sum2 = 0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    cell.world->clock().sleep_for(5ms);
    const auto pose = cell.robot->read_pose();
    ASSERT_TRUE(pose.ok());
    const double offset_ms = (pose->time - cell.world->clock().now()).count() * 1e-6;
    sum += offset_ms;
    sum2 += offset_ms * offset_ms;
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 2.0, 0.1);  // 5 sigma of the mean is 0.125
  EXPECT_NEAR(sigma, 0.5, 0.1);
}

TEST(SimulatedRobotInAWorld, MovesOnSimulatedTimeAndPublishesTheTruePose) {
  NoiseModel noise;
  noise.robot_pose_mm = 0.05;  // the truth differs from the report by a positioning error
  VirtualRobot cell(noise);
  Pose target = pose_from_yaskawa({610, 0, 300, 180, 0, 0});
  ASSERT_TRUE(cell.robot->move_linear(target, 10.0));
  cell.world->clock().sleep_for(500ms);  // halfway, and no real time has passed
  const auto halfway = cell.robot->read_pose();
  ASSERT_TRUE(halfway.ok());
  EXPECT_NEAR(halfway->pose.translation().x(), 605.0, 1e-6);
  EXPECT_TRUE(*cell.robot->is_moving());
  cell.world->clock().sleep_for(600ms);
  EXPECT_FALSE(*cell.robot->is_moving());
  const auto truth = cell.world->true_flange_at(cell.world->clock().now());
  ASSERT_TRUE(truth.has_value());
  const double error_mm = translation_distance_mm(*truth, target);
  EXPECT_GT(error_mm, 1e-4);
  EXPECT_LT(error_mm, 0.5);
  EXPECT_NEAR(translation_distance_mm(cell.robot->read_pose()->pose, target), 0, 1e-9);
}

TEST(SimulatedRobotInAWorld, SameSeedSamePoses) {
  auto run = [](std::uint64_t seed) {
    VirtualRobot cell(NoiseModel::paper(), seed);
    std::vector<double> values;
    EXPECT_TRUE(cell.robot->move_linear(pose_from_yaskawa({620, 5, 290, 180, 0, 0}), 50.0));
    for (int i = 0; i < 50; ++i) {
      cell.world->clock().sleep_for(10ms);
      const auto pose = cell.robot->read_pose().value();
      values.push_back(double(pose.time.ns()));
      values.push_back(pose.pose.translation().x());
      values.push_back(cell.world->true_flange_at(pose.time)->translation().y());
    }
    return values;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

TEST(SimulatedRobotInAWorld, PathCorrectionShiftsTheTrueFlangeAndRefusesBeyondItsLimit) {
  VirtualRobot v(NoiseModel::none());
  ASSERT_TRUE(v.robot->has_path_correction());
  const Timestamp t0 = v.world->clock().now();
  const Pose before = *v.world->true_flange_at(t0);
  ASSERT_TRUE(v.robot->set_path_offset({0.5, -1.25, 2}, 40ms));
  v.world->clock().sleep_for(10ms);  // more than the 4 ms interpolation cycle
  const Pose after = *v.world->true_flange_at(v.world->clock().now());
  EXPECT_TRUE(
      (after.translation() - before.translation()).isApprox(Eigen::Vector3d(0.5, -1.25, 2)));
  const PathOffsetState state = v.robot->capability<PathCorrection>()->path_offset();
  EXPECT_EQ(state.commands, 1u);
  EXPECT_EQ(state.data_age, 40ms);
  const Status beyond = v.robot->set_path_offset({0, 10.5, 0}, 0ms);
  ASSERT_FALSE(beyond);
  EXPECT_NE(beyond.error().message.find("max_path_offset_mm"), std::string::npos);
  ASSERT_TRUE(v.robot->clear_path_offset());
  v.world->clock().sleep_for(10ms);
  EXPECT_TRUE(v.world->true_flange_at(v.world->clock().now())
                  ->translation()
                  .isApprox(before.translation()));
}

TEST(SimulatedRobotInAWorld, APositionerTurnsTheSceneAboutItsXAxisOnSimulatedTime) {
  NoiseModel noise;
  noise.robot_report_deg = 0.01;
  VirtualRobot v(noise, 3, true);
  ASSERT_TRUE(v.robot->has_positioner());
  const Pose rest = v.world->scene_pose();
  EXPECT_TRUE(v.world->scene_pose_at(v.world->clock().now()).isApprox(rest));
  ASSERT_TRUE(v.robot->move_axis(90, 45));  // 2 s
  EXPECT_TRUE(*v.robot->axis_moving());
  EXPECT_FALSE(v.robot->move_axis(0, 45).ok());  // one axis move at a time
  v.world->clock().sleep_for(1s);
  const auto halfway = v.robot->read_axis();
  ASSERT_TRUE(halfway.ok());
  EXPECT_NEAR(halfway->angle_deg, 45, 0.05);  // 5 sigma of the report noise
  EXPECT_NEAR(*v.world->true_axis_deg_at(v.world->clock().now()), 45, 1e-9);
  v.world->clock().sleep_for(1500ms);
  EXPECT_FALSE(*v.robot->axis_moving());
  // At 90 deg the scene's +Y points where its +Z did: a point on the pipe's top is now at -Y.
  const Pose turned = v.world->scene_pose_at(v.world->clock().now());
  EXPECT_TRUE((turned.linear() * Eigen::Vector3d::UnitY())
                  .isApprox(rest.linear() * Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((turned * Eigen::Vector3d(0, 0, 100)).isApprox(rest * Eigen::Vector3d(0, -100, 0)));
  EXPECT_FALSE(v.robot->move_axis(10, 91).ok());  // beyond positioner_max_speed_deg_s
  ASSERT_TRUE(v.robot->move_axis(0, 90));
  v.world->clock().sleep_for(100ms);
  ASSERT_TRUE(v.robot->stop_axis());
  EXPECT_NEAR(*v.world->true_axis_deg_at(v.world->clock().now()), 81, 1e-6);
}

TEST(SimulatedRobotInAWorld, WithoutAPositionerTheSceneStaysAndTheCapabilityIsAbsent) {
  VirtualRobot v(NoiseModel::none());
  EXPECT_FALSE(v.robot->has_positioner());
  EXPECT_FALSE(v.world->true_axis_deg_at(v.world->clock().now()).has_value());
  const Status s = v.robot->move_axis(10, 10);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::not_found);
  EXPECT_NE(s.error().message.find("seamtrack.positioner.v1"), std::string::npos);
}

}  // namespace
}  // namespace seamtrack::host
