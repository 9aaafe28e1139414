// The virtual world's scenes: the surfaces the simulated profilometer's laser and camera see.
// Units are millimetres and radians (files give angles in degrees, converted at load). Every
// function is const and thread-safe: one scene serves many rendering threads.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/error.hpp"

namespace seamtrack::world {

struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit length
};

struct Hit {
  double t = 0;  // origin + t * direction == point
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, facing the ray's origin
  int surface = 0;  // scene-specific id, e.g. ConePlate::cone_wall
};

// One linear pass of the sensor's working point over the surface, in the scene frame.
struct ScanPass {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();  // mm, points on (or near) the surface
  Eigen::Vector3d to = Eigen::Vector3d::Zero();
  Eigen::Vector3d up =
      Eigen::Vector3d::UnitZ();  // outward surface normal; the sensor looks along -up
  double speed_mm_s = 30;
};

// One broken rule of a scene's geometry: the file key it concerns ("plate.raster_mm") and why
// ("must be > 0, got -4"). The loader turns it into "file:line:column: key: message".
struct GeometryProblem {
  std::string key;
  std::string message;
};

class Scene {
 public:
  virtual ~Scene() = default;

  // "cone-plate", "lap-joint" or "v-groove-pipe".
  [[nodiscard]] virtual std::string_view kind() const = 0;
  [[nodiscard]] const std::string& name() const { return name_; }

  // The first hit with t in [t_min, t_max], or nullopt. Surfaces are two-sided: a ray that starts
  // inside a solid hits the surface it leaves through, with the normal facing its origin.
  [[nodiscard]] virtual std::optional<Hit> intersect(const Ray& ray, double t_min,
                                                     double t_max) const = 0;

  // Unsigned distance from p to the scene's surface (exact, or within 1 um near the surface); for
  // grading measured points.
  [[nodiscard]] virtual double distance(const Eigen::Vector3d& p) const = 0;

  // The default scan of this scene, from the file (or the kind's default when the file has none).
  [[nodiscard]] const std::vector<ScanPass>& scan_passes() const { return passes_; }

 protected:
  Scene(std::string name, std::vector<ScanPass> passes)
      : name_(std::move(name)), passes_(std::move(passes)) {}

 private:
  std::string name_;
  std::vector<ScanPass> passes_;
};

// The problems of a list of scan passes (keys "scan.passes[i].from", ...): from == to, a zero
// `up`, a speed that is not positive. Used by every scene's create().
std::vector<GeometryProblem> scan_problems(const std::vector<ScanPass>& passes);

// The directories searched for built-in scene names, in order: SEAMTRACK_SCENE_PATH
// (colon-separated), the source tree's data/scenes, then <datadir>/seamtrack/scenes.
std::vector<std::filesystem::path> scene_directories();

// Loads a scene file: a path to a YAML file, or a built-in name ("cone-plate-small",
// "cone-plate-small-dirty", "cone-plate-large", "lap-joint", "v-groove-pipe") looked up as
// NAME.yaml in scene_directories().
// Errors name the file and, for bad content, the key path and line:column.
Result<std::shared_ptr<const Scene>> load_scene(std::string_view name_or_path);

// Parses a scene from YAML text; `source_name` names it in error messages.
Result<std::shared_ptr<const Scene>> parse_scene(std::string_view yaml_text,
                                                 std::string_view source_name);

}  // namespace seamtrack::world
