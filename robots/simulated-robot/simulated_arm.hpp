// The motion model behind the simulated-robot plugin, apart from the plugin boundary so that it can
// be unit-tested with an explicit clock: straight-line moves at a commanded speed (translation
// lerp, rotation slerp; a move lasts as long as the slower of the two) and measured poses with
// Gaussian repeatability noise, deterministic for a seed.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack::sim {

struct SimulatedArmOptions {
  // Start pose of the flange in the base frame: X, Y, Z (mm), Rx, Ry, Rz (deg), R = Rz*Ry*Rx.
  std::array<double, 6> home = {0.0, 0.0, 400.0, 180.0, 0.0, 0.0};
  double max_speed_mm_s = 250.0;           // fastest linear speed a move may command
  double max_rotation_speed_deg_s = 90.0;  // fastest reorientation
  double repeatability_mm = 0.02;          // sigma of the position noise, per axis
  double repeatability_deg = 0.002;        // sigma of the orientation noise, per axis
  std::uint64_t seed = 1;                  // noise generator seed

  [[nodiscard]] Status validate() const;
};

class SimulatedArm {
 public:
  // `options` must validate.
  SimulatedArm(const SimulatedArmOptions& options, Timestamp now);

  // Starts a move from the current nominal pose. Refused while a move runs or for a speed outside
  // (0, max_speed_mm_s].
  Status move_linear(const Pose& target, double speed_mm_s, Timestamp now);
  [[nodiscard]] bool is_moving(Timestamp now) const { return now < t1_; }
  // Freezes at the nominal pose of `now`.
  void stop(Timestamp now);

  // Noise-free pose at time t.
  [[nodiscard]] Pose nominal_at(Timestamp t) const;
  // nominal_at(t) disturbed by the repeatability noise (advances the noise generator).
  Pose measured_at(Timestamp t);

 private:
  SimulatedArmOptions options_;
  Pose start_ = Pose::Identity();
  Pose target_ = Pose::Identity();
  Timestamp t0_, t1_;
  std::mt19937_64 rng_;
};

}  // namespace seamtrack::sim
