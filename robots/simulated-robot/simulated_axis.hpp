// The motion model of a positioner axis (a pipe rotator, a turning table) beside the simulated
// arm: absolute moves at a commanded constant speed, a true angle and a reported one with
// Gaussian noise; deterministic for a seed. Used by the simulated-robot plugin and by the Yaskawa
// controller emulator's station axis.
#pragma once

#include <cstdint>
#include <random>

#include "seamtrack/error.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack::sim {

struct SimulatedAxisOptions {
  double max_speed_deg_s = 90.0;  // fastest move an axis command may ask for
  double repeatability_deg = 0;   // sigma of the noise of each reported angle
  std::uint64_t seed = 1;

  [[nodiscard]] Status validate() const;
};

class SimulatedAxis {
 public:
  // `options` must validate. The axis starts at 0 degrees, standing still.
  SimulatedAxis(const SimulatedAxisOptions& options, Timestamp now);

  // Starts a move from where the axis is to `target_deg` at `speed_deg_s`. Refused while a move
  // runs, for a speed outside (0, max_speed_deg_s] and for a target that is not finite.
  Status move(double target_deg, double speed_deg_s, Timestamp now);
  [[nodiscard]] bool is_moving(Timestamp now) const { return now < t1_; }
  // Freezes at the angle of `now`.
  void stop(Timestamp now);

  // Where the axis is at t (no positioning error: the axis's encoder is its truth).
  [[nodiscard]] double true_at(Timestamp t) const;
  // true_at(t) with the report noise (advances the noise generator).
  double measured_at(Timestamp t);

 private:
  SimulatedAxisOptions options_;
  double start_deg_ = 0, target_deg_ = 0;
  Timestamp t0_, t1_;
  std::mt19937_64 rng_;
};

}  // namespace seamtrack::sim
