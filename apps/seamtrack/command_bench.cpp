// seamtrack bench …: performance measurements that run their baseline side by side in one process
// and print ratios (never a timed unit test).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <numbers>

#include "calibration_job.hpp"
#include "cell_session.hpp"
#include "commands.hpp"
#include "extraction_bench.hpp"
#include "hses_bench.hpp"
#include "line_extraction.hpp"
#include "output.hpp"
#include "seamtrack/capabilities/sensor_health.hpp"
#include "seamtrack/host/instance.hpp"
#include "seamtrack/host/manifest.hpp"
#include "seamtrack/host/plugin_registry.hpp"
#include "seamtrack/virtual/renderer.hpp"
#include "tracking_bench.hpp"

namespace seamtrack::cli {

using nlohmann::json;

namespace {

struct RenderingOptions {
  int poses = 15;
  int profiles_per_pose = 500;
  std::string mode = "image";
};

// The calibration's pose set over the small plate: three distances (focus -60, 0, +60 mm) times
// five orientations (level, +-10 deg about X and about Y), each a pass along X of profiles 0.15 mm
// apart. Every frame is traced, rendered and extracted and then dropped: memory stays that of one
// frame.
Result<json> bench_rendering(const RenderingOptions& o, const Output& out) {
  virtual_cell::WorldConfig config;
  config.scene = "cone-plate-small";
  auto world = virtual_cell::World::create(config);
  if (!world) return world.error();
  const virtual_cell::CameraSettings camera;
  virtual_cell::LaserRenderer renderer((*world)->shared_scene(), (*world)->true_sensor(), camera,
                                       (*world)->noise(), 1);
  const sensors::LineExtractor extractor;
  std::vector<virtual_cell::StripeColumn> columns;
  std::vector<std::uint8_t> image;
  std::vector<ProfilePoint> points;
  const world::ScanPass pass = (*world)->scene().scan_passes().front();
  const double tilts[5][2] = {{0, 0}, {10, 0}, {-10, 0}, {0, 10}, {0, -10}};
  std::size_t lit = 0;
  std::uint64_t frame = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int pose = 0; pose < o.poses; ++pose) {
    const double distance = 60.0 * (pose / 5 - 1);
    Pose sensor = virtual_cell::sensor_pose_on_pass(pass, 0);
    sensor.linear() =
        sensor.linear() *
        (Eigen::AngleAxisd(tilts[pose % 5][0] * std::numbers::pi / 180, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(tilts[pose % 5][1] * std::numbers::pi / 180, Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    const Eigen::Vector3d step = (pass.to - pass.from).normalized() * 0.15;
    sensor.translation() -= distance * sensor.linear().col(2);
    for (int k = 0; k < o.profiles_per_pose; ++k, ++frame) {
      renderer.trace(sensor, columns);
      if (o.mode == "image") {
        renderer.render(columns, frame, image);
        points = extractor.extract({image.data(), camera.width, camera.height, camera.width});
      } else {
        renderer.profile(columns, frame, points);
      }
      lit += points.size();
      sensor.translation() += step;
    }
    out.say("  pose {:>2}/{}: {:+.0f} mm, tilt ({:+.0f}, {:+.0f}) deg", pose + 1, o.poses, distance,
            tilts[pose % 5][0], tilts[pose % 5][1]);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return json{{"frames", frame},    {"mode", o.mode},
              {"seconds", seconds}, {"frames_per_s", double(frame) / seconds},
              {"points", lit},      {"peak_rss_mb", double(usage.ru_maxrss) / 1024.0}};
}

std::filesystem::path default_calibration_manifest() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path installed =
      exe.parent_path().parent_path() / SEAMTRACK_INSTALL_CELLS_DIR / "calibrate-small-plate.yaml";
  if (!ec && std::filesystem::exists(installed)) return installed;
  return std::filesystem::path(SEAMTRACK_SOURCE_CELLS_DIR) / "calibrate-small-plate.yaml";
}

host::OptimiserInstance* optimiser_of_plugin(host::Cell& cell, std::string_view plugin) {
  for (const auto& o : cell.optimisers())
    if (o->plugin().name == plugin) return o.get();
  return nullptr;
}

// The Ceres solve and the Powell baseline on one virtual data set: the same scans, the same
// detections (made once, with the start parameters), the same start and priors.
Result<json> bench_calibration(const std::filesystem::path& manifest, const Output& out) {
  OpenedCell opened = open_cell(manifest, out);
  if (!opened.session)
    return make_error(ErrorCode::invalid_argument, "the bench's cell did not open", manifest);
  CellSession& session = *opened.session;
  auto settings = parse_calibration_settings(session.check.manifest.calibration);
  if (!settings) return settings.error();
  host::OptimiserInstance* lm = optimiser_of_plugin(*session.cell, "calibration-lm");
  host::OptimiserInstance* powell = optimiser_of_plugin(*session.cell, "calibration-powell");
  if (!lm || !powell)
    return make_error(ErrorCode::invalid_argument,
                      "the bench needs both optimisers, calibration-lm and calibration-powell",
                      manifest);
  settings->holdout_poses = 0;
  auto setup = prepare_calibration(session, *settings, out);
  if (!setup) return setup.error();
  const auto detect_started = std::chrono::steady_clock::now();
  auto observed = observe(*setup->detectors, setup->scans, setup->start, false);
  if (!observed) return observed.error();
  const double detection_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - detect_started).count();
  out.say("  {} reference points detected in {:.2f} s", observed->rows.size(), detection_s);
  const std::uint64_t seed = session.world ? session.world->seed() : 1;
  auto solve = [&](host::OptimiserInstance& optimiser,
                   const char* name) -> Result<std::pair<double, ConeCalibrationProblem>> {
    ConeCalibrationProblem problem = calibration_problem(*setup, *settings, seed);
    problem.observations = observed->rows;
    const auto started = std::chrono::steady_clock::now();
    auto summary = optimiser.optimise(problem);
    if (!summary) return summary.error();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    out.say("  {:<7} {:7.2f} s  DEV {:.4f} mm  {}", name, seconds, problem.dev_mm,
            summary->brief_report());
    return std::pair{seconds, std::move(problem)};
  };
  auto by_lm = solve(*lm, "lm");
  if (!by_lm) return by_lm.error();
  auto by_powell = solve(*powell, "powell");
  if (!by_powell) return by_powell.error();
  // DEV of both solutions over the same rows (all of them: the optimisers may reject others).
  const double lm_all = mean_deviation_mm(by_lm->second.solution, observed->rows);
  const double powell_all = mean_deviation_mm(by_powell->second.solution, observed->rows);
  json result = {{"lm_s", by_lm->first},
                 {"powell_s", by_powell->first},
                 {"speedup", by_powell->first / by_lm->first},
                 {"lm_dev_mm", by_lm->second.dev_mm},
                 {"powell_dev_mm", by_powell->second.dev_mm},
                 {"lm_dev_all_rows_mm", lm_all},
                 {"powell_dev_all_rows_mm", powell_all},
                 {"detection_s", detection_s},
                 {"reference_points", observed->rows.size()},
                 {"lm_evaluations", by_lm->second.evaluations},
                 {"powell_evaluations", by_powell->second.evaluations}};
  if (session.world) {
    const model::Parameters truth = session.world->true_sensor();
    auto prediction = [&](const model::Parameters& p) {
      double sum = 0;
      for (const auto& o : observed->rows)
        sum += (model::user_point(p.data(), o.flange_in_base, o.u_px, o.v_px) -
                model::user_point(truth.data(), o.flange_in_base, o.u_px, o.v_px))
                   .squaredNorm();
      return std::sqrt(sum / double(observed->rows.size()));
    };
    result["lm_truth_rms_mm"] = prediction(by_lm->second.solution);
    result["powell_truth_rms_mm"] = prediction(by_powell->second.solution);
  }
  return result;
}

struct AcquisitionOptions {
  double rate_hz = 210;
  int profiles = 300;
  int in_flight = 4;
};

// One run of the laser-profilometer plugin in real time on its simulated hardware (the fake GigE
// Vision camera on 127.0.0.1, the simulated head and trigger line): profiles per second, the
// edge-to-profile latency and the drops, with `in_flight` exposures awaiting their frames.
Result<json> acquisition_run(const std::shared_ptr<host::PluginLibrary>& library,
                             const AcquisitionOptions& o, int in_flight) {
  std::vector<host::Diagnostic> diagnostics;
  const ParamSet params = host::validate_params(
      YAML::Load(
          fmt::format("{{ frame_rate_hz: {}, exposures_in_flight: {} }}", o.rate_hz, in_flight)),
      library->info(), "params", {}, diagnostics);
  if (!diagnostics.empty())
    return make_error(ErrorCode::invalid_argument, diagnostics.front().message);
  auto sensor = host::instantiate<host::SensorInstance>(library, "head");
  if (!sensor) return sensor.error();
  if (Status s = (*sensor)->configure(params); !s) return s.error();
  if (Status s = (*sensor)->activate(); !s) return s.error();
  std::vector<double> latency_ms;
  Timestamp first, last;
  for (int k = 0; k < o.profiles; ++k) {
    auto p = (*sensor)->next_profile(std::chrono::seconds(2));
    if (!p) return p.error();
    latency_ms.push_back(
        std::chrono::duration<double, std::milli>(Timestamp::now() - p->trigger_time).count());
    (k == 0 ? first : last) = p->trigger_time;
  }
  const SensorHealthReport health = (*sensor)->capability<SensorHealth>()->health();
  (void)(*sensor)->deactivate();
  std::sort(latency_ms.begin(), latency_ms.end());
  const double seconds = std::chrono::duration<double>(last - first).count();
  return json{{"profiles_per_s", (o.profiles - 1) / seconds},
              {"latency_median_ms", latency_ms[latency_ms.size() / 2]},
              {"latency_p99_ms", latency_ms[latency_ms.size() * 99 / 100]},
              {"dropped", health.dropped_frames}};
}

// Exposures one at a time (each waits for its frame) beside exposures in flight, same rate.
Result<json> bench_acquisition(const AcquisitionOptions& o, const Output& out) {
  host::PluginRegistry registry;
  registry.scan(host::standard_search_dirs({}, "none"));
  auto library = registry.find("laser-profilometer");
  if (!library) return library.error();
  json result = {{"rate_hz", o.rate_hz}, {"profiles", o.profiles}, {"in_flight", o.in_flight}};
  for (const int in_flight : {1, o.in_flight}) {
    auto run = acquisition_run(*library, o, in_flight);
    if (!run) return run.error();
    out.say(
        "  {} in flight: {:6.1f} profiles/s, latency median {:.1f} ms, p99 {:.1f} ms, {} "
        "dropped",
        in_flight, (*run)["profiles_per_s"].get<double>(),
        (*run)["latency_median_ms"].get<double>(), (*run)["latency_p99_ms"].get<double>(),
        (*run)["dropped"].get<std::uint64_t>());
    result[in_flight == 1 ? "one_at_a_time" : "in_flight_run"] = *run;
  }
  result["speedup"] = result["in_flight_run"]["profiles_per_s"].get<double>() /
                      result["one_at_a_time"]["profiles_per_s"].get<double>();
  return result;
}

}  // namespace

Command add_bench_command(CLI::App& app, const GlobalOptions& global) {
  auto* bench = app.add_subcommand("bench", "performance measurements with baselines and ratios");
  bench->require_subcommand(1);
  auto* extraction = bench->add_subcommand(
      "extraction",
      "laser-line extraction on 1280 x 1024 frames: ours, a memory floor and an OpenCV baseline");
  auto options = std::make_shared<sensors::ExtractionBenchOptions>();
  extraction->add_option("--seconds", options->seconds_per_measurement, "seconds per measurement")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 60.0));
  extraction->add_option("--frames", options->frames, "distinct frames, reused round-robin")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  extraction
      ->add_option("--threads", options->threads, "threads for the scaling run (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  extraction->footer(R"(Example:
  seamtrack bench extraction --json bench.json
floor_ratio is our time per frame over the floor's (one pass reading every byte);
speedup_vs_baseline is the OpenCV baseline's time over ours; both single-threaded.)");
  auto* rendering = bench->add_subcommand(
      "rendering",
      "the virtual head: a 15-pose scan set of the small plate, traced, rendered and "
      "extracted frame by frame");
  auto render_options = std::make_shared<RenderingOptions>();
  rendering->add_option("--poses", render_options->poses, "poses (passes)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  rendering->add_option("--profiles", render_options->profiles_per_pose, "profiles per pose")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  rendering->add_option("--mode", render_options->mode, "image or profile")
      ->capture_default_str()
      ->check(CLI::IsMember({"image", "profile"}));
  auto* calibration = bench->add_subcommand(
      "calibration",
      "the Ceres calibration solve against the paper's Powell, from the same detections");
  auto calibration_manifest = std::make_shared<std::string>();
  calibration
      ->add_option("--manifest", *calibration_manifest,
                   "a virtual cell with both optimisers (default: "
                   "examples/cells/calibrate-small-plate.yaml)")
      ->type_name("FILE");
  calibration->footer(R"(Example:
  seamtrack bench calibration --json bench.json
JSON: lm_s, powell_s, speedup (powell_s / lm_s), lm_dev_mm, powell_dev_mm, detection_s, and on
the virtual cell the RMS distance of each solution's points from the truth's.)");
  auto* hses = bench->add_subcommand(
      "hses", "the Yaskawa HSES client against the controller emulator, beside a bare UDP echo");
  auto hses_options = std::make_shared<yaskawa::HsesBenchOptions>();
  hses->add_option("--seconds", hses_options->seconds, "seconds per measurement")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 60.0));
  hses->footer(R"(Example:
  seamtrack bench hses --json bench.json
JSON: round_trips_per_s (0x75 position reads, emulator without reply delay, loopback),
floor_round_trips_per_s (the same sizes echoed by a bare UDP thread), floor_ratio, and
client_overhead_us (the client's encode, decode, match and parse per read, no network).)");
  auto* acquisition = bench->add_subcommand(
      "acquisition",
      "the laser-profilometer plugin in real time on its simulated hardware: exposures one at a "
      "time beside exposures in flight");
  auto acquisition_options = std::make_shared<AcquisitionOptions>();
  acquisition->add_option("--rate", acquisition_options->rate_hz, "exposures per second")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 2000.0));
  acquisition->add_option("--profiles", acquisition_options->profiles, "profiles per run")
      ->capture_default_str()
      ->check(CLI::Range(10, 100000));
  acquisition->add_option("--in-flight", acquisition_options->in_flight, "exposures in flight")
      ->capture_default_str()
      ->check(CLI::Range(2, 6));
  acquisition->footer(R"(Example:
  seamtrack bench acquisition --rate 210 --json bench.json
JSON: one_at_a_time and in_flight_run (each profiles_per_s, latency_median_ms and latency_p99_ms
from trigger edge to profile, dropped), speedup (profiles per second, in flight over one at a time).)");
  auto* tracking = bench->add_subcommand(
      "tracking",
      "a 1 kHz profile stream through the lap-seam detector, the look-ahead buffer, the tracker "
      "and path correction, beside detection alone");
  auto tracking_options = std::make_shared<TrackingBenchOptions>();
  tracking->add_option("--rate", tracking_options->rate_hz, "profiles per second")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 20000.0));
  tracking->add_option("--profiles", tracking_options->profiles, "profiles per run")
      ->capture_default_str()
      ->check(CLI::Range(100, 1000000));
  tracking->add_option("--points", tracking_options->points, "points per profile")
      ->capture_default_str()
      ->check(CLI::Range(64, 8192));
  tracking->footer(R"(Example:
  seamtrack bench tracking --json bench.json
JSON: latency_median_ms, latency_p99_ms (trigger stamp to the correction accepted by the robot
link), profiles_per_s, dropped, stages_median_us, and detection_only (the baseline: the same
stream through detection alone) with p99_ratio (chain over baseline).)");
  return [options, extraction, rendering, render_options, calibration, calibration_manifest, hses,
          hses_options, acquisition, acquisition_options, tracking, tracking_options, &global] {
    Output out(global.json);
    if (tracking->parsed()) {
      out.say("bench tracking: {:.0f} Hz, {} profiles of {} points per run, lap-seam detector",
              tracking_options->rate_hz, tracking_options->profiles, tracking_options->points);
      auto r = bench_tracking(*tracking_options, out);
      if (!r) {
        out.fail(r.error());
        return out.finish({{"error", r.error().what()}}, exit_code_for(r.error()));
      }
      out.say("tracking p99 {:.3f} ms ({:.2f}x detection alone), {:.0f} profiles/s",
              (*r)["latency_p99_ms"].get<double>(), (*r)["p99_ratio"].get<double>(),
              (*r)["profiles_per_s"].get<double>());
      return out.finish(*r, kSuccess);
    }
    if (acquisition->parsed()) {
      out.say(
          "bench acquisition: laser-profilometer, fake camera on 127.0.0.1, {:.0f} Hz, {} "
          "profiles per run",
          acquisition_options->rate_hz, acquisition_options->profiles);
      auto r = bench_acquisition(*acquisition_options, out);
      if (!r) {
        out.fail(r.error());
        return out.finish({{"error", r.error().what()}}, exit_code_for(r.error()));
      }
      out.say("in flight {:.2f}x the profiles per second of one at a time",
              (*r)["speedup"].get<double>());
      return out.finish(*r, kSuccess);
    }
    if (hses->parsed()) {
      out.say("bench hses: {:.1f} s per measurement, 127.0.0.1", hses_options->seconds);
      auto r = yaskawa::run_hses_bench(*hses_options);
      if (!r) {
        out.fail(r.error());
        return out.finish({{"error", r.error().what()}}, exit_code_for(r.error()));
      }
      out.say("  client + emulator {:>9.0f} round trips/s", r->round_trips_per_s);
      out.say("  bare UDP echo     {:>9.0f} round trips/s   ratio {:.2f}",
              r->floor_round_trips_per_s, r->floor_ratio);
      out.say("  client overhead   {:>9.2f} us per read (no network)", r->client_overhead_us);
      return out.finish({{"round_trips_per_s", r->round_trips_per_s},
                         {"floor_round_trips_per_s", r->floor_round_trips_per_s},
                         {"floor_ratio", r->floor_ratio},
                         {"client_overhead_us", r->client_overhead_us}},
                        kSuccess);
    }
    if (calibration->parsed()) {
      const std::filesystem::path manifest = calibration_manifest->empty()
                                                 ? default_calibration_manifest()
                                                 : std::filesystem::path(*calibration_manifest);
      out.say("bench calibration on {}", manifest.string());
      auto r = bench_calibration(manifest, out);
      if (!r) {
        out.fail(r.error());
        return out.finish({{"error", r.error().what()}}, exit_code_for(r.error()));
      }
      out.say("Ceres {:.2f} s, Powell {:.2f} s: {:.1f}x faster; DEV {:.4f} vs {:.4f} mm",
              (*r)["lm_s"].get<double>(), (*r)["powell_s"].get<double>(),
              (*r)["speedup"].get<double>(), (*r)["lm_dev_mm"].get<double>(),
              (*r)["powell_dev_mm"].get<double>());
      return out.finish(*r, kSuccess);
    }
    if (rendering->parsed()) {
      out.say("bench rendering: {} poses x {} profiles, {} mode", render_options->poses,
              render_options->profiles_per_pose, render_options->mode);
      auto r = bench_rendering(*render_options, out);
      if (!r) {
        out.fail(r.error());
        return out.finish({{"error", r.error().what()}}, exit_code_for(r.error()));
      }
      out.say("{} frames in {:.2f} s ({:.0f} frames/s), peak memory {:.0f} MB",
              (*r)["frames"].get<std::uint64_t>(), (*r)["seconds"].get<double>(),
              (*r)["frames_per_s"].get<double>(), (*r)["peak_rss_mb"].get<double>());
      return out.finish(*r, kSuccess);
    }
    out.say("bench extraction: {} frames of {}x{}, {:.1f} s per measurement", options->frames,
            options->width, options->height, options->seconds_per_measurement);
    auto r = sensors::run_extraction_bench(*options);
    if (!r) {
      out.fail(r.error());
      return out.finish({{"error", r.error().what()}}, exit_code_for(r.error()));
    }
    out.say("  ours      {:>9.0f} frames/s  (one core)", r->frames_per_s);
    out.say("  floor     {:>9.0f} frames/s  (read every byte once)   ratio {:.2f}",
            r->floor_frames_per_s, r->floor_ratio);
    out.say(
        "  baseline  {:>9.0f} frames/s  (OpenCV column max + 3-point Gaussian)   speed-up {:.1f}x",
        r->baseline_frames_per_s, r->speedup_vs_baseline);
    out.say("  ours on {} threads {:>9.0f} frames/s  (scaling {:.2f}x)", r->threads,
            r->threaded_frames_per_s, r->scaling);
    out.say("  accuracy: rms {:.4f} px (baseline {:.4f} px)", r->rms_error_px,
            r->baseline_rms_error_px);
    return out.finish({{"frames_per_s", r->frames_per_s},
                       {"floor_frames_per_s", r->floor_frames_per_s},
                       {"baseline_frames_per_s", r->baseline_frames_per_s},
                       {"floor_ratio", r->floor_ratio},
                       {"speedup_vs_baseline", r->speedup_vs_baseline},
                       {"threads", r->threads},
                       {"threaded_frames_per_s", r->threaded_frames_per_s},
                       {"scaling", r->scaling},
                       {"rms_error_px", r->rms_error_px},
                       {"baseline_rms_error_px", r->baseline_rms_error_px},
                       {"width", r->width},
                       {"height", r->height}},
                      kSuccess);
  };
}

}  // namespace seamtrack::cli
