// simulated-profilometer: the laser profilometer of the virtual cell. Each frame is due one frame
// period after the last on the world's clock; it is rendered from the true flange pose at that
// time (published by the simulated robot) and the true sensor, then goes through the same line
// extraction as a real head (image mode), or skips the image (profile mode). Without a
// simulated robot, the head stays where its working point is on the start of the scene's first
// scan pass.
#include <memory>
#include <mutex>

#include "line_extraction.hpp"
#include "seamtrack/sdk.hpp"
#include "seamtrack/virtual/renderer.hpp"
#include "seamtrack/virtual/world.hpp"

namespace {

using namespace seamtrack;
using virtual_cell::CameraSettings;
using virtual_cell::World;

constexpr CameraSettings kCamera{};

constexpr ParamSpec kParams[] = {
    param::string("mode", "image", "image|profile",
                  "image: render 8-bit frames and extract the line; profile: skip the image and "
                  "emit the stripe centres with equivalent noise (for large studies)"),
    param::number("frame_rate_hz", "Hz", 210.0, {1.0, 10000.0}, "frames per second"),
    param::integer("width", "px", kCamera.width, {16, 16384}, "image width"),
    param::integer("height", "px", kCamera.height, {16, 16384}, "image height"),
    param::number("peak_dn", "DN", kCamera.peak_dn, {0.0, 10000.0},
                  "stripe peak on a surface square to the laser at the working distance "
                  "(above 255 saturates)"),
    param::number("background_dn", "DN", kCamera.background_dn, {0.0, 255.0},
                  "dark level of the image"),
    param::number("stripe_sigma_px", "px", kCamera.stripe_sigma_px, {0.3, 2.0},
                  "Gaussian width of the stripe across the line"),
    param::integer("fan_rays", "", kCamera.fan_rays, {16, 100000},
                   "rays cast across the laser fan per frame (edges are refined)"),
};

class SimulatedProfilometer final : public Sensor, public SensorModel {
 public:
  Status on_configure(const ParamSet& params) override {
    auto mode = params.get_string("mode");
    auto rate = params.get_number("frame_rate_hz");
    auto width = params.get_integer("width");
    auto height = params.get_integer("height");
    auto peak = params.get_number("peak_dn");
    auto background = params.get_number("background_dn");
    auto sigma = params.get_number("stripe_sigma_px");
    auto rays = params.get_integer("fan_rays");
    if (Status s = first_error(mode, rate, width, height, peak, background, sigma, rays); !s)
      return s;
    CameraSettings camera;
    camera.width = static_cast<int>(*width);
    camera.height = static_cast<int>(*height);
    camera.peak_dn = *peak;
    camera.background_dn = *background;
    camera.stripe_sigma_px = *sigma;
    camera.fan_rays = static_cast<int>(*rays);
    if (Status s = camera.validate(); !s) return s;

    world_ = virtual_cell::current_world();
    clock_ = world_ ? static_cast<Clock*>(&world_->clock()) : &system_clock();
    if (!world_) {
      // Alone (the conformance kit, a bench): a world of its own, staring at the default scene,
      // in real time.
      auto own = World::create(virtual_cell::WorldConfig{});
      if (!own) return own.error();
      world_ = *own;
      log().info("no world configured: looking at '{}' from a fixed pose, in real time",
                 world_->scene().name());
    }
    image_mode_ = *mode == "image";
    period_ = Duration(static_cast<std::int64_t>(1e9 / *rate));
    camera_ = camera;
    head_ = std::make_unique<virtual_cell::VirtualHead>(world_, camera);
    next_due_ = clock_->now();
    frame_ = 0;
    log().info("{} mode, {}x{} px at {} Hz, scene '{}', noise {}", *mode, camera.width,
               camera.height, *rate, world_->scene().name(), world_->config().noise_name);
    return {};
  }
  Status on_cleanup() override {
    head_.reset();
    world_.reset();
    return {};
  }

  Result<Profile> next_profile(Duration /*timeout*/) override {
    // The frame is due one period after the last, or now; on simulated time the wait is free.
    next_due_ = std::max(next_due_ + period_, clock_->now());
    if (const Duration wait = next_due_ - clock_->now(); wait > Duration::zero())
      clock_->sleep_for(wait);
    Profile profile;
    profile.trigger_time = next_due_;
    profile.frame_id = frame_++;
    if (image_mode_) {
      image_.resize(std::size_t(camera_.width) * std::size_t(camera_.height));
      head_->render(next_due_, profile.frame_id, image_);
      profile.points =
          extractor_.extract({image_.data(), camera_.width, camera_.height, camera_.width});
    } else {
      head_->profile(next_due_, profile.frame_id, profile.points);
    }
    return profile;
  }

  [[nodiscard]] model::Parameters nominal_parameters() const override {
    return virtual_cell::virtual_head_datasheet();
  }
  [[nodiscard]] int image_width() const override { return camera_.width; }
  [[nodiscard]] int image_height() const override { return camera_.height; }

  void* query_capability(std::string_view id) noexcept override {
    return provide_capabilities<SensorModel>(this, id);
  }

 private:
  std::shared_ptr<World> world_;
  Clock* clock_ = &system_clock();
  std::unique_ptr<virtual_cell::VirtualHead> head_;
  sensors::LineExtractor extractor_;
  CameraSettings camera_;
  bool image_mode_ = true;
  Duration period_{};
  Timestamp next_due_;
  std::uint64_t frame_ = 0;
  std::vector<std::uint8_t> image_;
};

}  // namespace

SEAMTRACK_PLUGIN(SimulatedProfilometer, "simulated-profilometer", "0.1.0", "seamtrack",
                 "virtual-cell laser profilometer: ray-cast laser fan, rendered 8-bit frames, "
                 "line extraction",
                 kParams)
