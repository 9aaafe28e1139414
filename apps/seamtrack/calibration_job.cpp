#include "calibration_job.hpp"

#include <sys/resource.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <set>
#include <tuple>

#include "point_cloud.hpp"
#include "report/calibration_report.hpp"
#include "scanner.hpp"
#include "seamtrack/calibration.hpp"
#include "seamtrack/capabilities/sensor_model.hpp"
#include "seamtrack/history/history.hpp"
#include "seamtrack/problems/cone_calibration.hpp"
#include "seamtrack/world/cone_plate.hpp"

namespace seamtrack::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// CPU seconds of the whole process so far (every thread): beside the wall time, a measure of the
// work that a busy machine does not inflate.
double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// The process's page faults so far (minor ones: fresh memory, not disk). On a virtual machine
// each costs 5 to 10 us, so the processing's count is reported next to its time.
long process_page_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

}  // namespace

Result<Observations> observe(host::DetectorPool& detectors, std::vector<PoseScan>& scans,
                             const model::Parameters& p, bool holdout) {
  Observations result;
  std::vector<std::size_t> chosen;
  std::vector<const Scan*> inputs;
  for (std::size_t s = 0; s < scans.size(); ++s) {
    if (scans[s].plan.holdout != holdout) continue;
    scans[s].scan.parameters = p;
    chosen.push_back(s);
    inputs.push_back(&scans[s].scan);
  }
  std::vector<Result<Detection>> detections = detectors.detect_all(inputs);
  for (std::size_t n = 0; n < chosen.size(); ++n) {
    const std::size_t s = chosen[n];
    PoseScan& pose_scan = scans[s];
    auto& detection = detections[n];
    if (!detection) return detection.error();
    std::size_t found = 0;
    for (const Feature& f : detection->features) {
      if (f.type != "cone-centre") {
        ++result.rejected_cones;
        continue;
      }
      auto measure = [&](const char* name) {
        const auto it = f.measures.find(name);
        return it == f.measures.end() ? NAN : it->second;
      };
      const double at = measure("profile");
      const auto& poses = pose_scan.scan.poses;
      if (!std::isfinite(at) || at < 0 || at >= double(poses.size() - 1)) continue;
      const auto k = static_cast<std::size_t>(at);
      ReferenceObservation o;
      o.u_px = measure("u_px");
      o.v_px = measure("v_px");
      o.flange_in_base = interpolate(poses[k].pose, poses[k + 1].pose, at - double(k));
      o.reference_mm = {measure("reference_x_mm"), measure("reference_y_mm"),
                        measure("reference_z_mm")};
      o.scan = static_cast<int>(s);
      o.hole_i = static_cast<int>(measure("hole_i"));
      o.hole_j = static_cast<int>(measure("hole_j"));
      if (!std::isfinite(o.u_px) || !o.reference_mm.allFinite()) continue;
      result.rows.push_back(o);
      ++found;
    }
    if (found == 0)
      result.notes.push_back(fmt::format("pose {} ({}): no cone indexed: {}", s + 1,
                                         pose_scan.plan.name, detection->message));
  }
  return result;
}

namespace {

// The largest image-point change of the cones seen in both rounds, and how many were not.
std::pair<double, std::size_t> observation_change(const std::vector<ReferenceObservation>& a,
                                                  const std::vector<ReferenceObservation>& b) {
  std::map<std::tuple<int, int, int>, const ReferenceObservation*> before;
  for (const auto& o : a) before[{o.scan, o.hole_i, o.hole_j}] = &o;
  double worst = 0;
  std::size_t unmatched = 0;
  for (const auto& o : b) {
    const auto it = before.find({o.scan, o.hole_i, o.hole_j});
    if (it == before.end()) {
      ++unmatched;
      continue;
    }
    worst = std::max(worst, std::hypot(o.u_px - it->second->u_px, o.v_px - it->second->v_px));
  }
  return {worst,
          unmatched + (a.size() > b.size() - unmatched ? a.size() - (b.size() - unmatched) : 0)};
}

// Holes whose mean deviation over the scans that saw them (at least 4) is beyond 5 standard
// errors of the scatter along an axis, and above 0.05 mm: the plate is not as its file says
// there. Keyed by grid index, with a description for the report.
std::map<std::pair<int, int>, std::string> consistently_deviating_holes(
    const ConeCalibrationProblem& problem) {
  struct Sum {
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    int n = 0;
  };
  std::map<std::pair<int, int>, Sum> by_hole;
  std::vector<Eigen::Vector3d> used;
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    if (!problem.rejected.empty() && problem.rejected[i] != Rejection::none) continue;
    const auto& o = problem.observations[i];
    Sum& s = by_hole[{o.hole_i, o.hole_j}];
    s.total += problem.residuals_mm[i];
    ++s.n;
    used.push_back(problem.residuals_mm[i]);
  }
  std::map<std::pair<int, int>, std::string> found;
  if (used.size() < 30) return found;
  const auto axes = report::axis_statistics(used);
  for (const auto& [hole, s] : by_hole) {
    if (s.n < 4) continue;
    const Eigen::Vector3d mean = s.total / s.n;
    bool beyond = false;
    for (int a = 0; a < 3; ++a)
      beyond = beyond || std::abs(mean[a]) > 5 * axes[std::size_t(a)].stdev / std::sqrt(s.n);
    if (beyond && mean.norm() > 0.05)
      found[hole] = fmt::format(
          "hole ({}, {}) in all {} scans: it deviates by ({:+.3f}, {:+.3f}, {:+.3f}) mm in every "
          "one (a burr or dirt? clean the plate)",
          hole.first, hole.second, s.n, mean.x(), mean.y(), mean.z());
  }
  return found;
}

json axis_json(const report::AxisStats& s) {
  return {{"mean", s.mean}, {"std", s.stdev}, {"min", s.min}, {"max", s.max}};
}

// Z_S of the top and bottom image rows at the principal point's column: the sensor's depth range
// about its working point (the surface at Z_S = 0 is in focus).
std::pair<double, double> depth_range(const model::Parameters& p, int height) {
  const model::Triangulator model(p);
  const double a = model.sensor_point(p[model::cu_px], 0).z();
  const double b = model.sensor_point(p[model::cu_px], height - 1).z();
  return {std::min(a, b), std::max(a, b)};
}

host::DetectorInstance* find_detector(host::Cell& cell, const std::string& id) {
  for (const auto& d : cell.detectors())
    if (id.empty() || d->id() == id) return d.get();
  return nullptr;
}

host::OptimiserInstance* find_optimiser(host::Cell& cell, const std::string& id) {
  for (const auto& o : cell.optimisers())
    if ((id.empty() && o->accepts(ConeCalibrationProblem::kType)) || o->id() == id) return o.get();
  return nullptr;
}

}  // namespace

Result<CalibrationSettings> parse_calibration_settings(const YAML::Node& section) {
  CalibrationSettings s;
  if (!section.IsDefined() || section.IsNull()) return s;
  std::vector<std::string> problems;
  auto number = [&](const char* key, double& value, double lo, double hi) {
    const YAML::Node n = section[key];
    if (!n.IsDefined()) return;
    try {
      value = n.as<double>();
      if (!(value >= lo && value <= hi))
        problems.push_back(
            fmt::format("calibration.{}: {} is outside [{}, {}]", key, value, lo, hi));
    } catch (const YAML::Exception&) {
      problems.push_back(fmt::format("calibration.{}: expected a number", key));
    }
  };
  const std::vector<std::string> known = {
      "detector",      "optimiser",        "plate_pose", "distance_mm", "tilt_deg", "speed_mm_s",
      "holdout_poses", "dev_threshold_mm", "max_rounds", "priors",      "threads",  "turned"};
  for (const auto& item : section) {
    const auto key = item.first.as<std::string>();
    if (std::find(known.begin(), known.end(), key) == known.end())
      problems.push_back(
          fmt::format("calibration.{}: unknown key (known: {})", key, fmt::join(known, ", ")));
  }
  try {
    if (section["detector"]) s.detector = section["detector"].as<std::string>();
    if (section["optimiser"]) s.optimiser = section["optimiser"].as<std::string>();
    if (section["priors"]) s.priors = section["priors"].as<bool>();
    if (section["turned"]) s.turned = section["turned"].as<bool>();
    if (const YAML::Node pose = section["plate_pose"]; pose) {
      const auto v = pose.as<std::vector<double>>();
      if (v.size() != 6)
        problems.push_back("calibration.plate_pose: expected [X, Y, Z, Rx, Ry, Rz] (mm, deg)");
      else
        s.plate_pose = pose_from_yaskawa({v[0], v[1], v[2], v[3], v[4], v[5]}),
        s.plate_pose_given = true;
    }
  } catch (const YAML::Exception& e) {
    problems.push_back(fmt::format("calibration: {}", e.what()));
  }
  double holdout = s.holdout_poses, rounds = s.max_rounds, threads = s.threads;
  number("distance_mm", s.distance_mm, 0, 200);
  number("tilt_deg", s.tilt_deg, 0, 30);
  number("speed_mm_s", s.speed_mm_s, 1, 500);
  number("holdout_poses", holdout, 0, 8);
  number("dev_threshold_mm", s.dev_threshold_mm, 1e-4, 10);
  number("max_rounds", rounds, 1, 10);
  number("threads", threads, 0, 64);
  s.holdout_poses = static_cast<int>(holdout);
  s.max_rounds = static_cast<int>(rounds);
  s.threads = static_cast<int>(threads);
  if (!problems.empty()) {
    std::string text = problems.front();
    for (std::size_t i = 1; i < problems.size(); ++i) text += "; " + problems[i];
    return make_error(ErrorCode::invalid_argument, text);
  }
  return s;
}

Result<CalibrationSetup> prepare_calibration(CellSession& session,
                                             const CalibrationSettings& settings,
                                             const Output& out) {
  host::Cell& cell = *session.cell;
  host::SensorInstance* sensor = cell.sensor();
  const auto* datasheet = sensor ? sensor->capability<SensorModel>() : nullptr;
  if (!datasheet)
    return make_error(ErrorCode::invalid_argument,
                      "calibrating needs a sensor with a datasheet (the sensor-model capability) "
                      "for the starting point");
  host::DetectorInstance* detector = find_detector(cell, settings.detector);
  if (!detector)
    return make_error(ErrorCode::invalid_argument,
                      settings.detector.empty()
                          ? "the cell has no detector: add `detectors: [{id: cones, plugin: "
                            "cone-plate, params: {plate: cone-plate-small}}]`"
                          : fmt::format("no detector with id `{}`", settings.detector));
  host::OptimiserInstance* optimiser = find_optimiser(cell, settings.optimiser);
  if (!optimiser || !optimiser->accepts(ConeCalibrationProblem::kType))
    return make_error(ErrorCode::invalid_argument,
                      settings.optimiser.empty()
                          ? "the cell has no optimiser for the cone-plate calibration: add "
                            "`optimisers: [{id: lm, plugin: calibration-lm}]`"
                          : fmt::format("optimiser `{}` is missing or does not solve {}",
                                        settings.optimiser, ConeCalibrationProblem::kType));
  // The plate the detector was configured with: for the pose plan.
  std::string plate_name;
  for (const auto& entry : session.check.manifest.detectors)
    if (entry.id == detector->id() && entry.params.IsMap() && entry.params["plate"])
      plate_name = entry.params["plate"].as<std::string>();
  auto plate_scene = world::load_scene(plate_name);
  if (!plate_scene) return plate_scene.error();
  const auto plate = std::dynamic_pointer_cast<const world::ConePlate>(*plate_scene);
  if (!plate)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("detector `{}` has no cone plate", detector->id()));

  Pose plate_pose = settings.plate_pose;
  if (!settings.plate_pose_given) {
    if (!session.world)
      return make_error(ErrorCode::invalid_argument,
                        "calibration.plate_pose is required on a real cell: the approximate pose "
                        "of the plate frame in the robot base, [X, Y, Z, Rx, Ry, Rz]");
    plate_pose = session.world->scene_pose();  // the virtual cell: where the scene was put
  }
  // The start: the datasheet with the plate's approximate pose as the user frame.
  model::Parameters start = datasheet->nominal_parameters();
  model::set_user_frame_pose(start, plate_pose);
  const auto [z_near, z_far] = depth_range(start, datasheet->image_height());
  const double margin = 3.0 + std::tan(settings.tilt_deg * std::numbers::pi / 180) * 40.0;
  const double near = std::clamp(std::min(settings.distance_mm, -z_near - margin), 0.0, 200.0);
  const double far = std::clamp(std::min(settings.distance_mm, z_far - margin), 0.0, 200.0);
  double centre_y = 0;
  for (const auto& index : plate->large_holes())
    centre_y += plate->hole(index.i, index.j).centre.y();
  centre_y /= 3;
  const std::vector<PlannedPose> plan =
      plan_calibration_poses(plate->geometry().size_mm, centre_y, near, far, settings.tilt_deg,
                             session.world ? settings.holdout_poses : 0, settings.turned);
  out.say(
      "calibrating on `{}`: {} poses ({:.1f} mm nearer, {:.1f} mm farther than the working point, "
      "tilts {} deg{}){}",
      plate->name(), 15, near, far, settings.tilt_deg, settings.turned ? ", half turned" : "",
      plan.size() > 15 ? fmt::format(" + {} hold-out", plan.size() - 15) : "");

  // Scan.
  const auto scan_started = Clock::now();
  const Pose hand_eye = model::hand_eye_pose(start);
  CalibrationSetup setup;
  setup.detector = detector;
  for (const auto& entry : session.check.manifest.detectors) {
    if (entry.id != detector->id()) continue;
    auto pool = host::DetectorPool::create(*detector, entry, settings.threads);
    if (!pool) return pool.error();
    setup.detectors = std::make_shared<host::DetectorPool>(std::move(pool).value());
  }
  if (!setup.detectors)
    return make_error(ErrorCode::internal,
                      fmt::format("detector `{}` has no manifest entry", detector->id()));
  setup.optimiser = optimiser;
  setup.plate = plate;
  setup.start = start;
  setup.plan = plan;
  setup.nearer_mm = near;
  setup.farther_mm = far;
  std::vector<PoseScan>& scans = setup.scans;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const PlannedPose& pose = plan[i];
    PlannedPass pass = plan_pass(plate_pose * pose.sensor_from, plate_pose * pose.sensor_to,
                                 hand_eye, settings.speed_mm_s);
    // The reported poses' noise and their stamps' jitter average out over the samples on both
    // sides (docs/calibration.md: hold-out Z 0.0325 -> 0.0275 mm over seeds 1-10).
    pass.pose_smoothing = kCalibrationPoseSmoothing;
    auto scanned = scan_pass(session, pass);
    if (!scanned) return scanned.error();
    PoseScan& s = scans.emplace_back();
    s.plan = pose;
    for (ScannedProfile& p : scanned->profiles) {
      s.scan.poses.push_back({p.profile.trigger_time, p.flange});
      s.scan.profiles.push_back(std::move(p.profile));
    }
    out.say("  scan {:2}/{}: {:<22} {} profiles", i + 1, plan.size(), pose.name,
            s.scan.profiles.size());
  }
  setup.scan_s = seconds_since(scan_started);
  return setup;
}

ConeCalibrationProblem calibration_problem(const CalibrationSetup& setup,
                                           const CalibrationSettings& settings,
                                           std::uint64_t seed) {
  ConeCalibrationProblem problem;
  problem.start = setup.start;
  problem.dev_threshold_mm = settings.dev_threshold_mm;
  problem.seed = seed;
  if (settings.priors) {
    problem.prior_sigma[model::cu_px] = 20;
    problem.prior_sigma[model::cv_px] = 20;
    problem.prior_sigma[model::l_mm] = 0.02 * setup.start[model::l_mm];
    problem.prior_sigma[model::alpha_deg] = 1.0;
  }
  return problem;
}

Result<json> run_calibration(CellSession& session, const CalibrationSettings& settings,
                             const fs::path& out_dir, const Output& out) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return make_error(ErrorCode::io, "cannot create the folder: " + ec.message(), out_dir);
  auto prepared = prepare_calibration(session, settings, out);
  if (!prepared) return prepared.error();
  CalibrationSetup& setup = *prepared;
  host::OptimiserInstance* optimiser = setup.optimiser;
  const auto& plate = setup.plate;
  const model::Parameters& start = setup.start;
  std::vector<PoseScan>& scans = setup.scans;
  const double near = setup.nearer_mm, far = setup.farther_mm, scan_s = setup.scan_s;
  host::SensorInstance* sensor = session.cell->sensor();

  // Detect, solve, re-detect with the refined parameters, until the observations settle.
  const auto processing_started = Clock::now();
  const double processing_cpu_started = process_cpu_s();
  const long processing_faults_started = process_page_faults();
  ConeCalibrationProblem problem =
      calibration_problem(setup, settings, session.world ? session.world->seed() : 1);
  model::Parameters current = start;
  Observations observed;
  Summary summary;
  json rounds = json::array();
  double detection_s = 0, solve_s = 0, previous_dev = 0;
  for (int round = 1; round <= settings.max_rounds; ++round) {
    const auto detect_started = Clock::now();
    auto next = observe(*setup.detectors, scans, current, false);
    if (!next) return next.error();
    const double round_detection_s = seconds_since(detect_started);
    detection_s += round_detection_s;
    std::set<int> scans_seen;
    for (const auto& o : next->rows) scans_seen.insert(o.scan);
    if (next->rows.size() < 30 || scans_seen.size() < 3) {
      std::string why;
      for (const auto& note : next->notes) why += "\n  " + note;
      return make_error(
          ErrorCode::invalid_argument,
          fmt::format("too few cones detected: {} in {} of 15 scans (at least 30 in 3 "
                      "needed); is the plate in view and the plate file right?{}",
                      next->rows.size(), scans_seen.size(), why));
    }
    const auto [change, unmatched] = observation_change(observed.rows, next->rows);
    observed = std::move(*next);
    problem.observations = observed.rows;
    // Each round after the first starts from the last one's solution; the covariance is left
    // for the final solve below.
    if (round > 1) problem.initial = current;
    problem.analyse = false;
    const auto solve_started = Clock::now();
    problem.warnings.clear();
    auto solved = optimiser->optimise(problem);
    if (!solved) return solved.error();
    solve_s += seconds_since(solve_started);
    summary = *solved;
    current = problem.solution;
    rounds.push_back({{"round", round},
                      {"reference_points", observed.rows.size()},
                      {"dev_mm", problem.dev_mm},
                      {"max_change_px", round > 1 ? json(change) : json(nullptr)},
                      {"detection_s", round_detection_s},
                      {"termination", to_string(summary.termination)}});
    out.say("  round {}: {} reference points, DEV {:.4f} mm, {}{}", round, observed.rows.size(),
            problem.dev_mm, summary.brief_report(),
            round > 1 ? fmt::format(", observations moved up to {:.3f} px", change) : "");
    // Settled: DEV moved by less than 1 % (the paper's rule is 0.02 % of the solver's own
    // iterations; the detections of a few cones at the scans' edges keep flickering by tenths
    // of a pixel, so the rounds use a looser one).
    if (round > 1 && std::abs(previous_dev - problem.dev_mm) < 0.01 * previous_dev) break;
    previous_dev = problem.dev_mm;
  }
  // A damaged or dirty cone (a burr, a chip) moves its centre the same way in every scan, where
  // noise does not: a hole whose mean deviation over its scans stands out is taken out of every
  // scan, and the problem solved once more without it.
  std::vector<std::string> defective_text;
  if (const auto defective = consistently_deviating_holes(problem); !defective.empty()) {
    std::vector<ReferenceObservation> kept;
    for (const auto& o : problem.observations)
      if (!defective.contains({o.hole_i, o.hole_j})) kept.push_back(o);
    for (const auto& [hole, text] : defective) defective_text.push_back(text);
    problem.observations = std::move(kept);
    out.say("  {} cone{} deviating the same way in every scan left out", defective.size(),
            defective.size() == 1 ? "" : "s");
  }
  // The final solve, from the last solution (a step or two), with the covariance and the
  // observability warnings.
  {
    problem.initial = current;
    problem.analyse = true;
    problem.warnings.clear();
    const auto solve_started = Clock::now();
    auto solved = optimiser->optimise(problem);
    if (!solved) return solved.error();
    solve_s += seconds_since(solve_started);
    summary = *solved;
    current = problem.solution;
    out.say("  final solve: DEV {:.4f} mm, {}", problem.dev_mm, summary.brief_report());
  }
  const double processing_s = seconds_since(processing_started);
  const double processing_cpu_s = process_cpu_s() - processing_cpu_started;
  const long processing_page_faults = process_page_faults() - processing_faults_started;

  // Results.
  std::vector<Eigen::Vector3d> used;
  std::vector<int> used_pose;
  std::vector<std::string> rejected_text = defective_text;
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    const ReferenceObservation& o = problem.observations[i];
    if (!problem.rejected.empty() && problem.rejected[i] != Rejection::none) {
      rejected_text.push_back(
          fmt::format("hole ({}, {}) in scan {} ({}): {:.3f} mm", o.hole_i, o.hole_j, o.scan + 1,
                      scans[std::size_t(o.scan)].plan.name, problem.residuals_mm[i].norm()));
      continue;
    }
    used.push_back(problem.residuals_mm[i]);
    used_pose.push_back(o.scan + 1);  // numbered from 1, as in the messages
  }
  const auto axes = report::axis_statistics(used);
  // Correlations among the intrinsics and the hand-eye are inherent to a laser triangulation
  // sensor (docs/model.md: the principal point, L, alpha and the hand-eye trade against each
  // other); the priors fix their combination, and the hold-out shows the measurement does not
  // suffer. They are reported as notes; everything else the optimiser found blocks acceptance.
  std::vector<std::string> warnings, notes;
  for (const auto& w : problem.warnings)
    (w.starts_with("strong correlation") || w.find("correlate beyond") != std::string::npos
         ? notes
         : warnings)
        .push_back(w);
  for (const auto& note : observed.notes) warnings.push_back(note);
  const bool converged = summary.usable();
  const bool accepted = converged && warnings.empty();

  json result;
  result["converged"] = converged;
  result["accepted"] = accepted;
  result["warnings"] = warnings;
  result["dev_mm"] = problem.dev_mm;
  result["residuals_mm"] = {
      {"x", axis_json(axes[0])}, {"y", axis_json(axes[1])}, {"z", axis_json(axes[2])}};
  result["reference_points"] = used.size();
  result["rejected_points"] = rejected_text;
  result["poses"] = 15;
  result["processing_s"] = processing_s;
  result["processing_cpu_s"] = processing_cpu_s;
  result["detection_s"] = detection_s;
  result["processing_page_faults"] = processing_page_faults;
  result["solve_s"] = solve_s;
  result["scan_s"] = scan_s;
  result["rounds"] = rounds;
  result["optimiser"] = {{"id", optimiser->id()},
                         {"plugin", optimiser->plugin().name},
                         {"termination", to_string(summary.termination)},
                         {"message", summary.message},
                         {"iterations", summary.iterations}};
  result["plate"] = plate->name();
  result["plan"] = {{"nearer_mm", near},
                    {"farther_mm", far},
                    {"tilt_deg", settings.tilt_deg},
                    {"turned", settings.turned}};
  json parameters = json::object();
  for (std::size_t k = 0; k < model::kParamCount; ++k)
    parameters[std::string(model::kParamNames[k])] = problem.solution[k];
  result["parameters"] = parameters;
  result["observability"] = {{"singular_values", problem.singular_values},
                             {"weakest_direction", problem.weakest_direction},
                             {"notes", notes}};

  // The virtual cell: grade against the truth (never read by any algorithm above).
  std::optional<Eigen::Vector3d> holdout_rms;
  if (session.world) {
    const model::Parameters truth = session.world->true_sensor();
    json errors = json::object();
    for (std::size_t k = 0; k < model::kParamCount; ++k)
      errors[std::string(model::kParamNames[k])] = problem.solution[k] - truth[k];
    auto holdout = observe(*setup.detectors, scans, problem.solution, true);
    if (!holdout) return holdout.error();
    // In the plate frame (each set's own user frame), and in the robot's base frame: what a weld
    // path taught from measurements is in. The calibrated points and the calibrated plate pose
    // move together, so an error of the hand-eye and the user frame that cancels in the first
    // shows in the second. Both along the plate's axes.
    const Eigen::Matrix3d plate_axes = model::user_frame_pose(truth).linear();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), base_sum = Eigen::Vector3d::Zero();
    for (const ReferenceObservation& o : holdout->rows) {
      auto base = [&](const model::Parameters& q) {
        return model::base_point(q.data(), o.flange_in_base,
                                 model::sensor_point(q.data(), o.u_px, o.v_px));
      };
      const Eigen::Vector3d calibrated = base(problem.solution), true_point = base(truth);
      base_sum += (plate_axes.transpose() * (calibrated - true_point)).cwiseAbs2();
      // user_point's last step, from the base points just computed.
      sum += (model::inverse_transform_point(problem.solution.data() + model::kUserFrameOffset,
                                             calibrated) -
              model::inverse_transform_point(truth.data() + model::kUserFrameOffset, true_point))
                 .cwiseAbs2();
    }
    json truth_json = {{"parameter_errors", errors}, {"holdout_points", holdout->rows.size()}};
    if (!holdout->rows.empty()) {
      const double n = double(holdout->rows.size());
      holdout_rms = (sum / n).cwiseSqrt();
      truth_json["holdout_rms_mm"] = {
          {"x", holdout_rms->x()}, {"y", holdout_rms->y()}, {"z", holdout_rms->z()}};
      const Eigen::Vector3d base_rms = (base_sum / n).cwiseSqrt();
      truth_json["holdout_base_rms_mm"] = {
          {"x", base_rms.x()}, {"y", base_rms.y()}, {"z", base_rms.z()}};
    }
    result["truth"] = truth_json;
  }

  // The calibration file: only a good calibration replaces the last good one.
  Calibration calibration;
  calibration.parameters = problem.solution;
  calibration.metadata.source = "seamtrack calibrate";
  calibration.metadata.sensor = sensor->plugin().name;
  calibration.metadata.plate = plate->name();
  calibration.metadata.dev_mm = problem.dev_mm;
  calibration.metadata.axes = std::array<AxisStatistics, 3>{};
  for (std::size_t a = 0; a < 3; ++a)
    (*calibration.metadata.axes)[a] = {axes[a].mean, axes[a].stdev, axes[a].min, axes[a].max};
  calibration.metadata.poses = 15;
  calibration.metadata.observations = static_cast<int>(used.size());
  const fs::path file = out_dir / (accepted ? "calibration.json" : "calibration-candidate.json");
  if (Status s = save_calibration(calibration, file); !s) return s.error();
  result["calibration_file"] = file.string();

  // History.
  if (auto history = history::CalibrationHistory::open(out_dir / "history.sqlite"); history) {
    history::HistoryEntry entry;
    entry.cell = session.check.manifest.cell;
    entry.sensor = sensor->plugin().name;
    entry.plate = plate->name();
    entry.converged = converged;
    entry.dev_mm = problem.dev_mm;
    entry.warnings = warnings;
    entry.parameters = problem.solution;
    entry.calibration_file = file.string();
    entry.accepted = accepted;
    if (auto id = history->record(entry); id)
      result["history_id"] = *id;
    else
      out.say("warning: the history was not updated: {}", id.error().message);
  } else {
    out.say("warning: the history was not updated: {}", history.error().message);
  }

  // The report: the plate as measured from every pose (a tenth of the points), and the page.
  const fs::path report_dir = out_dir / "report";
  fs::create_directories(report_dir, ec);
  std::vector<CloudPoint> cloud;
  const model::Triangulator model(problem.solution);
  for (std::size_t s = 0; s < scans.size(); ++s) {
    if (scans[s].plan.holdout) continue;
    const Scan& scan = scans[s].scan;
    for (std::size_t k = 0; k < scan.profiles.size(); k += 3)
      for (std::size_t j = 0; j < scan.profiles[k].points.size(); j += 3) {
        const ProfilePoint& point = scan.profiles[k].points[j];
        const Eigen::Vector3d local = model.sensor_point(point.u, point.v);
        if (!local.allFinite()) continue;
        cloud.push_back({model.user_point(model.base_point(scan.poses[k].pose, local)),
                         point.intensity, static_cast<std::uint16_t>(s)});
      }
  }
  if (Status s = write_ply(report_dir / "plate.ply", cloud); !s) return s.error();
  report::CalibrationReport page;
  page.title = fmt::format("{}: {}, 15 poses", session.check.manifest.cell, plate->name());
  page.converged = converged;
  page.termination_message = summary.message;
  page.warnings = warnings;
  page.dev_mm = problem.dev_mm;
  page.processing_s = processing_s;
  page.residuals_mm = used;
  page.residual_pose = used_pose;
  page.rejected = rejected_text;
  const model::Parameters truth =
      session.world ? session.world->true_sensor() : model::Parameters{};
  for (std::size_t k = 0; k < model::kParamCount; ++k) {
    report::ParameterRow row;
    row.name = std::string(model::kParamNames[k]);
    row.start = start[k];
    row.solution = problem.solution[k];
    row.fixed = problem.fixed[k];
    if (session.world) row.truth = truth[k];
    if (problem.covariance.size() == model::kParamCount * model::kParamCount &&
        problem.covariance[k * model::kParamCount + k] > 0)
      row.stdev = std::sqrt(problem.covariance[k * model::kParamCount + k]);
    page.parameters.push_back(row);
  }
  if (problem.covariance.size() == model::kParamCount * model::kParamCount)
    for (std::size_t a = 0; a < model::kParamCount; ++a)
      for (std::size_t b = a + 1; b < model::kParamCount; ++b) {
        const double va = problem.covariance[a * model::kParamCount + a];
        const double vb = problem.covariance[b * model::kParamCount + b];
        if (va <= 0 || vb <= 0) continue;
        const double r = problem.covariance[a * model::kParamCount + b] / std::sqrt(va * vb);
        if (std::abs(r) > 0.9)
          page.correlations.push_back(
              {std::string(model::kParamNames[a]), std::string(model::kParamNames[b]), r});
      }
  page.holdout_rms_mm = holdout_rms;
  page.plate_ply = "plate.ply";
  page.summary = result;
  auto written = report::write_calibration_report(report_dir, page);
  if (!written) return written.error();
  result["report"] = (report_dir / "report.html").string();

  out.say(
      "DEV {:.4f} mm over {} reference points ({} rejected); sigma X/Y/Z {:.4f} / {:.4f} / "
      "{:.4f} mm; processing {:.2f} s",
      problem.dev_mm, used.size(), rejected_text.size(), axes[0].stdev, axes[1].stdev,
      axes[2].stdev, processing_s);
  if (holdout_rms)
    out.say("hold-out RMS against the truth X/Y/Z: {:.4f} / {:.4f} / {:.4f} mm", holdout_rms->x(),
            holdout_rms->y(), holdout_rms->z());
  for (const auto& n : notes) out.say("note: {}", n);
  for (const auto& w : warnings) out.say("warning: {}", w);
  if (accepted)
    out.say("calibration accepted: {}", file.string());
  else
    out.say("calibration NOT accepted (kept as {}); the last good calibration stays",
            file.string());
  return result;
}

}  // namespace seamtrack::cli
