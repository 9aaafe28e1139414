// seamtrack demo: the main job on the virtual cell. It grows with the project; today it validates
// the example cell, brings every component through its lifecycle, drives the robot link around a
// square at scanning speed while sampling its pose stream, and writes a report folder.
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "cell_session.hpp"
#include "commands.hpp"
#include "manifest_report.hpp"
#include "output.hpp"
#include "scan_job.hpp"
#include "seamtrack/host/cell.hpp"
#include "svg_chart.hpp"

namespace seamtrack::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path default_manifest() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path installed =
      exe.parent_path().parent_path() / SEAMTRACK_INSTALL_CELLS_DIR / "virtual-cell.yaml";
  if (!ec && fs::exists(installed)) return installed;
  return fs::path(SEAMTRACK_SOURCE_CELLS_DIR) / "virtual-cell.yaml";
}

// Distance of p from the segment a-b.
double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + s * ab - p).norm();
}

struct Leg {
  Pose from, to;
};

struct Sample {
  double t_s;
  Pose pose;
  std::size_t leg;
  double deviation_mm;  // from the commanded segment
};

struct Run {
  std::vector<Leg> legs;
  std::vector<Sample> samples;
  double duration_s = 0;
  double mean_interval_ms = 0;
  double max_path_deviation_mm = 0;
  double final_error_mm = 0;
};

// Drives the square and samples the pose stream every ~10 ms; files are written afterwards, so no
// I/O sits in the sampling loop.
Result<Run> drive_square(host::RobotLinkInstance& robot, Clock& clock, double side_mm,
                         double speed_mm_s, const Output& out) {
  auto start = robot.read_pose();
  if (!start) return start.error();
  Run run;
  Pose corner = start->pose;
  for (const Eigen::Vector3d& step :
       {Eigen::Vector3d(side_mm, 0, 0), Eigen::Vector3d(0, side_mm, 0),
        Eigen::Vector3d(-side_mm, 0, 0), Eigen::Vector3d(0, -side_mm, 0)}) {
    Pose next = corner;
    next.translation() += step;
    run.legs.push_back({corner, next});
    corner = next;
  }
  const Timestamp t0 = clock.now();
  for (std::size_t i = 0; i < run.legs.size(); ++i) {
    const Leg& leg = run.legs[i];
    if (Status s = robot.move_linear(leg.to, speed_mm_s); !s) return s.error();
    out.say("  leg {}/{}: {:.0f} mm at {:.0f} mm/s", i + 1, run.legs.size(), side_mm, speed_mm_s);
    // A robot that never reports the end of the move must not hang the demo.
    const double expected_s = side_mm / speed_mm_s;
    const Timestamp deadline =
        clock.now() + Duration(static_cast<std::int64_t>((2 * expected_s + 5) * 1e9));
    for (;;) {
      if (clock.now() > deadline) {
        (void)robot.stop();
        return make_error(ErrorCode::timeout,
                          fmt::format("the robot did not finish leg {} ({:.1f} s expected) within "
                                      "{:.0f} s; it was stopped",
                                      i + 1, expected_s, 2 * expected_s + 5),
                          robot.id());
      }
      auto pose = robot.read_pose();
      if (!pose) return pose.error();
      const double deviation = distance_to_segment(pose->pose.translation(), leg.from.translation(),
                                                   leg.to.translation());
      // A stamp not later than the last (a jittered stamp right after a leg change) is not a new
      // sample: a pose stream only goes forward.
      const double t_s = (pose->time - t0).count() * 1e-9;
      if (run.samples.empty() || t_s > run.samples.back().t_s) {
        run.samples.push_back({t_s, pose->pose, i + 1, deviation});
        run.max_path_deviation_mm = std::max(run.max_path_deviation_mm, deviation);
      }
      auto moving = robot.is_moving();
      if (!moving) return moving.error();
      if (!*moving) break;
      clock.sleep_for(std::chrono::milliseconds(10));
    }
  }
  auto end = robot.read_pose();
  if (!end) return end.error();
  run.final_error_mm = translation_distance_mm(end->pose, run.legs.back().to);
  run.duration_s = (clock.now() - t0).count() * 1e-9;
  if (run.samples.size() > 1)
    run.mean_interval_ms =
        1e3 * (run.samples.back().t_s - run.samples.front().t_s) / double(run.samples.size() - 1);
  return run;
}

std::string poses_csv(const Run& run) {
  std::string csv = "t_s,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg,leg,deviation_mm\n";
  for (const Sample& s : run.samples) {
    const YaskawaPose y = to_yaskawa(s.pose);
    csv += fmt::format("{:.6f},{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f},{},{:.5f}\n", s.t_s,
                       y.x_mm, y.y_mm, y.z_mm, y.rx_deg, y.ry_deg, y.rz_deg, s.leg, s.deviation_mm);
  }
  return csv;
}

// Top view of the commanded and measured path, and the deviation over time.
std::string path_svg(const Run& run) {
  Series commanded{"commanded", {}, {}, "#999999"};
  for (const Leg& leg : run.legs) {
    commanded.x.push_back(leg.from.translation().x());
    commanded.y.push_back(leg.from.translation().y());
  }
  commanded.x.push_back(run.legs.back().to.translation().x());
  commanded.y.push_back(run.legs.back().to.translation().y());
  Series measured{"measured poses", {}, {}, "#d62728", true};
  Series deviation{"distance from the commanded line", {}, {}, "#1f77b4"};
  for (const Sample& s : run.samples) {
    measured.x.push_back(s.pose.translation().x());
    measured.y.push_back(s.pose.translation().y());
    deviation.x.push_back(s.t_s);
    deviation.y.push_back(s.deviation_mm * 1e3);
  }
  return render_svg(
      {Chart{"Flange path, top view", "X (mm)", "Y (mm)", {commanded, measured}, true},
       Chart{"Deviation from the path", "time (s)", "deviation (µm)", {deviation}}});
}

}  // namespace

Command add_demo_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("demo", "run the main job on the virtual cell");
  struct Options {
    std::string manifest;
    std::string out = "seamtrack-demo";
    double side_mm = 40;
    double speed_mm_s = 80;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("--manifest", options->manifest, "cell manifest (default: the virtual cell)")
      ->type_name("FILE");
  cmd->add_option("--out", options->out, "report folder")->capture_default_str()->type_name("DIR");
  cmd->add_option("--side", options->side_mm, "side of the square path in mm")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 500.0));
  cmd->add_option("--speed", options->speed_mm_s, "travel speed in mm/s")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 500.0));
  cmd->footer(R"(Examples:
  seamtrack demo
  seamtrack demo --out /tmp/report --json -)");
  return [options, &global] {
    Output out(global.json);
    const fs::path manifest =
        options->manifest.empty() ? default_manifest() : fs::path(options->manifest);
    out.say("[1/5] checking {}", manifest.string());
    OpenedCell opened = open_cell(manifest, out);
    json result{{"manifest", opened.report}};
    if (!opened.session) return out.finish(result, opened.exit_code);
    const std::unique_ptr<host::Cell>& cell = opened.session->cell;
    out.say("[2/5] cell `{}`: {} component{} configured and active", cell->name(),
            cell->instances().size(), cell->instances().size() == 1 ? "" : "s");
    std::error_code ec;
    fs::create_directories(options->out, ec);
    if (ec) {
      out.fail(make_error(ErrorCode::io, ec.message(), options->out),
               "choose a writable --out DIR");
      return out.finish(result, kRuntimeFailure);
    }
    out.say("[3/5] robot `{}`: square path, {:.0f} mm sides", cell->robot().id(), options->side_mm);
    auto stats = drive_square(cell->robot(), *opened.session->clock, options->side_mm,
                              options->speed_mm_s, out);
    if (!stats) {
      out.fail(stats.error(), "check the robot link; `seamtrack check` validates the manifest");
      return out.finish(result, kRuntimeFailure);
    }
    json run{{"samples", stats->samples.size()},
             {"duration_s", stats->duration_s},
             {"mean_interval_ms", stats->mean_interval_ms},
             {"max_path_deviation_mm", stats->max_path_deviation_mm},
             {"final_error_mm", stats->final_error_mm}};
    result["robot_run"] = run;
    out.say(
        "      {} poses in {:.2f} s (every {:.1f} ms); max deviation from the path {:.3f} mm, "
        "final error {:.3f} mm",
        stats->samples.size(), stats->duration_s, stats->mean_interval_ms,
        stats->max_path_deviation_mm, stats->final_error_mm);
    const fs::path dir(options->out);
    // The scene with the head's datasheet: what an uncalibrated head measures.
    std::string scanned = "";
    if (opened.session->world && cell->sensor()) {
      out.say("[4/5] sensor `{}`: scanning the scene with the datasheet (not yet calibrated)",
              cell->sensor()->id());
      auto nominal = choose_calibration("nominal", *opened.session);
      auto scan = nominal ? scan_scene(*opened.session, *nominal, "nominal", dir / "scan", out)
                          : Result<json>(nominal.error());
      if (!scan) {
        out.fail(scan.error());
        return out.finish(result, kRuntimeFailure);
      }
      result["scan"] = *scan;
      scanned = ", scan/ (points.ply, depth images)";
    }
    (void)cell->deactivate();
    out.say("[5/5] writing the report");
    for (const auto& [name, text] :
         {std::pair{"summary.json", json_text(result)}, std::pair{"poses.csv", poses_csv(*stats)},
          std::pair{"path.svg", path_svg(*stats)}})
      if (Status s = write_file_atomically(dir / name, text); !s) {
        out.fail(s.error());
        return out.finish(result, kRuntimeFailure);
      }
    out.say("report: {} (summary.json, poses.csv, path.svg{})", options->out, scanned);
    result["report_dir"] = options->out;
    return out.finish(result, kSuccess);
  };
}

}  // namespace seamtrack::cli
