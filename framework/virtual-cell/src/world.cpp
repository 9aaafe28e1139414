#include "seamtrack/virtual/world.hpp"

#include <numbers>
#include <random>

#include "random.hpp"

namespace seamtrack::virtual_cell {

using namespace model;

void VirtualClock::advance_to(Timestamp t) {
  std::int64_t current = ns_.load();
  while (t.ns() > current && !ns_.compare_exchange_weak(current, t.ns())) {
  }
}

NoiseModel NoiseModel::paper() {
  NoiseModel n;
  n.image_noise_dn = 2.0;
  n.speckle_intensity = 0.15;
  n.speckle_centre_px = 0.1;
  n.robot_pose_mm = 0.04;
  n.robot_pose_deg = 0.008;
  n.robot_report_mm = 0.05;
  n.robot_report_deg = 0.002;
  n.time_offset_ms = 1.5;
  n.time_jitter_ms = 2.0;
  n.profile_mode_centre_px = 0.105;  // sqrt(0.1^2 + the extraction's 0.033^2)
  return n;
}

Parameters virtual_head_datasheet() {
  Parameters p{};
  p[cu_px] = 640;
  p[cv_px] = 512;
  p[f_mm] = 8;
  p[du_mm] = 0.0048;
  p[dv_mm] = 0.0048;
  p[l_mm] = 55;
  p[alpha_deg] = 20;
  p[hand_eye_z_mm] = 210;
  return p;
}

Parameters perturbed_sensor(const Parameters& datasheet, std::uint64_t seed) {
  std::mt19937_64 rng(hash(seed, 0x7e57));
  auto within = [&](double tolerance) {
    return std::uniform_real_distribution<double>(-tolerance, tolerance)(rng);
  };
  Parameters p = datasheet;
  p[cu_px] += within(20);
  p[cv_px] += within(20);
  p[k1_per_px2] += within(2e-8);
  p[k2_per_px4] += within(1e-14);
  p[p1_per_px] += within(2e-6);
  p[p2_per_px] += within(2e-6);
  p[f_mm] *= 1 + within(0.01);
  p[l_mm] *= 1 + within(0.02);
  p[alpha_deg] += within(1);
  p[theta_deg] += within(0.5);
  for (std::size_t i = hand_eye_x_mm; i <= hand_eye_z_mm; ++i) p[i] += within(2);
  for (std::size_t i = hand_eye_rx_deg; i <= hand_eye_rz_deg; ++i) p[i] += within(1);
  return p;
}

Result<std::shared_ptr<World>> World::create(const WorldConfig& config) {
  auto scene = world::load_scene(config.scene);
  if (!scene) return scene.error();
  std::shared_ptr<World> w(new World());
  w->config_ = config;
  w->loaded_ = *scene;
  w->scene_ = std::move(*scene);
  w->nominal_ = virtual_head_datasheet();
  w->truth_ = config.perturbed_sensor ? perturbed_sensor(w->nominal_, config.seed) : w->nominal_;
  set_user_frame_pose(w->truth_, config.scene_pose);
  return w;
}

std::shared_ptr<const world::Scene> World::shared_scene() const {
  std::lock_guard lock(mutex_);
  return scene_;
}

void World::set_scene(std::shared_ptr<const world::Scene> scene) {
  {
    std::lock_guard lock(mutex_);
    scene_ = std::move(scene);
  }
  generation_.fetch_add(1);
}

void World::attach_arm(const ArmTruth* arm) {
  std::lock_guard lock(mutex_);
  arm_ = arm;
}

void World::detach_arm(const ArmTruth* arm) {
  std::lock_guard lock(mutex_);
  if (arm_ == arm) arm_ = nullptr;
}

std::optional<Pose> World::true_flange_at(Timestamp t) const {
  std::lock_guard lock(mutex_);
  if (!arm_) return std::nullopt;
  return arm_->true_flange_at(t);
}

bool World::has_arm() const {
  std::lock_guard lock(mutex_);
  return arm_ != nullptr;
}

void World::attach_positioner(const PositionerTruth* axis) {
  std::lock_guard lock(mutex_);
  positioner_ = axis;
}

void World::detach_positioner(const PositionerTruth* axis) {
  std::lock_guard lock(mutex_);
  if (positioner_ == axis) positioner_ = nullptr;
}

std::optional<double> World::true_axis_deg_at(Timestamp t) const {
  std::lock_guard lock(mutex_);
  if (!positioner_) return std::nullopt;
  return positioner_->true_axis_deg_at(t);
}

Pose World::scene_pose_at(Timestamp t) const {
  const std::optional<double> angle = true_axis_deg_at(t);
  if (!angle) return config_.scene_pose;
  Pose turn = Pose::Identity();
  turn.linear() = Eigen::AngleAxisd(*angle * std::numbers::pi / 180, Eigen::Vector3d::UnitX())
                      .toRotationMatrix();
  return config_.scene_pose * turn;
}

std::uint64_t World::stream_seed(std::string_view stream) const {
  std::uint64_t h = config_.seed;
  for (char c : stream) h = hash(h, static_cast<unsigned char>(c));
  return h;
}

Pose sensor_pose_on_pass(const world::ScanPass& pass, double s) {
  const Eigen::Vector3d z = -pass.up.normalized();
  Eigen::Vector3d x = pass.to - pass.from;
  x = (x - x.dot(z) * z).normalized();
  Pose pose = Pose::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = pass.from + s * (pass.to - pass.from);
  return pose;
}

namespace {
std::mutex current_mutex;
std::shared_ptr<World> current;
}  // namespace

void set_current_world(std::shared_ptr<World> world) {
  std::lock_guard lock(current_mutex);
  current = std::move(world);
}

std::shared_ptr<World> current_world() {
  std::lock_guard lock(current_mutex);
  return current;
}

}  // namespace seamtrack::virtual_cell
