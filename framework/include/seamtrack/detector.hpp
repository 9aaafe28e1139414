// Detector plugins turn a scan (profiles with the robot pose at each trigger) into features: cone
// centres, seam edge points, groove corners.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/component.hpp"
#include "seamtrack/model.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/profile.hpp"

namespace seamtrack {

struct Scan {
  std::vector<Profile> profiles;
  // Empty, or the flange pose in the base frame at each profile's trigger time (same length).
  std::vector<TimedPose> poses;
  // The measurement-model parameters the profiles' sensor points were computed with, when known:
  // for detectors that need base-frame points (through the hand-eye) or the image position of a
  // 3D feature (through the inverse model).
  std::optional<model::Parameters> parameters;
};

struct Feature {
  std::string type;               // e.g. "cone-centre", "lap-edge"
  std::size_t profile_index = 0;  // the profile it was found in (or the first of several)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      // mm, in the frame the detector documents
  double confidence = 0;                                // 0 (guess) .. 1 (certain)
  std::map<std::string, double, std::less<>> measures;  // named values with units in their names
};

struct Detection {
  std::vector<Feature> features;
  std::string message;  // what was found or why not, for the log and the report
};

class Detector : public Component {
 public:
  static constexpr Kind kind = Kind::detector;

  // States: active. Thread: any, one call at a time. A scan without the expected feature is not an
  // error: it returns an empty Detection with a message.
  virtual Result<Detection> detect(const Scan& scan) = 0;
};

}  // namespace seamtrack
