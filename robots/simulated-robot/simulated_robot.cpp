// simulated-robot: an in-process robot link for the virtual cell. It executes straight-line moves
// at the commanded speed (translation lerp, rotation slerp, in real time on CLOCK_MONOTONIC) and
// reports the flange pose with Gaussian repeatability noise, deterministic for a seed.
#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <numbers>
#include <random>

#include "seamtrack/sdk.hpp"

namespace {

using namespace seamtrack;

constexpr std::array<double, 6> kHome = {0.0, 0.0, 400.0, 180.0, 0.0, 0.0};

constexpr ParamSpec kParams[] = {
    param::number_list("home", "mm, deg", kHome, 6, {},
                       "start pose of the flange in the base frame: [X, Y, Z, Rx, Ry, Rz] with "
                       "R = Rz*Ry*Rx (Yaskawa convention)"),
    param::number("max_speed_mm_s", "mm/s", 250.0, {0.1, 2000.0},
                  "fastest linear speed a move may command"),
    param::number("max_rotation_speed_deg_s", "deg/s", 90.0, {0.1, 720.0},
                  "fastest reorientation; a move takes as long as the slower of the two"),
    param::number("repeatability_mm", "mm", 0.02, {0.0, 5.0},
                  "standard deviation of the position noise of each reported pose, per axis"),
    param::number("repeatability_deg", "deg", 0.002, {0.0, 1.0},
                  "standard deviation of the orientation noise of each reported pose, per axis"),
    param::integer("seed", "", 1, {0, 4294967295.0}, "seed of the noise generator"),
};

class SimulatedRobot final : public RobotLink, public Motion {
 public:
  Status on_configure(const ParamSet& params) override {
    auto home = params.get_number_list("home");
    auto speed = params.get_number("max_speed_mm_s");
    auto rotation = params.get_number("max_rotation_speed_deg_s");
    auto sigma_mm = params.get_number("repeatability_mm");
    auto sigma_deg = params.get_number("repeatability_deg");
    auto seed = params.get_integer("seed");
    if (Status s = first_error(home, speed, rotation, sigma_mm, sigma_deg, seed); !s) return s;
    const auto& h = *home;
    std::lock_guard lock(mutex_);
    home_ = pose_from_yaskawa({h[0], h[1], h[2], h[3], h[4], h[5]});
    max_speed_mm_s_ = *speed;
    max_rotation_rad_s_ = *rotation * std::numbers::pi / 180.0;
    sigma_mm_ = *sigma_mm;
    sigma_rad_ = *sigma_deg * std::numbers::pi / 180.0;
    rng_.seed(static_cast<std::uint64_t>(*seed));
    start_ = target_ = home_;
    t0_ = t1_ = Timestamp::now();
    log().info("at home [{}], max {} mm/s", fmt::join(h, ", "), max_speed_mm_s_);
    return {};
  }

  Status on_deactivate() override { return stop(); }

  Result<TimedPose> read_pose() override {
    std::lock_guard lock(mutex_);
    const Timestamp now = Timestamp::now();
    Pose pose = nominal_at(now);
    std::normal_distribution<double> position(0.0, 1.0);
    const Eigen::Vector3d dp(position(rng_), position(rng_), position(rng_));
    const Eigen::Vector3d dr(position(rng_), position(rng_), position(rng_));
    pose.translation() += sigma_mm_ * dp;
    if (sigma_rad_ > 0) {
      const Eigen::Vector3d w = sigma_rad_ * dr;
      pose.linear() = pose.linear() * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    }
    return TimedPose{now, pose};
  }

  Status move_linear(const Pose& target, double speed_mm_s) override {
    if (!(speed_mm_s > 0) || speed_mm_s > max_speed_mm_s_)
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("speed {} mm/s is outside (0, {}] mm/s", speed_mm_s,
                                    max_speed_mm_s_));
    std::lock_guard lock(mutex_);
    const Timestamp now = Timestamp::now();
    if (now < t1_)
      return make_error(ErrorCode::invalid_state,
                        "a move is still running; wait for is_moving() == false or stop()");
    start_ = nominal_at(now);
    target_ = target;
    const double seconds =
        std::max(translation_distance_mm(start_, target_) / speed_mm_s,
                 rotation_distance_rad(start_, target_) / max_rotation_rad_s_);
    t0_ = now;
    t1_ = now + Duration(static_cast<std::int64_t>(seconds * 1e9));
    return {};
  }

  Result<bool> is_moving() override {
    std::lock_guard lock(mutex_);
    return Timestamp::now() < t1_;
  }

  Status stop() override {
    std::lock_guard lock(mutex_);
    const Timestamp now = Timestamp::now();
    start_ = target_ = nominal_at(now);
    t0_ = t1_ = now;
    return {};
  }

  void* query_capability(std::string_view id) noexcept override {
    return provide_capabilities<Motion>(this, id);
  }

 private:
  // The noise-free pose at time t along the current move (caller holds the mutex).
  Pose nominal_at(Timestamp t) const {
    if (t >= t1_) return target_;
    const double s = std::clamp((t - t0_).count() / double((t1_ - t0_).count()), 0.0, 1.0);
    Pose p = Pose::Identity();
    p.translation() = (1 - s) * start_.translation() + s * target_.translation();
    p.linear() = Eigen::Quaterniond(start_.linear())
                     .slerp(s, Eigen::Quaterniond(target_.linear()))
                     .toRotationMatrix();
    return p;
  }

  std::mutex mutex_;
  Pose home_ = Pose::Identity();
  Pose start_ = Pose::Identity();
  Pose target_ = Pose::Identity();
  Timestamp t0_, t1_;
  double max_speed_mm_s_ = 250;
  double max_rotation_rad_s_ = 1.5;
  double sigma_mm_ = 0;
  double sigma_rad_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace

SEAMTRACK_PLUGIN(SimulatedRobot, "simulated-robot", "0.1.0", "seamtrack",
                 "in-process robot for the virtual cell: linear moves, repeatability noise", kParams)
