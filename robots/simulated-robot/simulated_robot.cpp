// simulated-robot: the in-process robot link of the virtual cell (motion model in simulated_arm).
// In a cell with a `world:` section it runs on the world's simulated clock, takes its noise from
// the world's noise model and publishes its true flange pose for the simulated profilometer.
// Capabilities: motion, path correction (an offset of the programmed path, for the tracker) and,
// with `positioner: true`, one positioner axis that turns the world's scene about its X axis.
#include <memory>
#include <mutex>
#include <optional>
#include <random>

#include "seamtrack/sdk.hpp"
#include "seamtrack/virtual/world.hpp"
#include "simulated_arm.hpp"
#include "simulated_axis.hpp"

namespace {

using namespace seamtrack;
using sim::SimulatedArm;
using sim::SimulatedArmOptions;
using sim::SimulatedAxis;
using sim::SimulatedAxisOptions;

constexpr SimulatedArmOptions kDefaults{};

constexpr ParamSpec kParams[] = {
    param::number_list("home", "mm, deg", kDefaults.home, 6, {},
                       "start pose of the flange in the base frame: [X, Y, Z, Rx, Ry, Rz] with "
                       "R = Rz*Ry*Rx (Yaskawa convention)"),
    param::number("max_speed_mm_s", "mm/s", kDefaults.max_speed_mm_s, {0.1, 2000.0},
                  "fastest linear speed a move may command"),
    param::number("max_rotation_speed_deg_s", "deg/s", kDefaults.max_rotation_speed_deg_s,
                  {0.1, 720.0},
                  "fastest reorientation; a move takes as long as the slower of the two"),
    param::number("repeatability_mm", "mm", kDefaults.repeatability_mm, {0.0, 5.0},
                  "standard deviation of the position noise of each reported pose, per axis"),
    param::number("repeatability_deg", "deg", kDefaults.repeatability_deg, {0.0, 1.0},
                  "standard deviation of the orientation noise of each reported pose, per axis"),
    param::integer("seed", "", static_cast<std::int64_t>(kDefaults.seed), {0, 4294967295.0},
                   "seed of the noise generator"),
    param::number("max_path_offset_mm", "mm", 10.0, {0.0, 100.0},
                  "path correction: the largest offset from the programmed path, per axis; a "
                  "larger one is refused"),
    param::number("interpolation_cycle_ms", "ms", kDefaults.interpolation_cycle_ms, {0.0, 100.0},
                  "path correction: an offset takes effect this long after its command"),
    param::boolean(
        "positioner", false,
        "a positioner axis beside the arm (a pipe rotator): it turns the virtual cell's "
        "scene about the scene's X axis; the link then offers the positioner capability"),
    param::number("positioner_max_speed_deg_s", "deg/s", SimulatedAxisOptions{}.max_speed_deg_s,
                  {0.1, 720.0}, "positioner: the fastest axis move"),
};

class SimulatedRobot final : public RobotLink,
                             public Motion,
                             public PathCorrection,
                             public Positioner,
                             public virtual_cell::ArmTruth,
                             public virtual_cell::PositionerTruth {
 public:
  ~SimulatedRobot() override { detach(); }

  Status on_configure(const ParamSet& params) override {
    auto home = params.get_number_list("home");
    auto speed = params.get_number("max_speed_mm_s");
    auto rotation = params.get_number("max_rotation_speed_deg_s");
    auto sigma_mm = params.get_number("repeatability_mm");
    auto sigma_deg = params.get_number("repeatability_deg");
    auto seed = params.get_integer("seed");
    auto max_offset = params.get_number("max_path_offset_mm");
    auto cycle = params.get_number("interpolation_cycle_ms");
    auto positioner = params.get_bool("positioner");
    auto axis_speed = params.get_number("positioner_max_speed_deg_s");
    if (Status s = first_error(home, speed, rotation, sigma_mm, sigma_deg, seed, max_offset, cycle,
                               positioner, axis_speed);
        !s)
      return s;
    SimulatedAxisOptions axis;
    axis.max_speed_deg_s = *axis_speed;
    axis.repeatability_deg = *sigma_deg;
    axis.seed = static_cast<std::uint64_t>(*seed);
    SimulatedArmOptions options;
    std::copy_n(home->begin(), options.home.size(), options.home.begin());
    options.max_speed_mm_s = *speed;
    options.max_rotation_speed_deg_s = *rotation;
    options.repeatability_mm = *sigma_mm;
    options.repeatability_deg = *sigma_deg;
    options.seed = static_cast<std::uint64_t>(*seed);
    options.interpolation_cycle_ms = *cycle;
    max_path_offset_mm_ = *max_offset;
    world_ = virtual_cell::current_world();
    clock_ = &system_clock();
    time_offset_ = Duration(0);
    jitter_ms_ = 0;
    if (world_) {
      // The world's noise model replaces the noise parameters, so that `noise: none` means none.
      const virtual_cell::NoiseModel& noise = world_->noise();
      options.repeatability_mm = noise.robot_report_mm;
      options.repeatability_deg = noise.robot_report_deg;
      options.pose_error_mm = noise.robot_pose_mm;
      options.pose_error_deg = noise.robot_pose_deg;
      options.seed = world_->stream_seed("robot");
      axis.repeatability_deg = noise.robot_report_deg;
      axis.seed = world_->stream_seed("positioner");
      clock_ = &world_->clock();
      time_offset_ = Duration(std::llround(noise.time_offset_ms * 1e6));
      jitter_ms_ = noise.time_jitter_ms;
      log().info(
          "noise from the world's model `{}` (the repeatability_* and seed parameters do not "
          "apply)",
          world_->config().noise_name);
    }
    if (Status s = options.validate(); !s) return s;
    if (Status s = axis.validate(); !s) return s;
    {
      std::lock_guard lock(mutex_);
      arm_.emplace(options, clock_->now());
      axis_.reset();
      if (*positioner) axis_.emplace(axis, clock_->now());
      offset_ = {};
      jitter_rng_.seed(options.seed ^ 0x7133e5ULL);
    }
    if (world_) world_->attach_arm(this);
    if (world_ && *positioner) world_->attach_positioner(this);
    log().info(
        "at home [{}], at most {} mm/s{}{}", fmt::join(options.home, ", "), options.max_speed_mm_s,
        *positioner
            ? fmt::format(", a positioner axis at 0 deg (at most {} deg/s)", axis.max_speed_deg_s)
            : "",
        world_ ? ", on the virtual cell's clock" : "");
    return {};
  }
  Status on_deactivate() override {
    if (axis_) (void)stop_axis();
    return stop();
  }
  Status on_cleanup() override {
    detach();
    std::lock_guard lock(mutex_);
    arm_.reset();
    axis_.reset();
    return {};
  }

  Result<TimedPose> read_pose() override {
    std::lock_guard lock(mutex_);
    const Timestamp now = clock_->now();
    return TimedPose{stamped(now), arm_->measured_at(now)};
  }
  Status move_linear(const Pose& target, double speed_mm_s) override {
    std::lock_guard lock(mutex_);
    return arm_->move_linear(target, speed_mm_s, clock_->now());
  }
  Result<bool> is_moving() override {
    std::lock_guard lock(mutex_);
    return arm_->is_moving(clock_->now());
  }
  Status stop() override {
    std::lock_guard lock(mutex_);
    arm_->stop(clock_->now());
    return {};
  }
  Status set_path_offset(const Eigen::Vector3d& offset_mm, Duration data_age) override {
    if (Status s = check_path_offset(offset_mm, max_path_offset_mm_, "max_path_offset_mm"); !s)
      return s;
    std::lock_guard lock(mutex_);
    arm_->set_path_offset(offset_mm, clock_->now());
    offset_.record(offset_mm, data_age);
    return {};
  }
  Status clear_path_offset() override {
    return set_path_offset(Eigen::Vector3d::Zero(), Duration(0));
  }
  [[nodiscard]] PathOffsetState path_offset() const override {
    std::lock_guard lock(mutex_);
    return offset_;
  }
  [[nodiscard]] std::optional<Pose> true_flange_at(Timestamp t) const override {
    std::lock_guard lock(mutex_);
    if (!arm_) return std::nullopt;
    return arm_->true_at(t);
  }

  Status move_axis(double angle_deg, double speed_deg_s) override {
    std::lock_guard lock(mutex_);
    return axis_->move(angle_deg, speed_deg_s, clock_->now());
  }
  Result<TimedAngle> read_axis() override {
    std::lock_guard lock(mutex_);
    const Timestamp now = clock_->now();
    return TimedAngle{stamped(now), axis_->measured_at(now)};
  }
  Result<bool> axis_moving() override {
    std::lock_guard lock(mutex_);
    return axis_->is_moving(clock_->now());
  }
  Status stop_axis() override {
    std::lock_guard lock(mutex_);
    axis_->stop(clock_->now());
    return {};
  }
  [[nodiscard]] std::optional<double> true_axis_deg_at(Timestamp t) const override {
    std::lock_guard lock(mutex_);
    if (!axis_) return std::nullopt;
    return axis_->true_at(t);
  }

  void* query_capability(std::string_view id) noexcept override {
    if (id == Positioner::capability_id && !axis_) return nullptr;
    return provide_capabilities<Motion, PathCorrection, Positioner>(this, id);
  }

 private:
  // The controller's clock runs time_offset_ ahead of the camera's, and each stamp jitters.
  // Called with mutex_ held.
  Timestamp stamped(Timestamp now) {
    Duration stamp = time_offset_;
    if (jitter_ms_ > 0)
      stamp += Duration(
          std::llround(std::normal_distribution<double>(0, jitter_ms_ * 1e6)(jitter_rng_)));
    return now + stamp;
  }
  void detach() {
    if (world_) world_->detach_positioner(this);
    if (world_) world_->detach_arm(this);
    world_.reset();
    clock_ = &system_clock();  // the world's clock goes with the world
  }

  mutable std::mutex mutex_;
  std::optional<SimulatedArm> arm_;    // exists from configure to cleanup, as the lifecycle ensures
  std::optional<SimulatedAxis> axis_;  // with `positioner: true`, as long as arm_
  std::shared_ptr<virtual_cell::World> world_;
  Clock* clock_ = &system_clock();
  Duration time_offset_{0};
  double jitter_ms_ = 0;
  std::mt19937_64 jitter_rng_;
  double max_path_offset_mm_ = 10;
  PathOffsetState offset_;
};

}  // namespace

SEAMTRACK_PLUGIN(
    SimulatedRobot, "simulated-robot", "0.1.0", "seamtrack",
    "in-process robot for the virtual cell: linear moves, repeatability noise, an optional "
    "positioner axis",
    kParams)
