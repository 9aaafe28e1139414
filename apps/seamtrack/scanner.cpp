#include "scanner.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "seamtrack/pose_buffer.hpp"

namespace seamtrack::cli {
namespace {

Duration seconds(double s) {
  return Duration(static_cast<std::int64_t>(s * 1e9));
}

// Axis angles by time, interpolated linearly between samples no further apart than `max_gap`
// (the PoseBuffer's rule for poses); samples not newer than the last are dropped.
class AngleSamples {
 public:
  void push(const TimedAngle& a) {
    if (samples_.empty() || a.time > samples_.back().time) samples_.push_back(a);
  }
  [[nodiscard]] std::optional<double> at(Timestamp t, Duration max_gap) const {
    const auto after =
        std::lower_bound(samples_.begin(), samples_.end(), t,
                         [](const TimedAngle& a, Timestamp x) { return a.time < x; });
    if (after == samples_.end() || after == samples_.begin()) {
      if (after != samples_.end() && after->time == t) return after->angle_deg;
      return std::nullopt;
    }
    const TimedAngle& before = *(after - 1);
    const Duration span = after->time - before.time;
    if (span > max_gap) return std::nullopt;
    const double s = double((t - before.time).count()) / double(span.count());
    return before.angle_deg + s * (after->angle_deg - before.angle_deg);
  }

 private:
  std::vector<TimedAngle> samples_;
};

Status require_sensor_and_motion(CellSession& session) {
  if (!session.cell->sensor())
    return make_error(ErrorCode::invalid_argument, "the cell has no sensor: add a `sensor:` entry",
                      session.check.manifest.file.string());
  host::RobotLinkInstance& robot = session.cell->robot();
  if (!robot.has_motion())
    return make_error(ErrorCode::invalid_argument,
                      "the robot link cannot move (no motion capability)", robot.id());
  return {};
}

// Waits (5 ms steps on `clock`) until `moving` says no; past `limit`, calls `stop` and fails.
Status wait_while(const std::function<Result<bool>()>& moving, const std::function<void()>& stop,
                  Clock& clock, Duration limit, std::string_view what, const std::string& source,
                  const std::function<void()>& each_tick = {}) {
  const Timestamp deadline = clock.now() + limit;
  for (;;) {
    auto m = moving();
    if (!m) return m.error();
    if (!*m) return {};
    if (clock.now() > deadline) {
      stop();
      return make_error(ErrorCode::timeout, fmt::format("{} did not end in time", what), source);
    }
    clock.sleep_for(std::chrono::milliseconds(5));
    if (each_tick) each_tick();
  }
}

}  // namespace

Status wait_until_still(host::RobotLinkInstance& robot, Clock& clock, Duration limit,
                        const std::function<void()>& each_tick) {
  return wait_while([&] { return robot.is_moving(); }, [&] { (void)robot.stop(); }, clock, limit,
                    "the robot's move", robot.id(), each_tick);
}

namespace {

// Moves the flange to `target` and waits until it stands there.
Status approach(host::RobotLinkInstance& robot, Clock& clock, const Pose& target,
                double speed_mm_s) {
  auto here = robot.read_pose();
  if (!here) return here.error();
  const double distance_mm = translation_distance_mm(here->pose, target);
  if (Status s = robot.move_linear(target, speed_mm_s); !s) return s;
  return wait_until_still(robot, clock, seconds(2 * distance_mm / speed_mm_s + 5));
}

// One motion's profiles: two samples at rest, so that the first trigger has a sample on each
// side whatever the robot clock's offset; `start` the motion; then a profile and a sample at a
// time until `moving` says it has ended (past `limit`: `stop`, and a timeout naming `what`); a
// last sample after the end, so that the final triggers are inside the stream too. Profiles are
// resolved against the samples once the motion is over.
struct StreamedMotion {
  std::function<Status()> start;
  std::function<Result<bool>()> moving;
  std::function<void()> stop;
  Duration limit;
  std::string_view what;
};

Result<std::vector<Profile>> stream_profiles(CellSession& session,
                                             const std::function<Status()>& sample,
                                             const StreamedMotion& motion) {
  host::SensorInstance& sensor = *session.cell->sensor();
  Clock& clock = *session.clock;
  for (int i = 0; i < 2; ++i) {
    if (Status s = sample(); !s) return s.error();
    clock.sleep_for(std::chrono::milliseconds(20));
  }
  if (Status s = motion.start(); !s) return s.error();
  const Timestamp deadline = clock.now() + motion.limit;
  // Whatever fails while the motion runs stops it: nothing is left moving on an error.
  const auto failed = [&](Error e) {
    motion.stop();
    return e;
  };
  std::vector<Profile> profiles;
  for (;;) {
    auto profile = sensor.next_profile(std::chrono::seconds(1));
    if (!profile) return failed(profile.error());
    profiles.push_back(std::move(*profile));
    if (Status s = sample(); !s) return failed(s.error());
    auto moving = motion.moving();
    if (!moving) return failed(moving.error());
    if (!*moving) break;
    if (clock.now() > deadline)
      return failed(make_error(ErrorCode::timeout,
                               fmt::format("{} did not end in time", motion.what),
                               session.cell->robot().id()));
  }
  clock.sleep_for(std::chrono::milliseconds(20));
  if (Status s = sample(); !s) return s.error();
  return profiles;
}

}  // namespace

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
  if (Status s = require_sensor_and_motion(session); !s) return s.error();
  host::RobotLinkInstance& robot = session.cell->robot();
  Clock& clock = *session.clock;

  if (Status s = approach(robot, clock, pass.flange_from, approach_speed_mm_s); !s)
    return s.error();

  PoseBufferOptions buffer_options;
  buffer_options.capacity = 1 << 20;
  // A pass is resolved after it ended, so each profile's pose can be fitted through the samples
  // on both sides of it (docs/calibration.md, "What the hold-out error is made of").
  buffer_options.smoothing = pass.pose_smoothing;
  PoseBuffer buffer(buffer_options);
  PassScan scan;
  auto sample = [&]() -> Status {
    auto pose = robot.read_pose();
    if (!pose) return pose.error();
    ++scan.poses;
    if (!buffer.push(*pose)) ++scan.refused_samples;
    return {};
  };
  const double length_mm = translation_distance_mm(pass.flange_from, pass.flange_to);
  auto profiles =
      stream_profiles(session, sample,
                      {[&] { return robot.move_linear(pass.flange_to, pass.speed_mm_s); },
                       [&] { return robot.is_moving(); }, [&] { (void)robot.stop(); },
                       seconds(2 * length_mm / pass.speed_mm_s + 5), "the pass"});
  if (!profiles) return profiles.error();

  scan.profiles.reserve(profiles->size());
  for (Profile& p : *profiles) {
    auto flange = buffer.pose_at(p.trigger_time);
    if (!flange) {
      ++scan.unresolved;
      continue;
    }
    scan.profiles.push_back({std::move(p), *flange});
  }
  return scan;
}

Status turn_axis_to(CellSession& session, double angle_deg, double speed_deg_s) {
  host::RobotLinkInstance& robot = session.cell->robot();
  auto here = robot.read_axis();
  if (!here) return here.error();
  if (Status s = robot.move_axis(angle_deg, speed_deg_s); !s) return s;
  return wait_while([&] { return robot.axis_moving(); }, [&] { (void)robot.stop_axis(); },
                    *session.clock,
                    seconds(2 * std::abs(angle_deg - here->angle_deg) / speed_deg_s + 5),
                    "the positioner's move", robot.id());
}

Result<TurnScan> scan_turn(CellSession& session, const PlannedTurn& turn,
                           double approach_speed_mm_s, double approach_speed_deg_s) {
  if (Status s = require_sensor_and_motion(session); !s) return s.error();
  host::RobotLinkInstance& robot = session.cell->robot();
  if (!robot.has_positioner())
    return make_error(ErrorCode::invalid_argument,
                      "the robot link has no positioner (capability seamtrack.positioner.v1)",
                      robot.id());
  Clock& clock = *session.clock;

  // The arm to its still pose, then the axis to the start of the turn: one move at a time, as
  // a controller may refuse a move of one group while the other moves.
  if (Status s = approach(robot, clock, turn.flange, approach_speed_mm_s); !s) return s.error();
  if (Status s = turn_axis_to(session, turn.from_deg, approach_speed_deg_s); !s) return s.error();

  PoseBufferOptions buffer_options;
  buffer_options.capacity = 1 << 20;
  PoseBuffer poses(buffer_options);
  AngleSamples angles;
  auto sample = [&]() -> Status {
    auto pose = robot.read_pose();
    if (!pose) return pose.error();
    (void)poses.push(*pose);  // a sample not newer than the last is dropped, never reordered
    auto angle = robot.read_axis();
    if (!angle) return angle.error();
    angles.push(*angle);
    return {};
  };
  auto profiles =
      stream_profiles(session, sample,
                      {[&] { return robot.move_axis(turn.to_deg, turn.speed_deg_s); },
                       [&] { return robot.axis_moving(); }, [&] { (void)robot.stop_axis(); },
                       seconds(2 * std::abs(turn.to_deg - turn.from_deg) / turn.speed_deg_s + 5),
                       "the positioner's turn"});
  if (!profiles) return profiles.error();

  TurnScan scan;
  scan.profiles.reserve(profiles->size());
  for (Profile& p : *profiles) {
    auto flange = poses.pose_at(p.trigger_time);
    // The angles are on the robot's clock, as the poses: the same offset applies.
    auto angle = angles.at(p.trigger_time - buffer_options.time_offset, buffer_options.max_gap);
    if (!flange || !angle) {
      ++scan.unresolved;
      continue;
    }
    scan.profiles.push_back({std::move(p), *flange});
    scan.axis_deg.push_back(*angle);
  }
  return scan;
}

}  // namespace seamtrack::cli
