#include "scanner.hpp"

#include "seamtrack/pose_buffer.hpp"

namespace seamtrack::cli {
namespace {

Duration seconds(double s) {
  return Duration(static_cast<std::int64_t>(s * 1e9));
}

}  // namespace

Status wait_until_still(host::RobotLinkInstance& robot, Clock& clock, Duration limit,
                        const std::function<void()>& each_tick) {
  const Timestamp deadline = clock.now() + limit;
  for (;;) {
    auto moving = robot.is_moving();
    if (!moving) return moving.error();
    if (!*moving) return {};
    if (clock.now() > deadline) {
      (void)robot.stop();
      return make_error(ErrorCode::timeout, "the robot did not arrive in time", robot.id());
    }
    clock.sleep_for(std::chrono::milliseconds(5));
    if (each_tick) each_tick();
  }
}

PlannedPass plan_pass(const Pose& sensor_from, const Pose& sensor_to, const Pose& hand_eye,
                      double speed_mm_s, double run_up_mm) {
  Eigen::Vector3d travel = sensor_to.translation() - sensor_from.translation();
  if (travel.norm() > 0) travel.normalize();
  Pose from = sensor_from, to = sensor_to;
  from.translation() -= run_up_mm * travel;
  to.translation() += run_up_mm * travel;
  const Pose eye_inverse = hand_eye.inverse();
  return {from * eye_inverse, to * eye_inverse, speed_mm_s};
}

Result<PassScan> scan_pass(CellSession& session, const PlannedPass& pass,
                           double approach_speed_mm_s) {
  host::RobotLinkInstance& robot = session.cell->robot();
  host::SensorInstance* sensor = session.cell->sensor();
  if (!sensor)
    return make_error(ErrorCode::invalid_argument, "the cell has no sensor: add a `sensor:` entry",
                      session.check.manifest.file.string());
  if (!robot.has_motion())
    return make_error(ErrorCode::invalid_argument,
                      "the robot link cannot move (no motion capability)", robot.id());
  Clock& clock = *session.clock;

  auto here = robot.read_pose();
  if (!here) return here.error();
  const double approach_mm = translation_distance_mm(here->pose, pass.flange_from);
  if (Status s = robot.move_linear(pass.flange_from, approach_speed_mm_s); !s) return s.error();
  if (Status s = wait_until_still(robot, clock, seconds(2 * approach_mm / approach_speed_mm_s + 5));
      !s)
    return s.error();

  // Stream: one pose sample per profile, read right after it; profiles are resolved against the
  // buffer once the pass is over, so every trigger has samples on both sides.
  PoseBufferOptions buffer_options;
  buffer_options.capacity = 1 << 20;
  PoseBuffer buffer(buffer_options);
  PassScan scan;
  std::vector<Profile> profiles;
  auto sample = [&]() -> Status {
    auto pose = robot.read_pose();
    if (!pose) return pose.error();
    ++scan.poses;
    if (!buffer.push(*pose)) ++scan.refused_samples;
    return {};
  };
  // Two samples at rest before the move, so that the first trigger has a sample on each side
  // whatever the robot clock's offset.
  for (int i = 0; i < 2; ++i) {
    if (Status s = sample(); !s) return s.error();
    clock.sleep_for(std::chrono::milliseconds(20));
  }
  if (Status s = robot.move_linear(pass.flange_to, pass.speed_mm_s); !s) return s.error();
  const double length_mm = translation_distance_mm(pass.flange_from, pass.flange_to);
  const Timestamp deadline = clock.now() + seconds(2 * length_mm / pass.speed_mm_s + 5);
  for (;;) {
    auto profile = sensor->next_profile(std::chrono::seconds(1));
    if (!profile) return profile.error();
    profiles.push_back(std::move(*profile));
    if (Status s = sample(); !s) return s.error();
    auto moving = robot.is_moving();
    if (!moving) return moving.error();
    if (!*moving) break;
    if (clock.now() > deadline) {
      (void)robot.stop();
      return make_error(ErrorCode::timeout, "the pass did not end in time", robot.id());
    }
  }
  // A last sample after the end, so that the final triggers are inside the stream.
  clock.sleep_for(std::chrono::milliseconds(20));
  if (Status s = sample(); !s) return s.error();

  scan.profiles.reserve(profiles.size());
  for (Profile& p : profiles) {
    auto flange = buffer.pose_at(p.trigger_time);
    if (!flange) {
      ++scan.unresolved;
      continue;
    }
    scan.profiles.push_back({std::move(p), *flange});
  }
  return scan;
}

}  // namespace seamtrack::cli
