// Robot-link plugins connect seamtrack to a robot controller. The base interface only reads poses;
// motion and the rest are capabilities (see seamtrack/capabilities/).
#pragma once

#include "seamtrack/component.hpp"
#include "seamtrack/pose.hpp"

namespace seamtrack {

class RobotLink : public Component {
 public:
  static constexpr Kind kind = Kind::robot_link;

  // The flange (tool0) pose in the robot base frame and the CLOCK_MONOTONIC time it was valid at.
  // States: inactive, active. Thread: any, one call at a time. Budget: one controller round trip.
  virtual Result<TimedPose> read_pose() = 0;
};

}  // namespace seamtrack
