#include "emulated_arm.hpp"

#include <memory>

namespace seamtrack::yaskawa {

sim::SimulatedArmOptions StandaloneArm::default_options() {
  sim::SimulatedArmOptions o;
  o.acceleration_mm_s2 = 1000;
  o.repeatability_mm = 0;
  o.repeatability_deg = 0;
  return o;
}

Result<std::unique_ptr<StandaloneArm>> StandaloneArm::create(
    const sim::SimulatedArmOptions& options, Clock& clock) {
  if (Status s = options.validate(); !s) return std::move(s).error();
  return std::unique_ptr<StandaloneArm>(new StandaloneArm(options, clock));
}

Pose StandaloneArm::measured_pose() {
  const std::lock_guard held(mutex_);
  return arm_.measured_at(clock_.now());
}

Status StandaloneArm::move_linear(const Pose& target, double speed_mm_s) {
  const std::lock_guard held(mutex_);
  return arm_.move_linear(target, speed_mm_s, clock_.now());
}

bool StandaloneArm::is_moving() {
  const std::lock_guard held(mutex_);
  return arm_.is_moving(clock_.now());
}

void StandaloneArm::stop() {
  const std::lock_guard held(mutex_);
  arm_.stop(clock_.now());
}

void StandaloneArm::set_path_offset(const Eigen::Vector3d& offset_mm) {
  const std::lock_guard held(mutex_);
  arm_.set_path_offset(offset_mm, clock_.now());
}

Result<std::unique_ptr<StandaloneStation>> StandaloneStation::create(
    const sim::SimulatedAxisOptions& options, Clock& clock) {
  if (Status s = options.validate(); !s) return std::move(s).error();
  return std::unique_ptr<StandaloneStation>(new StandaloneStation(options, clock));
}

double StandaloneStation::measured_deg() {
  const std::lock_guard held(mutex_);
  return axis_.measured_at(clock_.now());
}

Status StandaloneStation::move(double target_deg, double speed_deg_s) {
  const std::lock_guard held(mutex_);
  return axis_.move(target_deg, speed_deg_s, clock_.now());
}

bool StandaloneStation::is_moving() {
  const std::lock_guard held(mutex_);
  return axis_.is_moving(clock_.now());
}

void StandaloneStation::stop() {
  const std::lock_guard held(mutex_);
  axis_.stop(clock_.now());
}

double StandaloneStation::true_deg_at(Timestamp t) const {
  const std::lock_guard held(mutex_);
  return axis_.true_at(t);
}

}  // namespace seamtrack::yaskawa
