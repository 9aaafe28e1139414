// What the virtual head's camera sees: the laser fan cast onto the scene from the projector,
// occluded where the camera cannot see the lit point, projected into the image through the
// forward camera model with distortion (model::image_point, Newton on the Brown correction), then
// drawn as an 8-bit stripe with width, speckle and noise. This is a different code path from the
// measurement (model::sensor_point), so the two check each other.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "seamtrack/model.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/profile.hpp"
#include "seamtrack/virtual/world.hpp"
#include "seamtrack/world/scene.hpp"

namespace seamtrack::virtual_cell {

struct CameraSettings {
  int width = 1280;
  int height = 1024;
  double peak_dn = 200;  // a surface square to the laser at the working distance
  double background_dn = 8;
  double stripe_sigma_px = 1.5;  // the stripe's Gaussian width across the line
  int fan_rays = 1024;           // rays across the fan; edges between surfaces are refined
  double fan_half_angle_deg = 28;

  [[nodiscard]] Status validate() const;
};

// The true stripe in one image column: its centre row, or none.
struct StripeColumn {
  float v = -1;  // < 0: no stripe in this column
  float intensity = 0;
  int piece = -1;      // the piece of surface (trace's count) that lights it
  float coverage = 1;  // the part of the column that piece covers: below 1 where it ends there
  [[nodiscard]] bool lit() const { return v >= 0; }
};

class LaserRenderer {
 public:
  // `truth` is the true sensor (intrinsics and the laser plane; the hand-eye is not used here).
  // `settings` must validate.
  LaserRenderer(std::shared_ptr<const world::Scene> scene, const model::Parameters& truth,
                const CameraSettings& settings, const NoiseModel& noise, std::uint64_t seed);

  // The stripe per column (settings.width entries) for the sensor frame at `sensor_in_scene`.
  void trace(const Pose& sensor_in_scene, std::vector<StripeColumn>& columns) const;
  // The camera frame `frame` of a traced stripe: background, pixel noise and the stripe with its
  // speckle, row-major width x height bytes.
  void render(const std::vector<StripeColumn>& columns, std::uint64_t frame,
              std::vector<std::uint8_t>& image) const;
  // The same into a buffer of at least width x height bytes (a camera's frame buffer).
  void render(const std::vector<StripeColumn>& columns, std::uint64_t frame,
              std::span<std::uint8_t> image) const;
  // The profile the extractor would find, without the image: centres with the equivalent noise.
  void profile(const std::vector<StripeColumn>& columns, std::uint64_t frame,
               std::vector<ProfilePoint>& points) const;

  [[nodiscard]] const CameraSettings& settings() const { return settings_; }

 private:
  struct Sample;
  [[nodiscard]] Sample cast(const Pose& sensor_in_scene, double angle, double sin_angle,
                            double cos_angle) const;
  [[nodiscard]] Sample cast(const Pose& sensor_in_scene, double angle) const;
  // The stripe between two samples of one piece of surface, in the columns whose centre it covers.
  void fill(const Sample& a, const Sample& b, int piece, std::vector<StripeColumn>& columns) const;
  // Between two samples of one surface, unbroken in the image, whose normals differ by more than
  // the kink limit: a curved wall or a crease. Halved until neighbouring normals agree (a crease
  // stops after `depth` halvings, a 1/256 of the ray spacing), every part filled: the stripe runs
  // on unbroken.
  void fill_bent(const Pose& sensor_in_scene, const Sample& a, const Sample& b, int depth,
                 int piece, std::vector<StripeColumn>& columns) const;
  // Where a piece ends (an edge, an occlusion) at `end`, coming from `inner` (on the side of
  // larger u if `toward_larger_u`): the column holding the end is lit in proportion to the part
  // of it the piece covers, as a pixel integrates the light over its width.
  void cover_end(const Sample& inner, const Sample& end, bool toward_larger_u, int piece,
                 std::vector<StripeColumn>& columns) const;

  std::shared_ptr<const world::Scene> scene_;
  model::Parameters truth_;
  CameraSettings settings_;
  NoiseModel noise_;
  std::uint64_t seed_;
  Eigen::Vector3d laser_, camera_;            // in the sensor frame
  Pose sensor_to_camera_ = Pose::Identity();  // maps sensor-frame points to the camera frame
  std::vector<Eigen::Vector2d> fan_;          // (sin, cos) of each ray's angle
  double working_range_mm_;                   // laser apex to the working point
  std::vector<std::uint8_t> noise_pool_;  // background plus noise, rows copied from it per frame
  static constexpr int kSubpixel = 256;
  static constexpr int kHalfRows = 8;  // 4 sigma at the widest stripe allowed (2 px)
  std::vector<float> stripe_table_;  // integrated Gaussian per subpixel offset, 2*kHalfRows+1 rows
};

// The virtual head: the world's true sensor on the world's robot, seen through a camera. What a
// frame exposed at a time shows; shared by simulated-profilometer and by the fake camera behind
// laser-profilometer on the virtual cell. Not thread-safe (one frame at a time). It follows the
// world's scene: a frame after World::set_scene shows the new one.
class VirtualHead {
 public:
  // `stream` names the head's random stream (world.stream_seed), so that two heads differ.
  VirtualHead(std::shared_ptr<World> world, const CameraSettings& camera,
              std::string_view stream = "profilometer");

  // The sensor frame in the scene at `t`: the true flange pose (or, without a simulated robot,
  // one that puts the working point on the start of the scene's first scan pass) times the true
  // hand-eye.
  [[nodiscard]] Pose sensor_in_scene(Timestamp t) const;
  // Frame `frame`, exposed at `t`, into `image` (width x height bytes).
  void render(Timestamp t, std::uint64_t frame, std::span<std::uint8_t> image);
  // Profile mode: the centres the extractor would find, without the image.
  void profile(Timestamp t, std::uint64_t frame, std::vector<ProfilePoint>& points);

  [[nodiscard]] const CameraSettings& camera() const { return renderer_.settings(); }
  [[nodiscard]] World& world() { return *world_; }

 private:
  void follow_scene();  // a new renderer when the world's scene has changed

  std::shared_ptr<World> world_;
  std::uint64_t generation_;
  LaserRenderer renderer_;
  std::uint64_t seed_;
  std::vector<StripeColumn> columns_;
};

}  // namespace seamtrack::virtual_cell
