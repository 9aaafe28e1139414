#include "virtual_controller.hpp"

#include <cmath>
#include <mutex>
#include <random>

#include "emulated_arm.hpp"

namespace seamtrack::cli {

// The arm as the simulated-robot plugin models it: positioning error per move, report noise,
// and the robot clock's offset and jitter, here folded into which instant a reported pose shows
// (the plugin stamps the reply on arrival).
class VirtualController::Arm final : public yaskawa::EmulatedArm, public virtual_cell::ArmTruth {
 public:
  explicit Arm(virtual_cell::World& world)
      : world_(world), clock_(world.clock()), arm_(options(world), world.clock().now()) {
    const virtual_cell::NoiseModel& noise = world.noise();
    offset_ = Duration(std::llround(noise.time_offset_ms * 1e6));
    jitter_ms_ = noise.time_jitter_ms;
    jitter_rng_.seed(world.stream_seed("robot") ^ 0x7133e5ULL);
    world_.attach_arm(this);
  }
  ~Arm() override { world_.detach_arm(this); }

  Pose measured_pose() override {
    const std::lock_guard held(mutex_);
    Duration shown = offset_;
    if (jitter_ms_ > 0)
      shown += Duration(
          std::llround(std::normal_distribution<double>(0, jitter_ms_ * 1e6)(jitter_rng_)));
    return arm_.measured_at(clock_.now() - shown);
  }
  Status move_linear(const Pose& target, double speed_mm_s) override {
    const std::lock_guard held(mutex_);
    return arm_.move_linear(target, speed_mm_s, clock_.now());
  }
  bool is_moving() override {
    const std::lock_guard held(mutex_);
    return arm_.is_moving(clock_.now());
  }
  void stop() override {
    const std::lock_guard held(mutex_);
    arm_.stop(clock_.now());
  }
  void set_path_offset(const Eigen::Vector3d& offset_mm) override {
    const std::lock_guard held(mutex_);
    arm_.set_path_offset(offset_mm, clock_.now());
  }
  [[nodiscard]] std::optional<Pose> true_flange_at(Timestamp t) const override {
    const std::lock_guard held(mutex_);
    return arm_.true_at(t);
  }

 private:
  static sim::SimulatedArmOptions options(const virtual_cell::World& world) {
    sim::SimulatedArmOptions o;  // the simulated robot's home and speed limits
    const virtual_cell::NoiseModel& noise = world.noise();
    o.repeatability_mm = noise.robot_report_mm;
    o.repeatability_deg = noise.robot_report_deg;
    o.pose_error_mm = noise.robot_pose_mm;
    o.pose_error_deg = noise.robot_pose_deg;
    o.seed = world.stream_seed("robot");
    return o;
  }

  virtual_cell::World& world_;
  Clock& clock_;
  mutable std::mutex mutex_;
  sim::SimulatedArm arm_;
  Duration offset_{0};
  double jitter_ms_ = 0;
  std::mt19937_64 jitter_rng_;
};

// The station S1 as the simulated robot's positioner models it, publishing its true angle.
class VirtualController::Station final : public virtual_cell::PositionerTruth {
 public:
  static Result<std::unique_ptr<Station>> create(virtual_cell::World& world) {
    sim::SimulatedAxisOptions o;
    o.repeatability_deg = world.noise().robot_report_deg;
    o.seed = world.stream_seed("positioner");
    auto axis = yaskawa::StandaloneStation::create(o, world.clock());
    if (!axis) return std::move(axis).error();
    return std::unique_ptr<Station>(new Station(world, std::move(axis).value()));
  }
  ~Station() override { world_.detach_positioner(this); }

  yaskawa::EmulatedStation& axis() { return *axis_; }
  [[nodiscard]] std::optional<double> true_axis_deg_at(Timestamp t) const override {
    return axis_->true_deg_at(t);
  }

 private:
  Station(virtual_cell::World& world, std::unique_ptr<yaskawa::StandaloneStation> axis)
      : world_(world), axis_(std::move(axis)) {
    world_.attach_positioner(this);
  }

  virtual_cell::World& world_;
  std::unique_ptr<yaskawa::StandaloneStation> axis_;
};

Result<std::unique_ptr<VirtualController>> VirtualController::start(
    virtual_cell::World& world, const virtual_cell::WorldConfig::Controller& config) {
  std::unique_ptr<VirtualController> c(new VirtualController());
  c->arm_ = std::make_unique<Arm>(world);
  yaskawa::EmulatorOptions options;
  options.port = config.port;
  options.reply_delay_min_ms = options.reply_delay_max_ms = config.reply_delay_ms;
  options.packet_loss = config.packet_loss;
  options.seed = world.stream_seed("controller");
  if (config.positioner) {
    auto station = Station::create(world);
    if (!station) return std::move(station).error();
    c->station_ = std::move(station).value();
    options.station_pulses_per_deg = config.station_pulses_per_deg;
    options.station_full_speed_deg_s = sim::SimulatedAxisOptions{}.max_speed_deg_s;
  }
  auto emulator = yaskawa::ControllerEmulator::start(options, *c->arm_, {},
                                                     c->station_ ? &c->station_->axis() : nullptr);
  if (!emulator) return std::move(emulator).error();
  c->emulator_ = std::move(emulator).value();
  return c;
}

VirtualController::~VirtualController() {
  if (emulator_) emulator_->stop();
  emulator_.reset();
  station_.reset();
  arm_.reset();
}

}  // namespace seamtrack::cli
