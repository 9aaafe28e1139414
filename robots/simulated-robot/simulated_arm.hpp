// The motion model behind the simulated-robot plugin, apart from the plugin boundary so that it can
// be unit-tested with an explicit clock: straight-line moves at a commanded speed (translation
// lerp, rotation slerp; a move lasts as long as the slower of the two), optionally with a
// trapezoidal speed profile, measured poses with Gaussian repeatability noise, and a true pose
// with a positioning error per move; deterministic for a seed.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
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
  // 0: constant speed from start to end. > 0: a trapezoidal profile that accelerates at this rate
  // to the commanded speed, cruises and decelerates (a triangle when the move is too short to
  // reach the speed). The orientation follows the same fraction of the move, so its ramps last
  // as long (speed / acceleration at most).
  double acceleration_mm_s2 = 0;
  double repeatability_mm = 0.02;    // sigma of the noise of each reported pose, per axis
  double repeatability_deg = 0.002;  // ... of its orientation, per axis
  double pose_error_mm = 0;          // sigma of the true positioning error of each move, per axis
  double pose_error_deg = 0;         // ... of its orientation
  std::uint64_t seed = 1;            // noise generator seed
  // Path correction: an offset takes effect one interpolation cycle after its command.
  double interpolation_cycle_ms = 4.0;

  [[nodiscard]] Status validate() const;
};

class SimulatedArm {
 public:
  // `options` must validate.
  SimulatedArm(const SimulatedArmOptions& options, Timestamp now);

  // Starts a move from the current nominal pose. Refused while a move runs or for a speed outside
  // (0, max_speed_mm_s]. It lasts move_duration_s() seconds.
  Status move_linear(const Pose& target, double speed_mm_s, Timestamp now);
  [[nodiscard]] bool is_moving(Timestamp now) const { return now < t1_; }
  // Freezes at the nominal pose of `now` (at once: no deceleration).
  void stop(Timestamp now);

  // How long a move of `distance_mm` and `rotation_deg` at `speed_mm_s` lasts with `options`:
  // T = max(distance / speed, rotation / max rotation speed) at constant speed; with an
  // acceleration a and ramps of t = speed / a, T + t when the move reaches its speed
  // (T >= t), else 2·sqrt(T·t) (a triangle; 2·sqrt(distance / a) for a translation).
  static double move_duration_s(const SimulatedArmOptions& options, double distance_mm,
                                double rotation_deg, double speed_mm_s);

  // Path correction: from one interpolation cycle after `now` on, the flange is `offset_mm` (base
  // frame) away from the programmed path, until the next offset. Moves keep it: it is an offset
  // of the path, not a move.
  void set_path_offset(const Eigen::Vector3d& offset_mm, Timestamp now);
  [[nodiscard]] Eigen::Vector3d path_offset_at(Timestamp t) const;

  // The programmed path at time t: the move's interpolation, without the path offset.
  [[nodiscard]] Pose programmed_at(Timestamp t) const;
  // Noise-free pose at time t: the programmed path plus the path offset.
  [[nodiscard]] Pose nominal_at(Timestamp t) const;
  // nominal_at(t) disturbed by the repeatability noise (advances the noise generator): what the
  // controller reports.
  Pose measured_at(Timestamp t);
  // Where the flange really is: nominal_at(t) with the positioning error, which changes smoothly
  // from the last move's error to the current move's over the move.
  [[nodiscard]] Pose true_at(Timestamp t) const;

 private:
  [[nodiscard]] double progress(Timestamp t) const;  // 0..1 through the current move
  [[nodiscard]] Pose error_at(Timestamp t) const;

  SimulatedArmOptions options_;
  Pose start_ = Pose::Identity();
  Pose target_ = Pose::Identity();
  Pose start_error_ = Pose::Identity(), target_error_ = Pose::Identity();
  Timestamp t0_, t1_;
  // The current move's profile in fractions of the move: cruise rate (1/s), ramp duration (s)
  // and the ramps' acceleration (1/s²); ramp_s_ = 0 for constant speed.
  double duration_s_ = 0, rate_ = 0, ramp_s_ = 0, ramp_acceleration_ = 0;
  // Path offsets with the time each takes effect, oldest first; those older than a second before
  // the newest are forgotten (nothing asks about the pose that long ago).
  std::deque<std::pair<Timestamp, Eigen::Vector3d>> offsets_;
  std::mt19937_64 rng_;       // report noise
  std::mt19937_64 move_rng_;  // positioning errors: apart, so polling does not change the truth
};

}  // namespace seamtrack::sim
