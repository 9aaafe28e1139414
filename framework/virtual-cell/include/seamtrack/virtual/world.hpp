// The virtual cell's world: a scene placed in the robot base, a true sensor that differs from its
// datasheet by seeded tolerances, a noise model and a simulated clock, shared by the simulated
// robot and the simulated profilometer of one process (both plugins link this library, so they
// see the same world). The host configures it from the manifest's `world:` section. The truth is
// for rendering and evaluation only: no algorithm reads it.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "seamtrack/clock.hpp"
#include "seamtrack/error.hpp"
#include "seamtrack/model.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/world/scene.hpp"

namespace seamtrack::virtual_cell {

// Simulated time: starts at 1 s and moves only forward, when a frame is due or the host waits.
class VirtualClock final : public Clock {
 public:
  [[nodiscard]] Timestamp now() const override { return Timestamp::from_ns(ns_.load()); }
  void sleep_for(Duration duration) override {
    ns_.fetch_add(std::max<std::int64_t>(0, duration.count()));
  }
  // Moves to `t` if that is later than now.
  void advance_to(Timestamp t);

 private:
  std::atomic<std::int64_t> ns_{1'000'000'000};
};

// Every noise source of the virtual cell (docs/virtual-cell.md). `none` turns all of them off;
// `paper` is set so that a calibration leaves residuals like the paper's.
struct NoiseModel {
  double image_noise_dn = 0;     // sigma of the pixel noise
  double speckle_intensity = 0;  // relative sigma of the stripe's brightness per column
  double speckle_centre_px = 0;  // sigma of the stripe centre's shift per column (speckle)
  double robot_pose_mm = 0;      // positioning error per move, per axis (repeatability)
  double robot_pose_deg = 0;     // orientation error per move, per axis
  double robot_report_mm = 0;    // noise of each reported pose, per axis
  double robot_report_deg = 0;
  double time_offset_ms = 0;          // robot clock minus camera clock, constant
  double time_jitter_ms = 0;          // sigma of each pose's time stamp
  double profile_mode_centre_px = 0;  // profile mode: centre noise equivalent to image mode

  static NoiseModel none() { return {}; }
  static NoiseModel paper();
};

struct WorldConfig {
  std::string scene = "cone-plate-small";  // built-in name or a scene file
  std::uint64_t seed = 1;
  std::string noise_name = "paper";
  NoiseModel noise = NoiseModel::paper();
  // The scene frame in the robot base: by default 600 mm in front of the robot, on its floor.
  Pose scene_pose = pose_from_yaskawa({600, 0, 0, 0, 0, 0});
  bool perturbed_sensor = true;  // false: the true sensor is the datasheet
  // An emulated robot controller on the loopback that drives the world's arm, so that a real
  // robot-link plugin runs the virtual cell (docs/yaskawa.md): `controller: {protocol: hses}`.
  struct Controller {
    std::string protocol = "hses";
    std::uint16_t port = 10040;  // on 127.0.0.1; 0: any free port
    double reply_delay_ms = 0;   // simulated time does not wait; a real YRC1000 takes 15-20 ms
    double packet_loss = 0;      // probability that a request is lost
    // A station S1 beside the arm: a positioner that turns the scene about its X axis.
    bool positioner = false;
    double station_pulses_per_deg = 1000;
  };
  std::optional<Controller> controller;
};

// The true flange motion, published by a simulated robot (with its positioning errors).
class ArmTruth {
 public:
  virtual ~ArmTruth() = default;
  // nullopt once the arm is gone (configured down).
  [[nodiscard]] virtual std::optional<Pose> true_flange_at(Timestamp t) const = 0;
};

// The true angle of a positioner axis that turns the scene about the scene frame's X axis (a
// pipe rotator under a pipe scene), published by whatever drives the axis.
class PositionerTruth {
 public:
  virtual ~PositionerTruth() = default;
  // nullopt once the axis is gone.
  [[nodiscard]] virtual std::optional<double> true_axis_deg_at(Timestamp t) const = 0;
};

// The virtual head's datasheet: 1280 x 1024 px of 4.8 um, f = 8 mm, L = 55 mm, alpha = 20 deg,
// the sensor frame 210 mm along the flange's Z axis (docs/model.md). User frame: identity.
model::Parameters virtual_head_datasheet();

// The datasheet plus deviations drawn from `seed` within realistic tolerances: principal point
// +-20 px, f +-1 %, L +-2 %, alpha +-1 deg, theta +-0.5 deg, small distortion, hand-eye +-2 mm and
// +-1 deg. dU and dV stay at the datasheet (only f/dU and f/dV are observable).
model::Parameters perturbed_sensor(const model::Parameters& datasheet, std::uint64_t seed);

class World {
 public:
  // Loads the scene and draws the true sensor.
  static Result<std::shared_ptr<World>> create(const WorldConfig& config);

  [[nodiscard]] const WorldConfig& config() const { return config_; }
  // The scene as loaded, for its fixed facts (name, kind, scan passes: a changed scene keeps
  // them); shared_scene() is the scene as it is now, to render and to grade against.
  [[nodiscard]] const world::Scene& scene() const { return *loaded_; }
  [[nodiscard]] std::shared_ptr<const world::Scene> shared_scene() const;
  // Replaces the scene (the virtual welding process adds its beads so): the heads see the new one
  // from their next frame. Each change counts one generation up.
  void set_scene(std::shared_ptr<const world::Scene> scene);
  [[nodiscard]] std::uint64_t scene_generation() const { return generation_.load(); }
  // Where the scene was put, with the positioner (if any) at 0 degrees.
  [[nodiscard]] const Pose& scene_pose() const { return config_.scene_pose; }
  // Where the scene is at t: scene_pose() turned about the scene's X axis by the positioner's
  // true angle at t (scene_pose() without a positioner).
  [[nodiscard]] Pose scene_pose_at(Timestamp t) const;
  [[nodiscard]] const NoiseModel& noise() const { return config_.noise; }
  [[nodiscard]] std::uint64_t seed() const { return config_.seed; }
  [[nodiscard]] VirtualClock& clock() { return clock_; }
  // The datasheet, and the truth: the datasheet's intrinsics and hand-eye perturbed, and the user
  // frame set to the scene pose (so user coordinates are scene coordinates).
  [[nodiscard]] const model::Parameters& nominal_sensor() const { return nominal_; }
  [[nodiscard]] const model::Parameters& true_sensor() const { return truth_; }

  void attach_arm(const ArmTruth* arm);
  void detach_arm(const ArmTruth* arm);
  // The true flange pose at t, or nullopt when no simulated robot is attached.
  [[nodiscard]] std::optional<Pose> true_flange_at(Timestamp t) const;
  [[nodiscard]] bool has_arm() const;
  void attach_positioner(const PositionerTruth* axis);
  void detach_positioner(const PositionerTruth* axis);
  // The positioner's true angle at t, or nullopt when none is attached.
  [[nodiscard]] std::optional<double> true_axis_deg_at(Timestamp t) const;

  // A seed for one named random stream (robot, sensor, ...), so that streams do not interact.
  [[nodiscard]] std::uint64_t stream_seed(std::string_view stream) const;

 private:
  World() = default;
  WorldConfig config_;
  std::shared_ptr<const world::Scene> loaded_, scene_;
  model::Parameters nominal_{}, truth_{};
  VirtualClock clock_;
  std::atomic<std::uint64_t> generation_{0};
  mutable std::mutex mutex_;
  const ArmTruth* arm_ = nullptr;
  const PositionerTruth* positioner_ = nullptr;
};

// The sensor frame a fraction s (0..1) along a scan pass, in the scene frame: origin on the pass
// (the working point), Z_S along -up (looking at the surface), X_S along the travel direction, so
// the laser line crosses the pass.
Pose sensor_pose_on_pass(const world::ScanPass& pass, double s = 0);

// The world of this process, set by the host before it configures the cell; null when the cell
// has no `world:` section.
void set_current_world(std::shared_ptr<World> world);
std::shared_ptr<World> current_world();

}  // namespace seamtrack::virtual_cell
