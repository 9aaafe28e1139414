// Capability of a sensor: the state of its hardware, for the operator and the job log. A real
// head is a camera, a laser and a trigger: frames can be lost on the way, the head can overheat or
// go silent. Every number counts since the sensor was activated.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace seamtrack {

struct SensorHealthReport {
  std::uint64_t triggers = 0;        // exposures fired
  std::uint64_t frames = 0;          // frames received and turned into profiles
  std::uint64_t dropped_frames = 0;  // triggered frames that never arrived (their poses discarded)
  std::uint64_t incomplete_frames = 0;  // frames that arrived damaged (dropped as well)
  std::uint64_t missed_edges = 0;       // trigger edges the input did not see
  bool laser_on = false;
  std::string head_state;  // "operational", "pre-operational", "stopped", "error", "-" (none)
  double head_temperature_c = std::numeric_limits<double>::quiet_NaN();
  std::string error;  // why the sensor is in its error state; empty when it is not
};

class SensorHealth {
 public:
  static constexpr std::string_view capability_id = "seamtrack.sensor-health.v1";
  virtual ~SensorHealth() = default;

  // A snapshot; safe to call from any thread while the sensor runs.
  [[nodiscard]] virtual SensorHealthReport health() const = 0;
};

}  // namespace seamtrack
