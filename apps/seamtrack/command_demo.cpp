// seamtrack demo: the main job on the virtual cell, the whole story in one command. With
// --manifest it runs the first steps on any cell instead: validate the manifest, bring every
// component through its lifecycle, drive the robot link around a square while sampling its pose
// stream, scan the scene with the datasheet.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "calibration_job.hpp"
#include "cell_session.hpp"
#include "commands.hpp"
#include "lap_validation.hpp"
#include "manifest_report.hpp"
#include "output.hpp"
#include "scan_job.hpp"
#include "seamtrack/host/cell.hpp"
#include "svg_chart.hpp"
#include "weld_job.hpp"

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

namespace {

fs::path examples_dir() {
  return default_manifest().parent_path().parent_path();  // examples/ (or share/seamtrack/)
}

// The first steps on one cell (--manifest): check, lifecycle, a square, a scan.
int run_cell_demo(const fs::path& manifest, const fs::path& dir, double side_mm, double speed_mm_s,
                  const Output& out) {
  out.say("[1/5] checking {}", manifest.string());
  OpenedCell opened = open_cell(manifest, out);
  json result{{"manifest", opened.report}};
  if (!opened.session) return out.finish(result, opened.exit_code);
  const std::unique_ptr<host::Cell>& cell = opened.session->cell;
  out.say("[2/5] cell `{}`: {} component{} configured and active", cell->name(),
          cell->instances().size(), cell->instances().size() == 1 ? "" : "s");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    out.fail(make_error(ErrorCode::io, ec.message(), dir), "choose a writable --out DIR");
    return out.finish(result, kRuntimeFailure);
  }
  out.say("[3/5] robot `{}`: square path, {:.0f} mm sides", cell->robot().id(), side_mm);
  auto stats = drive_square(cell->robot(), *opened.session->clock, side_mm, speed_mm_s, out);
  if (!stats) {
    out.fail(stats.error(), "check the robot link; `seamtrack check` validates the manifest");
    return out.finish(result, kRuntimeFailure);
  }
  result["robot_run"] = {{"samples", stats->samples.size()},
                         {"duration_s", stats->duration_s},
                         {"mean_interval_ms", stats->mean_interval_ms},
                         {"max_path_deviation_mm", stats->max_path_deviation_mm},
                         {"final_error_mm", stats->final_error_mm}};
  out.say(
      "      {} poses in {:.2f} s (every {:.1f} ms); max deviation from the path {:.3f} mm, "
      "final error {:.3f} mm",
      stats->samples.size(), stats->duration_s, stats->mean_interval_ms,
      stats->max_path_deviation_mm, stats->final_error_mm);
  std::string scanned;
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
  out.say("report: {} (summary.json, poses.csv, path.svg{})", dir.string(), scanned);
  result["report_dir"] = dir.string();
  return out.finish(result, kSuccess);
}

// The story: calibrate the head on the cone plate, validate the lap-seam edge with that
// calibration, run the multilayer pipe job with it; the robot is the Yaskawa plugin against the
// emulated controller throughout. One folder, one index page.
int run_story(const fs::path& dir, int repeats, const Output& out) {
  const auto started = std::chrono::steady_clock::now();
  const fs::path cells = examples_dir() / "cells", jobs = examples_dir() / "jobs";
  json result{{"report_dir", dir.string()}};
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    out.fail(make_error(ErrorCode::io, ec.message(), dir), "choose a writable --out DIR");
    return out.finish(result, kRuntimeFailure);
  }
  const auto failed = [&](const Error& e, int code, const char* next) {
    out.fail(e, next);
    result["error"] = e.what();
    return out.finish(result, code);
  };

  // 1. Calibration.
  const fs::path calibration_dir = dir / "calibration";
  out.say("[1/4] calibrating the head on the small cone plate ({})",
          (cells / "calibrate-small-plate-yaskawa.yaml").string());
  {
    OpenedCell opened = open_cell(cells / "calibrate-small-plate-yaskawa.yaml", out);
    if (!opened.session) return out.finish(result, opened.exit_code);
    auto settings = parse_calibration_settings(opened.session->check.manifest.calibration);
    if (!settings) return failed(settings.error(), kInvalidInput, "");
    auto calibrated = run_calibration(*opened.session, *settings, calibration_dir, out);
    if (!calibrated) return failed(calibrated.error(), exit_code_for(calibrated.error()), "");
    result["calibration"] = {{"accepted", (*calibrated)["accepted"]},
                             {"dev_mm", (*calibrated)["dev_mm"]},
                             {"residuals_mm", (*calibrated)["residuals_mm"]},
                             {"processing_s", (*calibrated)["processing_s"]},
                             {"report", (*calibrated).value("report", "")}};
    if (!(*calibrated)["accepted"].get<bool>())
      return failed(make_error(ErrorCode::invalid_state, "the calibration was not accepted",
                               calibration_dir.string()),
                    kRuntimeFailure, "see the calibration report");
  }
  const std::string calibration_file = (calibration_dir / "calibration.json").string();

  // 2. The lap-seam edge, the paper's validation.
  out.say("[2/4] validating the lap-seam edge with that calibration ({} repeats per pose)",
          repeats);
  {
    OpenedCell opened = open_cell(cells / "validate-lap-seam-yaskawa.yaml", out);
    if (!opened.session) return out.finish(result, opened.exit_code);
    auto p = choose_calibration(calibration_file, *opened.session);
    if (!p) return failed(p.error(), exit_code_for(p.error()), "");
    LapValidationOptions options;
    options.repeats = repeats;
    auto validated =
        validate_lap_seam(*opened.session, *p, calibration_file, options, dir / "lap-seam", out);
    if (!validated) return failed(validated.error(), exit_code_for(validated.error()), "");
    result["lap_seam"] = {{"passed", (*validated)["passed"]},
                          {"poses", (*validated)["poses"]},
                          {"plot", (*validated)["plot"]}};
  }

  // 3. The multilayer pipe job.
  out.say("[3/4] the multilayer pipe job ({})", (jobs / "weld-pipe.yaml").string());
  {
    auto job = read_weld_job(jobs / "weld-pipe.yaml");
    if (!job) return failed(job.error(), exit_code_for(job.error()), "");
    job->cell = cells / "weld-pipe-yaskawa.yaml";
    job->calibration = calibration_file;
    OpenedCell opened = open_cell(job->cell, out);
    if (!opened.session) return out.finish(result, opened.exit_code);
    auto welded = run_weld_job(*opened.session, *job, dir / "weld", {}, out);
    if (!welded) return failed(welded.error(), exit_code_for(welded.error()), "");
    json summary = *welded;
    summary.erase("sections");
    summary.erase("layer_plan");
    result["weld"] = summary;
  }

  // 4. One page for all of it.
  out.say("[4/4] writing the report");
  const json& cal = result["calibration"];
  const json& weld = result["weld"];
  std::string poses;
  for (const json& pose : result["lap_seam"]["poses"])
    poses += fmt::format(
        "<tr><td>{}</td><td>{:+.4f}</td><td>{:+.4f}</td><td>{:.4f}</td><td>{:.4f}</td></tr>",
        xml_escape(pose["name"].get<std::string>()), pose["accuracy_y_mm"].get<double>(),
        pose["accuracy_z_mm"].get<double>(), pose["repeatability_y_mm"].get<double>(),
        pose["repeatability_z_mm"].get<double>());
  const std::string html = fmt::format(
      "<!doctype html><html><head><meta charset=\"utf-8\"><title>seamtrack demo</title>"
      "<style>body{{font-family:sans-serif;max-width:960px;margin:2em auto}}"
      "table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px "
      "8px;text-align:right}}"
      "</style></head><body><h1>seamtrack on the virtual cell</h1>"
      "<p>The robot is the Yaskawa HSES plugin against an emulated YRC1000 on the loopback; the "
      "head is the virtual profilometer with seeded manufacturing tolerances.</p>"
      "<h2>1. Calibration</h2><p>All 24 parameters from the small cone plate: DEV {:.4f} mm, "
      "residual stdev X {:.4f}, Y {:.4f}, Z {:.4f} mm, solved in {:.2f} s. "
      "<a href=\"calibration/report/report.html\">The calibration report</a>.</p>"
      "<h2>2. The lap-seam edge</h2><p>The paper's validation with that calibration ({}):</p>"
      "<table><tr><th>pose</th><th>accuracy Y (mm)</th><th>accuracy Z (mm)</th>"
      "<th>repeatability Y (mm)</th><th>repeatability Z (mm)</th></tr>{}</table>"
      "<p><img src=\"lap-seam/lap-seam-validation.png\" width=\"800\"></p>"
      "<h2>3. The multilayer pipe job</h2><p>{} layers, {} beads; fill within {:.2f} % of the "
      "target area in every section; the final surface within {:.3f} mm of the target; ISO 5817 "
      "level {}: <b>{}</b>. <a href=\"weld/weld.html\">The weld report</a>.</p>"
      "<p><img src=\"weld/gap-speed.png\" width=\"800\"></p>"
      "<p><img src=\"weld/profiles-1.png\" width=\"800\"></p>"
      "<p>Everything as JSON: <a href=\"summary.json\">summary.json</a>.</p></body></html>\n",
      cal["dev_mm"].get<double>(), cal["residuals_mm"]["x"]["std"].get<double>(),
      cal["residuals_mm"]["y"]["std"].get<double>(), cal["residuals_mm"]["z"]["std"].get<double>(),
      cal["processing_s"].get<double>(),
      result["lap_seam"]["passed"].get<bool>() ? "every pose within the targets"
                                               : "some poses outside the targets",
      poses, weld["layers"].get<int>(), weld["beads"].get<int>(),
      weld["fill_error_max_pct"].get<double>(), weld["max_deviation_mm"].get<double>(),
      weld["inspection"]["level"].get<std::string>(),
      weld["inspection"]["passed"].get<bool>() ? "passed" : "failed");
  result["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  for (const auto& [name, text] :
       {std::pair{"index.html", html}, std::pair{"summary.json", json_text(result)}})
    if (Status s = write_file_atomically(dir / name, text); !s)
      return failed(s.error(), kRuntimeFailure, "");
  out.say("report: {} ({:.0f} s)", (dir / "index.html").string(), result["seconds"].get<double>());
  const bool passed = result["weld"]["inspection"]["passed"].get<bool>();
  return out.finish(result, passed ? kSuccess : kRuntimeFailure);
}

}  // namespace

Command add_demo_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "demo",
      "the main job on the virtual cell: calibrate, validate the lap-seam edge, weld the pipe");
  struct Options {
    std::string manifest;
    std::string out = "seamtrack-demo";
    double side_mm = 40;
    double speed_mm_s = 80;
    int repeats = 10;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("--out", options->out, "report folder")->capture_default_str()->type_name("DIR");
  cmd->add_option("--repeats", options->repeats, "repeats per pose of the lap-seam validation")
      ->capture_default_str()
      ->check(CLI::Range(2, 100));
  cmd->add_option("--manifest", options->manifest,
                  "instead of the story: the first steps on this cell (check, lifecycle, a square "
                  "path, a scan with the datasheet)")
      ->type_name("FILE");
  cmd->add_option("--side", options->side_mm, "with --manifest: side of the square path in mm")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 500.0));
  cmd->add_option("--speed", options->speed_mm_s, "with --manifest: travel speed in mm/s")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 500.0));
  cmd->footer(R"(Examples:
  seamtrack demo                       calibrate, validate, weld: OUT/index.html links everything
  seamtrack demo --repeats 3 --json -
  seamtrack demo --manifest examples/cells/virtual-cell.yaml --out first-steps
The story's cells are examples/cells/calibrate-small-plate-yaskawa.yaml,
validate-lap-seam-yaskawa.yaml and weld-pipe-yaskawa.yaml, the job examples/jobs/weld-pipe.yaml.
JSON: calibration (accepted, dev_mm, residuals_mm, processing_s), lap_seam (passed, poses), weld
(layers, beads, fill_error_max_pct, max_deviation_mm, inspection), seconds. Exit code 1 when the
weld's inspection fails.)");
  return [options, &global] {
    Output out(global.json);
    if (!options->manifest.empty())
      return run_cell_demo(options->manifest, options->out, options->side_mm, options->speed_mm_s,
                           out);
    return run_story(options->out, options->repeats, out);
  };
}

}  // namespace seamtrack::cli
