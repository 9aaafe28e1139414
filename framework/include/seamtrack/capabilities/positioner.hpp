// Capability of a robot link: one positioner axis (a turning table or a pipe rotator) that the
// controller drives beside the arm, such as a Yaskawa station S1. The angle is the axis's own,
// degrees from its zero; its time stamps are on the same clock as the link's poses, so that a
// profile's axis angle is found at its trigger time like its flange pose. Since API 2.
#pragma once

#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack {

struct TimedAngle {
  Timestamp time;  // when the controller measured it (the clock of read_pose())
  double angle_deg = 0;
};

class Positioner {
 public:
  static constexpr std::string_view capability_id = "seamtrack.positioner.v1";
  virtual ~Positioner() = default;

  // Starts a move of the axis to the absolute `angle_deg` at `speed_deg_s`, returning once the
  // controller has accepted it. A new axis move while one runs is refused. Whether the arm may
  // move at the same time is the link's: a controller may take one move at a time of either
  // (the Yaskawa link: 2050), and its stop may stop both; callers that need both move them one
  // after the other.
  virtual Status move_axis(double angle_deg, double speed_deg_s) = 0;
  // The axis angle as the controller measures it now, with its time stamp.
  virtual Result<TimedAngle> read_axis() = 0;
  // Whether the last accepted axis move is still running.
  virtual Result<bool> axis_moving() = 0;
  // Stops the axis where it is and drops its move (on some links, the arm's too).
  virtual Status stop_axis() = 0;
};

}  // namespace seamtrack
