// Capability of a robot link: commanded motion. Only reachable while the link is active.
#pragma once

#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"

namespace seamtrack {

class Motion {
 public:
  static constexpr std::string_view capability_id = "seamtrack.motion.v1";
  virtual ~Motion() = default;

  // Starts a straight-line move of the flange to `target` (base frame) at `speed_mm_s`, returning
  // once the controller has accepted it. A new move while one runs is refused.
  virtual Status move_linear(const Pose& target, double speed_mm_s) = 0;
  // Whether the last accepted move is still running.
  virtual Result<bool> is_moving() = 0;
  // Decelerates to a standstill and drops the current move.
  virtual Status stop() = 0;
};

}  // namespace seamtrack
