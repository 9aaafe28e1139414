// Capability of a robot link: real-time path correction, for a seam tracker. The host sets an
// absolute offset of the flange from the programmed path (base frame); the controller adds it to
// the running move at its next interpolation cycle and keeps it until it is changed or cleared.
// Absolute, not incremental: a lost or repeated command cannot accumulate (KUKA RSI's "absolute"
// mode, ABB's optical-tracking offsets).
#pragma once

#include <cstdint>
#include <string_view>

#include <fmt/format.h>
#include <Eigen/Core>

#include "seamtrack/error.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack {

struct PathOffsetState {
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();  // what the controller applies now
  Duration data_age{0};  // the age the host gave with it: trigger of its profile to the command
  std::uint64_t commands = 0;  // offsets accepted since the link was activated

  // What an implementation does once the controller has accepted an offset.
  void record(const Eigen::Vector3d& accepted_mm, Duration age) {
    offset_mm = accepted_mm;
    data_age = age;
    ++commands;
  }
};

class PathCorrection {
 public:
  static constexpr std::string_view capability_id = "seamtrack.path-correction.v1";
  virtual ~PathCorrection() = default;

  // Moves the path by `offset_mm` (base frame) from the programmed one. `data_age` is how old the
  // measurement behind it is, for the controller's log and latency compensation. A link refuses
  // (invalid_argument) an offset beyond its own limit instead of clamping it: the tracker limits.
  virtual Status set_path_offset(const Eigen::Vector3d& offset_mm, Duration data_age) = 0;
  // Back to the programmed path.
  virtual Status clear_path_offset() = 0;
  [[nodiscard]] virtual PathOffsetState path_offset() const = 0;
};

// For implementations of set_path_offset: ok, or invalid_argument for an offset that is not
// finite or is beyond ±limit_mm on an axis (the message names the link's parameter).
inline Status check_path_offset(const Eigen::Vector3d& offset_mm, double limit_mm,
                                std::string_view limit_parameter) {
  if (!offset_mm.allFinite())
    return make_error(ErrorCode::invalid_argument, "the path offset is not finite");
  if (offset_mm.cwiseAbs().maxCoeff() > limit_mm)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("path offset [{:.3f}, {:.3f}, {:.3f}] mm is beyond ±{} mm ({})", offset_mm.x(),
                    offset_mm.y(), offset_mm.z(), limit_mm, limit_parameter));
  return {};
}

}  // namespace seamtrack
