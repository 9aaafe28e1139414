#include "simulated_arm.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "seamtrack/options.hpp"

namespace seamtrack::sim {
namespace {

constexpr double kRad = std::numbers::pi / 180.0;

// A small rigid displacement: Gaussian translation (sigma_mm per axis) and rotation vector.
Pose random_displacement(std::mt19937_64& rng, double sigma_mm, double sigma_deg) {
  std::normal_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d dp(unit(rng), unit(rng), unit(rng));
  const Eigen::Vector3d dr(unit(rng), unit(rng), unit(rng));
  Pose d = Pose::Identity();
  d.translation() = sigma_mm * dp;
  const Eigen::Vector3d w = sigma_deg * kRad * dr;
  if (w.norm() > 0) d.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  return d;
}

// A move's speed profile in fractions of the move (see SimulatedArm::move_duration_s).
struct Profile {
  double duration_s = 0;
  double rate = 0;               // cruise, 1/s
  double ramp_s = 0;             // each ramp; 0 for constant speed
  double ramp_acceleration = 0;  // 1/s²
};

Profile profile_of(const SimulatedArmOptions& o, double distance_mm, double rotation_rad,
                   double speed_mm_s) {
  const double cruise_s =
      std::max(distance_mm / speed_mm_s, rotation_rad / (o.max_rotation_speed_deg_s * kRad));
  Profile p;
  if (!(cruise_s > 0)) return p;
  p.rate = 1 / cruise_s;
  p.duration_s = cruise_s;
  if (o.acceleration_mm_s2 <= 0) return p;
  // Each ramp takes as long as reaching the commanded speed at the acceleration; the ramps
  // together cover rate × ramp of the move, which must not exceed all of it.
  const double ramp_s = speed_mm_s / o.acceleration_mm_s2;
  p.ramp_acceleration = p.rate / ramp_s;
  if (ramp_s <= cruise_s) {
    p.ramp_s = ramp_s;
    p.duration_s = cruise_s + ramp_s;
  } else {  // a triangle: half of the move accelerating, half decelerating
    p.duration_s = 2 * std::sqrt(cruise_s * ramp_s);
    p.ramp_s = p.duration_s / 2;
  }
  return p;
}

}  // namespace

Status SimulatedArmOptions::validate() const {
  OptionChecker check("SimulatedArmOptions");
  for (std::size_t i = 0; i < home.size(); ++i)
    check.require(std::isfinite(home[i]), fmt::format("home[{}]", i), home[i], "must be finite");
  check.positive("max_speed_mm_s", max_speed_mm_s);
  check.positive("max_rotation_speed_deg_s", max_rotation_speed_deg_s);
  check.non_negative("acceleration_mm_s2", acceleration_mm_s2);
  check.non_negative("repeatability_mm", repeatability_mm);
  check.non_negative("repeatability_deg", repeatability_deg);
  check.non_negative("pose_error_mm", pose_error_mm);
  check.non_negative("pose_error_deg", pose_error_deg);
  check.non_negative("interpolation_cycle_ms", interpolation_cycle_ms);
  return check.status();
}

SimulatedArm::SimulatedArm(const SimulatedArmOptions& options, Timestamp now)
    : options_(options),
      t0_(now),
      t1_(now),
      rng_(options.seed),
      move_rng_(options.seed ^ 0x6d6f76655f657272ULL) {
  const auto& h = options.home;
  start_ = target_ = pose_from_yaskawa({h[0], h[1], h[2], h[3], h[4], h[5]});
}

Status SimulatedArm::move_linear(const Pose& target, double speed_mm_s, Timestamp now) {
  if (!(speed_mm_s > 0) || speed_mm_s > options_.max_speed_mm_s)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("speed {} mm/s is outside (0, {}] mm/s", speed_mm_s, options_.max_speed_mm_s));
  if (is_moving(now))
    return make_error(ErrorCode::invalid_state,
                      "a move is still running; wait until is_moving() is false, or stop()");
  start_error_ = error_at(now);
  start_ = programmed_at(now);
  target_ = target;
  if (options_.pose_error_mm > 0 || options_.pose_error_deg > 0)
    target_error_ = random_displacement(move_rng_, options_.pose_error_mm, options_.pose_error_deg);
  const Profile p = profile_of(options_, translation_distance_mm(start_, target_),
                               rotation_distance_rad(start_, target_), speed_mm_s);
  duration_s_ = p.duration_s;
  rate_ = p.rate;
  ramp_s_ = p.ramp_s;
  ramp_acceleration_ = p.ramp_acceleration;
  t0_ = now;
  t1_ = now + Duration(static_cast<std::int64_t>(std::llround(p.duration_s * 1e9)));
  return {};
}

double SimulatedArm::move_duration_s(const SimulatedArmOptions& options, double distance_mm,
                                     double rotation_deg, double speed_mm_s) {
  return profile_of(options, distance_mm, rotation_deg * kRad, speed_mm_s).duration_s;
}

void SimulatedArm::stop(Timestamp now) {
  start_error_ = target_error_ = error_at(now);
  start_ = target_ = programmed_at(now);
  t0_ = t1_ = now;
}

void SimulatedArm::set_path_offset(const Eigen::Vector3d& offset_mm, Timestamp now) {
  const Timestamp effective = now + Duration(std::llround(options_.interpolation_cycle_ms * 1e6));
  while (!offsets_.empty() && offsets_.back().first >= effective) offsets_.pop_back();
  offsets_.emplace_back(effective, offset_mm);
  while (offsets_.size() > 2 && offsets_[1].first < effective - std::chrono::seconds(1))
    offsets_.pop_front();
}

Eigen::Vector3d SimulatedArm::path_offset_at(Timestamp t) const {
  for (auto it = offsets_.rbegin(); it != offsets_.rend(); ++it)
    if (it->first <= t) return it->second;
  return Eigen::Vector3d::Zero();
}

double SimulatedArm::progress(Timestamp t) const {
  if (t >= t1_) return 1;
  if (t <= t0_) return 0;
  if (ramp_s_ <= 0) return double((t - t0_).count()) / double((t1_ - t0_).count());
  const double s = double((t - t0_).count()) * 1e-9;
  const double to_end = duration_s_ - s;
  if (s < ramp_s_) return 0.5 * ramp_acceleration_ * s * s;
  if (to_end < ramp_s_) return std::max(0.0, 1 - 0.5 * ramp_acceleration_ * to_end * to_end);
  return 0.5 * ramp_acceleration_ * ramp_s_ * ramp_s_ + rate_ * (s - ramp_s_);
}

Pose SimulatedArm::programmed_at(Timestamp t) const {
  return interpolate(start_, target_, progress(t));
}

Pose SimulatedArm::nominal_at(Timestamp t) const {
  Pose p = programmed_at(t);
  p.translation() += path_offset_at(t);
  return p;
}

Pose SimulatedArm::error_at(Timestamp t) const {
  return interpolate(start_error_, target_error_, progress(t));
}

Pose SimulatedArm::true_at(Timestamp t) const {
  return nominal_at(t) * error_at(t);
}

Pose SimulatedArm::measured_at(Timestamp t) {
  const Pose noise =
      random_displacement(rng_, options_.repeatability_mm, options_.repeatability_deg);
  Pose pose = nominal_at(t);
  pose.translation() += noise.translation();
  pose.linear() = pose.linear() * noise.linear();
  return pose;
}

}  // namespace seamtrack::sim
