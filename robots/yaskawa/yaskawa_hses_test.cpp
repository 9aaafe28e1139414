// The yaskawa-hses robot link, loaded as a plugin, against the controller emulator on 127.0.0.1:
// poses, moves, variables, jobs, the pose stream, and the faults of issue 5 (packet loss, an
// emulator restart, a link lost during motion).
#include <thread>

#include <gtest/gtest.h>

#include "controller_emulator.hpp"
#include "emulated_arm.hpp"
#include "seamtrack/capabilities/jobs.hpp"
#include "seamtrack/capabilities/pose_stream.hpp"
#include "seamtrack/capabilities/variables.hpp"
#include "seamtrack/host/instance.hpp"

namespace seamtrack::yaskawa {
namespace {

using namespace std::chrono_literals;

struct Controller {
  std::unique_ptr<StandaloneArm> arm;
  std::unique_ptr<StandaloneStation> station;  // with_station only
  std::unique_ptr<ControllerEmulator> emulator;
};

EmulatorOptions fast_options(std::uint16_t port = 0) {
  EmulatorOptions o;
  o.port = port;
  o.reply_delay_min_ms = o.reply_delay_max_ms = 0;
  return o;
}

Controller start_controller(const EmulatorOptions& options = fast_options(),
                            bool with_station = false) {
  Controller c;
  c.arm =
      std::move(StandaloneArm::create(StandaloneArm::default_options(), system_clock()).value());
  if (with_station) c.station = StandaloneStation::create({}, system_clock()).value();
  auto emulator = ControllerEmulator::start(options, *c.arm, {}, c.station.get());
  EXPECT_TRUE(emulator.ok()) << emulator.error().what();
  c.emulator = std::move(emulator).value();
  return c;
}

std::unique_ptr<host::RobotLinkInstance> link_to(const Endpoint& controller,
                                                 std::int64_t timeout_ms = 50,
                                                 std::int64_t retries = 2,
                                                 std::int64_t shift_variable = 10,
                                                 std::int64_t station = 0) {
  auto library = host::PluginLibrary::open(SEAMTRACK_YASKAWA_PLUGIN);
  EXPECT_TRUE(library.ok()) << (library ? "" : library.error().what());
  auto link = host::instantiate<host::RobotLinkInstance>(*library, "r1");
  EXPECT_TRUE(link.ok());
  ParamSet p;
  p.set("host", std::string("127.0.0.1"));
  p.set("port", std::int64_t{controller.port});
  p.set("timeout_ms", timeout_ms);
  p.set("retries", retries);
  p.set("robot", std::int64_t{1});
  p.set("max_speed_mm_s", 250.0);
  p.set("stream_rate_hz", 0.0);
  p.set("max_gap_ms", 100.0);
  p.set("shift_variable", shift_variable);
  p.set("max_path_offset_mm", 10.0);
  p.set("station", station);
  p.set("station_pulses_per_deg", 1000.0);
  p.set("station_full_speed_deg_s", 90.0);
  EXPECT_TRUE((*link)->configure(p).ok());
  return std::move(link).value();
}

double distance_mm(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm();
}

TEST(YaskawaHses, ReadsTheFlangePoseStampedWithinItsRoundTrip) {
  Controller c = start_controller();
  auto link = link_to(c.emulator->endpoint());
  ASSERT_TRUE(link->activate().ok());
  const Timestamp before = system_clock().now();
  auto pose = link->read_pose();
  const Timestamp after = system_clock().now();
  ASSERT_TRUE(pose.ok()) << pose.error().what();
  EXPECT_LT(distance_mm(pose->pose, c.arm->measured_pose()), 1e-3);
  EXPECT_LE(before, pose->time);
  EXPECT_LE(pose->time, after);
}

TEST(YaskawaHses, MovesInAStraightLineAndReportsTheMotionUntilItEnds) {
  Controller c = start_controller();
  auto link = link_to(c.emulator->endpoint());
  ASSERT_TRUE(link->activate().ok());
  const Pose start = link->read_pose()->pose;
  Pose target = start;
  target.translation().x() += 20;
  ASSERT_TRUE(link->move_linear(target, 200).ok());
  auto moving = link->is_moving();
  ASSERT_TRUE(moving.ok());
  EXPECT_TRUE(*moving);
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (*link->is_moving() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(*link->is_moving());
  EXPECT_LT(distance_mm(link->read_pose()->pose, target), 1e-3);
}

TEST(YaskawaHses, ThePositionerIsTheStationsAxisMovedAndReadInPulses) {
  Controller c = start_controller(fast_options(), true);
  auto link = link_to(c.emulator->endpoint(), 50, 2, 10, 1);
  ASSERT_TRUE(link->activate().ok());
  ASSERT_TRUE(link->has_positioner());
  auto zero = link->read_axis();
  ASSERT_TRUE(zero.ok()) << zero.error().what();
  EXPECT_EQ(zero->angle_deg, 0);
  ASSERT_TRUE(link->move_axis(-12.5, 90).ok());  // 100 %: 0.14 s
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  for (;;) {
    auto moving = link->axis_moving();
    ASSERT_TRUE(moving.ok()) << moving.error().what();
    if (!*moving || std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_FALSE(link->axis_moving().value());
  EXPECT_DOUBLE_EQ(link->read_axis()->angle_deg, -12.5);
  EXPECT_DOUBLE_EQ(c.station->measured_deg(), -12.5);
  // Stopped short of its target, it is not moving.
  ASSERT_TRUE(link->move_axis(45, 45).ok());
  std::this_thread::sleep_for(100ms);
  ASSERT_TRUE(link->stop_axis().ok());
  EXPECT_FALSE(link->axis_moving().value());
  EXPECT_LT(link->read_axis()->angle_deg, 45);
  // The stop forgot the target: an arm move afterwards is not taken for the axis's.
  Pose up = link->read_pose()->pose;
  up.translation().z() += 20;
  ASSERT_TRUE(link->move_linear(up, 100).ok());
  EXPECT_TRUE(link->is_moving().value());
  EXPECT_FALSE(link->axis_moving().value());
  const Status fast = link->move_axis(0, 91);
  ASSERT_FALSE(fast.ok());
  EXPECT_NE(fast.error().message.find("station_full_speed_deg_s"), std::string::npos);
}

TEST(YaskawaHses, WithoutAStationThereIsNoPositioner) {
  Controller c = start_controller(fast_options(), true);
  auto link = link_to(c.emulator->endpoint());
  ASSERT_TRUE(link->activate().ok());
  EXPECT_FALSE(link->has_positioner());
  // Told of a station the controller lacks, the link's axis reads are refused by it.
  Controller plain = start_controller();
  auto wrong = link_to(plain.emulator->endpoint(), 50, 2, 10, 1);
  ASSERT_TRUE(wrong->activate().ok());
  auto read = wrong->read_axis();
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.error().message.find("A001"), std::string::npos) << read.error().message;
}

TEST(YaskawaHses, RefusesASpeedAboveItsLimitWithoutSendingIt) {
  Controller c = start_controller();
  auto link = link_to(c.emulator->endpoint());
  ASSERT_TRUE(link->activate().ok());
  const auto sent = c.emulator->counters().requests;
  const Status s = link->move_linear(link->read_pose()->pose, 1000);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("max_speed_mm_s"), std::string::npos);
  EXPECT_EQ(c.emulator->counters().requests, sent + 1);  // the pose read only
}

TEST(YaskawaHses, StopHoldsARunningMove) {
  Controller c = start_controller();
  auto link = link_to(c.emulator->endpoint());
  ASSERT_TRUE(link->activate().ok());
  Pose target = link->read_pose()->pose;
  target.translation().y() += 100;
  ASSERT_TRUE(link->move_linear(target, 50).ok());
  std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(link->stop().ok());
  EXPECT_FALSE(*link->is_moving());
  EXPECT_GT(distance_mm(link->read_pose()->pose, target), 50);
}

TEST(YaskawaHses, WritesAndReadsBackVariablesAndPositionVariables) {
  Controller c = start_controller();
  auto link = link_to(c.emulator->endpoint());
  ASSERT_TRUE(link->activate().ok());
  auto* variables = link->capability<Variables>();
  ASSERT_NE(variables, nullptr);
  ASSERT_TRUE(variables->write_variable(VariableKind::double_integer, 7, -123456).ok());
  EXPECT_EQ(*variables->read_variable(VariableKind::double_integer, 7), -123456);
  ASSERT_TRUE(variables->write_variable(VariableKind::real, 3, 2.5).ok());
  EXPECT_EQ(*variables->read_variable(VariableKind::real, 3), 2.5);
  EXPECT_FALSE(variables->write_variable(VariableKind::byte, 1, 300).ok());  // never wrapped
  EXPECT_FALSE(variables->write_variable(VariableKind::integer, 1, 1.5).ok());
  const Pose p = pose_from_yaskawa({600.125, -20.5, 310.0, 180, 0.5, 12.25});
  ASSERT_TRUE(variables->write_position_variable(12, p).ok());
  auto back = variables->read_position_variable(12);
  ASSERT_TRUE(back.ok()) << back.error().what();
  EXPECT_LT(distance_mm(*back, p), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(back->linear().transpose() * p.linear()).angle(), 1e-5);
}

TEST(YaskawaHses, PathCorrectionWritesTheShiftVariableAndTheArmFollowsIt) {
  Controller c = start_controller();  // the emulator's shift variable: P010
  auto link = link_to(c.emulator->endpoint());
  ASSERT_TRUE(link->activate().ok());
  ASSERT_TRUE(link->has_path_correction());
  const Pose before = c.arm->measured_pose();
  ASSERT_TRUE(link->set_path_offset({0.25, -1.5, 0.75}, 30ms).ok());
  std::this_thread::sleep_for(20ms);  // the arm's 4 ms interpolation cycle
  EXPECT_LT((c.arm->measured_pose().translation() - before.translation() -
             Eigen::Vector3d(0.25, -1.5, 0.75))
                .norm(),
            1e-6);
  // The shift is an ordinary P variable on the controller: a base-frame position.
  auto shift = link->capability<Variables>()->read_position_variable(10);
  ASSERT_TRUE(shift.ok()) << shift.error().what();
  EXPECT_LT((shift->translation() - Eigen::Vector3d(0.25, -1.5, 0.75)).norm(), 1e-3);
  const Status beyond = link->set_path_offset({12, 0, 0}, 0ms);
  ASSERT_FALSE(beyond.ok());
  EXPECT_NE(beyond.error().message.find("max_path_offset_mm"), std::string::npos);
  // Without a shift variable the link offers no path correction.
  auto plain = link_to(c.emulator->endpoint(), 50, 2, -1);
  EXPECT_FALSE(plain->has_path_correction());
}

TEST(YaskawaHses, SelectsAndStartsAJobAndNamesTheControllersRefusal) {
  Controller c = start_controller();
  auto link = link_to(c.emulator->endpoint());
  ASSERT_TRUE(link->activate().ok());
  auto* jobs = link->capability<Jobs>();
  ASSERT_NE(jobs, nullptr);
  const Status missing = jobs->select_job("NO-SUCH-JOB", 0);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("4040"), std::string::npos) << missing.error().message;
  ASSERT_TRUE(jobs->select_job("TEST", 0).ok());
  EXPECT_TRUE(jobs->start_job().ok());
}

TEST(YaskawaHses, APoseStreamWithTenPercentLossStaysAliveWithItsGapsCounted) {
  EmulatorOptions lossy = fast_options();
  lossy.packet_loss = 0.1;
  lossy.seed = 3;
  Controller c = start_controller(lossy);
  auto link = link_to(c.emulator->endpoint(), /*timeout_ms=*/10, /*retries=*/5);
  ASSERT_TRUE(link->activate().ok());  // reads are retried; stream samples are not
  auto* stream = link->capability<PoseStream>();
  ASSERT_NE(stream, nullptr);
  ASSERT_TRUE(stream->start_streaming(200).ok());
  std::this_thread::sleep_for(600ms);
  ASSERT_TRUE(stream->stop_streaming().ok());
  const PoseStreamStats stats = stream->stream_stats();
  EXPECT_GT(stats.samples, 50u);
  EXPECT_GT(stats.missed, 0u);
  EXPECT_LT(double(stats.missed), 0.3 * double(stats.samples + stats.missed));
  EXPECT_GE(stats.largest_gap, 9ms);  // at least one period missing
  // Between samples the stream interpolates; it is the arm's (still) pose.
  auto pose = stream->streamed_pose_at(system_clock().now() - 300ms);
  if (pose) {
    EXPECT_LT(distance_mm(*pose, c.arm->measured_pose()), 1e-3);
  }
}

TEST(YaskawaHses, SurvivesAControllerRestart) {
  Controller c = start_controller();
  const Endpoint at = c.emulator->endpoint();
  auto link = link_to(at, 20, 1);
  ASSERT_TRUE(link->activate().ok());
  ASSERT_TRUE(link->read_pose().ok());
  c.emulator.reset();  // the controller goes away
  auto lost = link->read_pose();
  ASSERT_FALSE(lost.ok());
  EXPECT_EQ(lost.error().code, ErrorCode::timeout);
  auto again = ControllerEmulator::start(fast_options(at.port), *c.arm);
  ASSERT_TRUE(again.ok()) << again.error().what();
  EXPECT_TRUE(link->read_pose().ok());
}

TEST(YaskawaHses, ALinkLostDuringMotionHoldsRefusesMotionAndTellsTheCaller) {
  Controller c = start_controller();
  auto link = link_to(c.emulator->endpoint(), 20, 1);
  ASSERT_TRUE(link->activate().ok());
  Pose target = link->read_pose()->pose;
  target.translation().x() += 100;
  ASSERT_TRUE(link->move_linear(target, 20).ok());
  c.emulator.reset();  // the link is lost mid-move
  auto moving = link->is_moving();
  ASSERT_FALSE(moving.ok());
  EXPECT_EQ(moving.error().code, ErrorCode::unavailable);
  EXPECT_NE(moving.error().message.find("hold"), std::string::npos) << moving.error().message;
  const Status refused = link->move_linear(target, 20);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::unavailable);
}

TEST(YaskawaHses, ActivationWithoutAControllerSaysWhatToCheck) {
  auto free = UdpSocket::bind({0x7F000001, 0});  // a port no controller answers on
  ASSERT_TRUE(free.ok());
  auto link = link_to(free->local(), 10, 0);
  const Status s = link->activate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("HSES enabled"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace seamtrack::yaskawa
