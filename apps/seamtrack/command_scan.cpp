// seamtrack scan MANIFEST --out DIR: scans the scene with the cell's robot and sensor, turns the
// profiles into 3D with a calibration, and writes a PLY point cloud and a depth image per pass. On
// the virtual cell it also grades the points against the true surface.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "commands.hpp"
#include "point_cloud.hpp"
#include "scanner.hpp"
#include "seamtrack/calibration.hpp"
#include "seamtrack/capabilities/sensor_model.hpp"

namespace seamtrack::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The parameters named by --calibration: "truth" (virtual cell only, for evaluation), "nominal"
// (the sensor's datasheet), or a calibration file.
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

Command add_scan_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "scan", "scan the scene with the cell's robot and sensor; write a PLY and depth images");
  struct Options {
    std::string manifest;
    std::string out;
    std::string calibration = "nominal";
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("MANIFEST", options->manifest, "the cell manifest (YAML)")->required();
  cmd->add_option("--out", options->out, "output folder")->required()->type_name("DIR");
  cmd->add_option("--calibration", options->calibration,
                  "truth (virtual cell), nominal (sensor datasheet) or a calibration FILE")
      ->capture_default_str()
      ->type_name("truth|nominal|FILE");
  cmd->footer(R"(Examples:
  seamtrack scan examples/cells/virtual-small-plate.yaml --out scan --calibration truth
  seamtrack scan cell.yaml --out scan --calibration calibration.json --json scan.json
Points are written in the calibration's user frame; on the virtual cell `truth` puts them in the
scene frame. surface_error_mm (virtual cell) is the distance of each point to the true surface.)");
  return [options, &global] {
    Output out(global.json);
    const auto started = std::chrono::steady_clock::now();
    OpenedCell opened = open_cell(options->manifest, out);
    json result{{"manifest", opened.report}};
    if (!opened.session) return out.finish(result, opened.exit_code);
    CellSession& session = *opened.session;
    if (!session.world) {
      out.fail(make_error(ErrorCode::invalid_argument,
                          "this cell has no `world:` section, so no scene with a scan path; "
                          "scanning a real cell along a taught path comes with calibration",
                          options->manifest));
      return out.finish(result, kInvalidInput);
    }
    auto parameters = choose_calibration(options->calibration, session);
    if (!parameters) {
      out.fail(parameters.error(), "use --calibration truth|nominal|FILE");
      return out.finish(result, exit_code_for(parameters.error()));
    }
    std::error_code ec;
    fs::create_directories(options->out, ec);
    if (ec) {
      out.fail(make_error(ErrorCode::io, ec.message(), options->out), "choose a writable --out");
      return out.finish(result, kRuntimeFailure);
    }

    const model::Parameters& p = *parameters;
    const Pose hand_eye = model::hand_eye_pose(p);
    const Pose scene_pose = session.world->scene_pose();
    const world::Scene& scene = session.world->scene();
    const auto& passes = scene.scan_passes();
    const int width = session.cell->sensor()->capability<SensorModel>()
                          ? session.cell->sensor()->capability<SensorModel>()->image_width()
                          : 1280;
    out.say("scanning `{}` ({} pass{}) with the {} calibration", scene.name(), passes.size(),
            passes.size() == 1 ? "" : "es", options->calibration);

    std::vector<CloudPoint> cloud;
    std::vector<double> errors;
    json pass_reports = json::array();
    json depth_files = json::array();
    std::size_t profiles_total = 0;
    for (std::size_t i = 0; i < passes.size(); ++i) {
      const world::ScanPass& pass = passes[i];
      const PlannedPass plan = plan_pass(scene_pose * virtual_cell::sensor_pose_on_pass(pass, 0),
                                         scene_pose * virtual_cell::sensor_pose_on_pass(pass, 1),
                                         hand_eye, pass.speed_mm_s);
      auto scanned = scan_pass(session, plan);
      if (!scanned) {
        out.fail(scanned.error());
        return out.finish(result, exit_code_for(scanned.error()));
      }
      std::size_t points = 0;
      std::vector<std::vector<float>> depth;
      depth.reserve(scanned->profiles.size());
      for (const ScannedProfile& s : scanned->profiles) {
        std::vector<float>& row = depth.emplace_back(width, NAN);
        for (const ProfilePoint& point : s.profile.points) {
          const Eigen::Vector3d sensor = model::sensor_point(p.data(), point.u, point.v);
          const Eigen::Vector3d base = model::base_point(p.data(), s.flange, sensor);
          cloud.push_back({model::inverse_transform_point(p.data() + model::kUserFrameOffset, base),
                           point.intensity, static_cast<std::uint16_t>(i)});
          errors.push_back(scene.distance(scene_pose.inverse() * base));
          const int column = static_cast<int>(std::lround(point.u));
          if (column >= 0 && column < width) row[column] = static_cast<float>(sensor.z());
          ++points;
        }
      }
      profiles_total += scanned->profiles.size();
      const std::string depth_name = fmt::format("depth-pass-{}.png", i + 1);
      if (Status s = write_depth_png(fs::path(options->out) / depth_name, width, depth); !s) {
        out.fail(s.error());
        return out.finish(result, kRuntimeFailure);
      }
      depth_files.push_back(depth_name);
      pass_reports.push_back({{"pass", i + 1},
                              {"profiles", scanned->profiles.size()},
                              {"points", points},
                              {"poses", scanned->poses},
                              {"unresolved_profiles", scanned->unresolved}});
      out.say("  pass {}/{}: {} profiles, {} points{}", i + 1, passes.size(),
              scanned->profiles.size(), points,
              scanned->unresolved ? fmt::format(", {} without a pose", scanned->unresolved) : "");
    }
    const fs::path ply = fs::path(options->out) / "points.ply";
    if (Status s = write_ply(ply, cloud); !s) {
      out.fail(s.error());
      return out.finish(result, kRuntimeFailure);
    }
    const Statistics e = statistics(std::move(errors));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    result["scene"] = scene.name();
    result["calibration"] = options->calibration;
    result["frame"] = options->calibration == "truth" ? "scene" : "user frame of the calibration";
    result["points"] = cloud.size();
    result["profiles"] = profiles_total;
    result["passes"] = pass_reports;
    result["surface_error_mm"] = {{"rms", e.rms}, {"p99", e.p99}, {"max", e.max}};
    result["ply"] = ply.string();
    result["depth_images"] = depth_files;
    result["seconds"] = seconds;
    result["noise"] = session.world->config().noise_name;
    result["seed"] = session.world->seed();
    out.say(
        "{} points from {} profiles in {:.1f} s; distance to the true surface: rms {:.4f} mm, "
        "p99 {:.4f} mm, max {:.4f} mm",
        cloud.size(), profiles_total, seconds, e.rms, e.p99, e.max);
    out.say("wrote {} and {} depth image{}", ply.string(), depth_files.size(),
            depth_files.size() == 1 ? "" : "s");
    return out.finish(result, kSuccess);
  };
}

}  // namespace seamtrack::cli
