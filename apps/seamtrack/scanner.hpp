// Scanning: drive the robot along a straight pass while the sensor streams profiles, and give each
// profile the flange pose at its trigger time (from the robot's pose stream, through a
// PoseBuffer). Shared by `scan` and, later, `calibrate` and `validate`.
#pragma once

#include <functional>
#include <vector>

#include "cell_session.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/profile.hpp"

namespace seamtrack::cli {

// Waits on the cell's clock (5 ms steps, calling `each_tick` after each) until the robot stands
// still; a move that does not end within `limit` is stopped and is a timeout.
Status wait_until_still(host::RobotLinkInstance& robot, Clock& clock, Duration limit,
                        const std::function<void()>& each_tick = {});

struct PlannedPass {
  Pose flange_from, flange_to;  // base frame
  double speed_mm_s = 30;
  // Each profile's pose from a local fit through the pose samples within this of its trigger
  // time (0: interpolated between its two neighbours).
  Duration pose_smoothing = Duration::zero();
};

// The flange poses that put the sensor frame at `sensor_from` and `sensor_to` (base frame), with
// `run_up_mm` added at both ends along the travel so the whole pass is at constant speed.
PlannedPass plan_pass(const Pose& sensor_from, const Pose& sensor_to, const Pose& hand_eye,
                      double speed_mm_s, double run_up_mm = 2.0);

struct ScannedProfile {
  Profile profile;
  Pose flange = Pose::Identity();  // at the trigger time
};

struct PassScan {
  std::vector<ScannedProfile> profiles;
  std::size_t poses = 0;            // pose samples streamed
  std::size_t refused_samples = 0;  // samples not newer than the last (dropped, never reordered)
  std::size_t unresolved = 0;       // profiles dropped: no pose at their trigger time (a gap)
};

// Half-width of the local fit through the pose samples that gives each profile of a calibration
// pass its flange pose (PlannedPass::pose_smoothing, PoseBufferOptions::smoothing). At 30 mm/s it
// spans 3 mm of travel and about 20 samples either side, over which the constant-speed part of a
// linear move is a straight line.
inline constexpr Duration kCalibrationPoseSmoothing = std::chrono::milliseconds(100);

// Approaches the start at `approach_speed_mm_s`, then scans. Needs a sensor and a robot link with
// the motion capability.
Result<PassScan> scan_pass(CellSession& session, const PlannedPass& pass,
                           double approach_speed_mm_s = 150.0);

// A scan by the positioner: the arm holds the flange still while the positioner axis turns from
// `from_deg` to `to_deg` at `speed_deg_s` under the sensor.
struct PlannedTurn {
  Pose flange = Pose::Identity();  // base frame
  double from_deg = 0, to_deg = 360, speed_deg_s = 30;
};

struct TurnScan {
  std::vector<ScannedProfile> profiles;
  std::vector<double> axis_deg;  // per profile: the axis angle at its trigger time
  std::size_t unresolved = 0;    // profiles dropped: no pose or no angle at their trigger time
};

// Approaches: the arm to the flange pose at `approach_speed_mm_s`, then the axis to `from_deg`
// at `approach_speed_deg_s`; then turns, reading a profile, a pose and an axis angle
// at a time. Each profile gets its flange pose and axis angle interpolated at its trigger time
// (poses through a PoseBuffer, angles linearly between their samples). Needs a sensor and a
// robot link with the motion and positioner capabilities.
Result<TurnScan> scan_turn(CellSession& session, const PlannedTurn& turn,
                           double approach_speed_mm_s = 150.0, double approach_speed_deg_s = 60.0);

// Moves the positioner axis to `angle_deg` and waits until it stands still.
Status turn_axis_to(CellSession& session, double angle_deg, double speed_deg_s);

}  // namespace seamtrack::cli
