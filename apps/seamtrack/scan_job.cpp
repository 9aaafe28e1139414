#include "scan_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "point_cloud.hpp"
#include "scanner.hpp"
#include "seamtrack/calibration.hpp"
#include "seamtrack/capabilities/sensor_model.hpp"

namespace seamtrack::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Statistics {
  double rms = 0, p99 = 0, max = 0;
};

Statistics statistics(std::vector<double> errors) {
  Statistics s;
  if (errors.empty()) return s;
  double sum = 0;
  for (double e : errors) sum += e * e;
  s.rms = std::sqrt(sum / double(errors.size()));
  const auto p99 = errors.begin() + static_cast<std::ptrdiff_t>(0.99 * double(errors.size() - 1));
  std::nth_element(errors.begin(), p99, errors.end());
  s.p99 = *p99;
  s.max = *std::max_element(errors.begin(), errors.end());
  return s;
}

}  // namespace

Result<model::Parameters> choose_calibration(const std::string& choice, CellSession& session) {
  if (choice == "truth") {
    if (!session.world)
      return make_error(ErrorCode::invalid_argument,
                        "--calibration truth needs the virtual cell (a `world:` section)");
    return session.world->true_sensor();
  }
  if (choice == "nominal") {
    host::SensorInstance* sensor = session.cell->sensor();
    auto* model = sensor ? sensor->capability<SensorModel>() : nullptr;
    if (!model)
      return make_error(ErrorCode::invalid_argument,
                        "the sensor has no datasheet (no sensor-model capability); pass a "
                        "calibration file");
    return model->nominal_parameters();
  }
  auto file = load_calibration(choice);
  if (!file) return file.error();
  return file->parameters;
}

Result<json> scan_scene(CellSession& session, const model::Parameters& p,
                        const std::string& calibration_name, const fs::path& out_dir,
                        const Output& out) {
  const auto started = std::chrono::steady_clock::now();
  host::SensorInstance* sensor = session.cell->sensor();
  if (!sensor)
    return make_error(ErrorCode::invalid_argument, "the cell has no sensor: add a `sensor:` entry",
                      session.check.manifest.file.string());
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return make_error(ErrorCode::io, "cannot create the folder: " + ec.message(), out_dir);
  const Pose hand_eye = model::hand_eye_pose(p);
  const Pose scene_pose = session.world->scene_pose();
  const Pose scene_from_base = scene_pose.inverse();
  const model::Triangulator model(p);
  const std::shared_ptr<const world::Scene> current = session.world->shared_scene();
  const world::Scene& scene = *current;
  const auto& passes = scene.scan_passes();
  const auto* datasheet = sensor->capability<SensorModel>();
  const int width = datasheet ? datasheet->image_width() : 1280;
  out.say("scanning `{}` ({} pass{}) with the {} calibration", scene.name(), passes.size(),
          passes.size() == 1 ? "" : "es", calibration_name);

  std::vector<CloudPoint> cloud;
  std::vector<double> errors;
  std::size_t rejected = 0;
  json pass_reports = json::array();
  json depth_files = json::array();
  std::size_t profiles_total = 0;
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const world::ScanPass& pass = passes[i];
    const PlannedPass plan = plan_pass(scene_pose * virtual_cell::sensor_pose_on_pass(pass, 0),
                                       scene_pose * virtual_cell::sensor_pose_on_pass(pass, 1),
                                       hand_eye, pass.speed_mm_s);
    auto scanned = scan_pass(session, plan);
    if (!scanned) return scanned.error();
    std::size_t points = 0;
    std::vector<std::vector<float>> depth;
    depth.reserve(scanned->profiles.size());
    for (const ScannedProfile& s : scanned->profiles) {
      std::vector<float>& row = depth.emplace_back(width, NAN);
      for (const ProfilePoint& point : s.profile.points) {
        const Eigen::Vector3d local = model.sensor_point(point.u, point.v);
        if (!local.allFinite()) {  // a calibration whose laser plane this ray misses
          ++rejected;
          continue;
        }
        const Eigen::Vector3d base = model.base_point(s.flange, local);
        cloud.push_back({model.user_point(base), point.intensity, static_cast<std::uint16_t>(i)});
        errors.push_back(scene.distance(scene_from_base * base));
        const int column = static_cast<int>(std::lround(point.u));
        if (column >= 0 && column < width) row[column] = static_cast<float>(local.z());
        ++points;
      }
    }
    profiles_total += scanned->profiles.size();
    const std::string depth_name = fmt::format("depth-pass-{}.png", i + 1);
    if (!depth.empty()) {
      if (Status s = write_depth_png(out_dir / depth_name, width, depth); !s) return s.error();
      depth_files.push_back(depth_name);
    }
    pass_reports.push_back({{"pass", i + 1},
                            {"profiles", scanned->profiles.size()},
                            {"points", points},
                            {"poses", scanned->poses},
                            {"unresolved_profiles", scanned->unresolved},
                            {"refused_pose_samples", scanned->refused_samples}});
    out.say("  pass {}/{}: {} profiles, {} points{}", i + 1, passes.size(),
            scanned->profiles.size(), points,
            scanned->unresolved ? fmt::format(", {} without a pose", scanned->unresolved) : "");
  }
  const fs::path ply = out_dir / "points.ply";
  if (Status s = write_ply(ply, cloud); !s) return s.error();
  const Statistics e = statistics(std::move(errors));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  json result;
  result["scene"] = scene.name();
  result["calibration"] = calibration_name;
  result["frame"] = calibration_name == "truth" ? "scene" : "user frame of the calibration";
  result["points"] = cloud.size();
  result["points_off_the_laser_plane"] = rejected;
  result["profiles"] = profiles_total;
  result["passes"] = pass_reports;
  result["surface_error_mm"] = {{"rms", e.rms}, {"p99", e.p99}, {"max", e.max}};
  result["ply"] = ply.string();
  result["depth_images"] = depth_files;
  result["seconds"] = seconds;
  result["noise"] = session.world->config().noise_name;
  result["seed"] = session.world->seed();
  // The truth, for evaluation only (a calibration is graded against it; no algorithm reads it).
  Calibration truth;
  truth.parameters = session.world->true_sensor();
  truth.metadata.source = "virtual cell truth (for evaluation only)";
  truth.metadata.sensor = "simulated-profilometer";
  truth.metadata.note = fmt::format("scene {}, seed {}", scene.name(), session.world->seed());
  if (Status s = save_calibration(truth, out_dir / "sensor-truth.json"); !s) return s.error();
  result["sensor_truth"] = "sensor-truth.json";
  out.say(
      "{} points from {} profiles in {:.1f} s; distance to the true surface: rms {:.4f} mm, "
      "p99 {:.4f} mm, max {:.4f} mm",
      cloud.size(), profiles_total, seconds, e.rms, e.p99, e.max);
  out.say("wrote {} and {} depth image{}", ply.string(), depth_files.size(),
          depth_files.size() == 1 ? "" : "s");
  return result;
}

}  // namespace seamtrack::cli
