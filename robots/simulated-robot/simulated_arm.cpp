#include "simulated_arm.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "seamtrack/options.hpp"

namespace seamtrack::sim {
namespace {
constexpr double kRad = std::numbers::pi / 180.0;
}

Status SimulatedArmOptions::validate() const {
  OptionChecker check("SimulatedArmOptions");
  for (std::size_t i = 0; i < home.size(); ++i)
    check.require(std::isfinite(home[i]), fmt::format("home[{}]", i), home[i], "must be finite");
  check.positive("max_speed_mm_s", max_speed_mm_s);
  check.positive("max_rotation_speed_deg_s", max_rotation_speed_deg_s);
  check.non_negative("repeatability_mm", repeatability_mm);
  check.non_negative("repeatability_deg", repeatability_deg);
  return check.status();
}

SimulatedArm::SimulatedArm(const SimulatedArmOptions& options, Timestamp now)
    : options_(options), t0_(now), t1_(now), rng_(options.seed) {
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
  start_ = nominal_at(now);
  target_ = target;
  const double seconds =
      std::max(translation_distance_mm(start_, target_) / speed_mm_s,
               rotation_distance_rad(start_, target_) / (options_.max_rotation_speed_deg_s * kRad));
  t0_ = now;
  t1_ = now + Duration(static_cast<std::int64_t>(std::llround(seconds * 1e9)));
  return {};
}

void SimulatedArm::stop(Timestamp now) {
  start_ = target_ = nominal_at(now);
  t0_ = t1_ = now;
}

Pose SimulatedArm::nominal_at(Timestamp t) const {
  if (t >= t1_) return target_;
  if (t <= t0_) return start_;
  return interpolate(start_, target_, double((t - t0_).count()) / double((t1_ - t0_).count()));
}

Pose SimulatedArm::measured_at(Timestamp t) {
  Pose pose = nominal_at(t);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d dp(unit(rng_), unit(rng_), unit(rng_));
  const Eigen::Vector3d dr(unit(rng_), unit(rng_), unit(rng_));
  pose.translation() += options_.repeatability_mm * dp;
  const Eigen::Vector3d w = options_.repeatability_deg * kRad * dr;  // small rotation vector
  if (w.norm() > 0)
    pose.linear() = pose.linear() * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  return pose;
}

}  // namespace seamtrack::sim
