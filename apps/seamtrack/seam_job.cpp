#include "seam_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include <yaml-cpp/yaml.h>

#include "cell_session.hpp"
#include "job_reader.hpp"
#include "scan_job.hpp"
#include "scanner.hpp"
#include "seamtrack/atomic_file.hpp"
#include "seamtrack/capabilities/variables.hpp"
#include "seamtrack/pose_buffer.hpp"
#include "seamtrack/world/lap_joint.hpp"
#include "validation_plot.hpp"

namespace seamtrack::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- measuring against the truth (virtual cell) ----

struct ErrorStats {
  std::vector<double> lateral, vertical;
  [[nodiscard]] json to_json() const {
    auto one = [](const std::vector<double>& v) {
      if (v.empty()) return json(nullptr);
      double sum = 0, sq = 0, worst = 0;
      for (double e : v) sum += e, sq += e * e, worst = std::max(worst, std::abs(e));
      const double n = static_cast<double>(v.size());
      return json{{"mean", sum / n}, {"rms", std::sqrt(sq / n)}, {"max", worst}};
    };
    return {{"lateral", one(lateral)}, {"vertical", one(vertical)}, {"samples", lateral.size()}};
  }
};

// The true edge of the virtual cell's lap joint, as a path in the base frame.
std::optional<tracking::SeamPath> true_edge(const CellSession& session) {
  if (!session.world) return std::nullopt;
  const auto* lap = dynamic_cast<const world::LapJoint*>(&session.world->scene());
  if (!lap) return std::nullopt;
  const Pose& scene = session.world->scene_pose();
  auto path = tracking::SeamPath::straight(scene * lap->edge_top(0),
                                           scene * lap->edge_top(lap->length_mm()),
                                           scene.linear() * Eigen::Vector3d::UnitZ());
  if (!path) return std::nullopt;
  return *path;
}

Duration seconds(double s) {
  return Duration(std::llround(s * 1e9));
}

host::DetectorInstance* find_lap_detector(host::Cell& cell, const std::string& id) {
  for (const auto& d : cell.detectors())
    if (id.empty() ? d->plugin().name == "lap-seam" : d->id() == id) return d.get();
  return nullptr;
}

// The flange pose that puts the tool at `tcp` (base frame).
Pose flange_for(const Pose& tcp, const Pose& tool) {
  return tcp * tool.inverse();
}

}  // namespace

Result<SeamJob> read_seam_job(const fs::path& file) {
  auto loaded = load_job_file(file);
  if (!loaded) return loaded.error();
  const YAML::Node& root = *loaded;
  SeamJob job;
  job.file = file;
  JobReader r{file, {}};
  r.only(root, "",
         {"job", "cell", "calibration", "seam", "speed_mm_s", "scan_speed_mm_s", "focus_offset_mm",
          "work_angle_deg", "travel_angle_deg", "run_in_mm", "teach", "tracker", "export",
          "detector", "tool"});
  r.common(root, job.name, job.cell, job.calibration);
  if (root["detector"]) job.detector = root["detector"].as<std::string>();
  const YAML::Node seam = root["seam"];
  if (!seam) r.fail("seam", "missing: {from: [x, y, z], to: [x, y, z], normal: [x, y, z]}");
  r.only(seam, "seam.", {"from", "to", "normal"});
  r.vector(seam, "from", job.seam_from, true);
  r.vector(seam, "to", job.seam_to, true);
  r.vector(seam, "normal", job.seam_normal, false);
  r.number(root, "speed_mm_s", job.speed_mm_s, 0.1, 500);
  r.number(root, "scan_speed_mm_s", job.scan_speed_mm_s, 0.1, 500);
  r.vector(root, "focus_offset_mm", job.focus_offset_mm, false);
  if (root["tool"]) {
    std::array<double, 6> tool{};
    r.six(root, "tool", tool, true);
    job.tool = tool;
  }
  r.number(root, "work_angle_deg", job.work_angle_deg, -60, 60);
  r.number(root, "travel_angle_deg", job.travel_angle_deg, -45, 45);
  r.number(root, "run_in_mm", job.run_in_mm, 0, 500);
  const YAML::Node teach = root["teach"];
  r.only(teach, "teach.",
         {"step_mm", "smoothing_mm", "min_confidence", "max_gap_mm", "outlier_mm"});
  if (teach) {
    r.number(teach, "step_mm", job.teach.step_mm, 0.05, 50);
    r.number(teach, "smoothing_mm", job.teach.smoothing_mm, 0.1, 100);
    r.number(teach, "min_confidence", job.teach.min_confidence, 0, 1);
    r.number(teach, "max_gap_mm", job.teach.max_gap_mm, 0.1, 100);
    r.number(teach, "outlier_mm", job.teach.outlier_mm, 0.01, 10);
  }
  const YAML::Node tracker = root["tracker"];
  r.only(tracker, "tracker.", {"limit_mm", "window_mm", "max_slope", "grace_mm", "min_confidence"});
  if (tracker) {
    r.number(tracker, "limit_mm", job.tracker.limit_mm, 0.01, 50);
    r.number(tracker, "window_mm", job.tracker.window_mm, 0.05, 50);
    r.number(tracker, "max_slope", job.tracker.max_slope, 0.001, 10);
    r.number(tracker, "grace_mm", job.tracker.grace_mm, 0, 1000);
    r.number(tracker, "min_confidence", job.tracker.min_confidence, 0, 1);
  }
  const YAML::Node exported = root["export"];
  r.only(exported, "export.", {"position_variables", "points"});
  if (exported) {
    double first = -1, points = job.export_points;
    r.number(exported, "position_variables", first, 0, 127);
    r.number(exported, "points", points, 2, 128);
    if (first >= 0) job.export_position_variables = static_cast<int>(first);
    job.export_points = static_cast<int>(points);
  }
  if (!r.status) return r.status.error();
  if ((job.seam_to - job.seam_from).norm() < 1)
    return make_error(ErrorCode::invalid_argument, "seam: `from` and `to` are less than 1 mm apart",
                      file.string());
  return job;
}

Result<json> run_seam_job(CellSession& session, const SeamJob& job, const fs::path& out_dir,
                          const Output& out) {
  const auto started = std::chrono::steady_clock::now();
  host::RobotLinkInstance& robot = session.cell->robot();
  host::SensorInstance* sensor = session.cell->sensor();
  host::DetectorInstance* detector = find_lap_detector(*session.cell, job.detector);
  const std::string manifest = session.check.manifest.file.string();
  if (!sensor) return make_error(ErrorCode::invalid_argument, "the cell has no sensor", manifest);
  if (!detector)
    return make_error(ErrorCode::invalid_argument,
                      "the cell has no lap-seam detector: add `detectors: [{id: edge, plugin: "
                      "lap-seam}]`",
                      manifest);
  if (!robot.has_motion())
    return make_error(ErrorCode::invalid_argument, "the robot link cannot move", robot.id());
  auto parameters = choose_calibration(job.calibration, session);
  if (!parameters) return parameters.error();
  if (job.calibration == "nominal")
    out.say(
        "note: measuring with the sensor's datasheet (calibration: nominal); the hand-eye "
        "alone can be 2 mm off. Calibrate first (seamtrack calibrate) and pass "
        "--calibration FILE");
  const model::Parameters& p = *parameters;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return make_error(ErrorCode::io, "cannot create the folder: " + ec.message(), out_dir);
  Clock& clock = *session.clock;
  const Pose hand_eye = model::hand_eye_pose(p);
  // The focus (TCP): the welding tool's own TCP when the job gives one (the robot then puts it
  // where it is on the virtual cell too); else the focus offset from the calibrated range centre,
  // which really sits at the true sensor's range centre plus the offset.
  const auto tcp = [&](const Pose& eye) {
    return job.tool ? pose_from_yaskawa({(*job.tool)[0], (*job.tool)[1], (*job.tool)[2],
                                         (*job.tool)[3], (*job.tool)[4], (*job.tool)[5]})
                    : Pose(eye * Eigen::Translation3d(job.focus_offset_mm));
  };
  const Pose tool = tcp(hand_eye);
  const std::optional<tracking::SeamPath> truth = true_edge(session);
  const Pose true_tool =
      session.world ? tcp(model::hand_eye_pose(session.world->true_sensor())) : tool;
  auto drawn = tracking::SeamPath::straight(job.seam_from, job.seam_to, job.seam_normal);
  if (!drawn) return drawn.error().with_source(job.file.string());
  const double length = drawn->length_mm();
  json result{{"job", job.name},
              {"calibration", job.calibration},
              {"length_mm", length},
              {"focus", job.tool ? "the job's tool (TCP)" : "focus offset from the range centre"}};

  // 1. Pre-scan along the drawn seam and teach.
  out.say("track {}: pre-scan of {:.0f} mm at {} mm/s", job.name, length, job.scan_speed_mm_s);
  const PlannedPass plan =
      plan_pass(drawn->frame_at(0), drawn->frame_at(length), hand_eye, job.scan_speed_mm_s);
  auto scanned = scan_pass(session, plan);
  if (!scanned) return scanned.error();
  Scan scan;
  scan.parameters = p;
  for (ScannedProfile& s : scanned->profiles) {
    scan.poses.push_back({s.profile.trigger_time, s.flange});
    scan.profiles.push_back(std::move(s.profile));
  }
  auto detection = detector->detect(scan);
  if (!detection) return detection.error();
  std::vector<tracking::EdgeSample> samples;
  for (const Feature& f : detection->features) {
    if (f.type != "lap-edge") continue;
    const auto m = [&](const char* key) {
      auto it = f.measures.find(key);
      return it == f.measures.end() ? 0.0 : it->second;
    };
    samples.push_back({f.point, {m("normal_x"), m("normal_y"), m("normal_z")}, f.confidence});
  }
  auto taught = tracking::teach_path(samples, job.teach);
  if (!taught)
    return make_error(taught.error().code,
                      fmt::format("teaching from {} profiles: {} ({})", scan.profiles.size(),
                                  taught.error().message, detection->message));
  const tracking::SeamPath& path = taught->path;
  const fs::path path_json = out_dir / "taught-path.json", path_csv = out_dir / "taught-path.csv";
  if (Status s =
          tracking::write_path_json(path_json, *taught, job.work_angle_deg, job.travel_angle_deg);
      !s)
    return s.error();
  if (Status s =
          tracking::write_path_csv(path_csv, *taught, job.work_angle_deg, job.travel_angle_deg);
      !s)
    return s.error();
  out.say(
      "  taught {} points over {:.1f} mm from {} of {} edge points (residual {:.4f} mm, {} "
      "weak)",
      path.points().size(), path.length_mm(), taught->used, taught->samples,
      taught->residual_rms_mm, taught->weak_points);
  json exported = nullptr;
  if (job.export_position_variables) {
    auto* variables = robot.capability<Variables>();
    if (!variables) {
      exported = "not exported: the robot link has no variables capability";
      out.say("  {}", exported.get<std::string>());
    } else {
      const int first = *job.export_position_variables;
      const int count = std::min(job.export_points, 128 - first);
      for (int i = 0; i < count; ++i) {
        const double s = path.length_mm() * i / std::max(1, count - 1);
        const Pose flange = flange_for(
            tracking::torch_pose(path, s, job.work_angle_deg, job.travel_angle_deg), tool);
        if (Status st = variables->write_position_variable(first + i, flange); !st)
          return st.error();
      }
      exported = fmt::format("P{:03}-P{:03}", first, first + count - 1);
      out.say("  exported {} flange poses to {}", count, exported.get<std::string>());
    }
  }
  result["taught"] = {{"points", path.points().size()},
                      {"length_mm", path.length_mm()},
                      {"edge_points", taught->samples},
                      {"used", taught->used},
                      {"residual_rms_mm", taught->residual_rms_mm},
                      {"weak_points", taught->weak_points},
                      {"file", path_json.string()},
                      {"csv", path_csv.string()},
                      {"exported", exported}};

  // The focus where the robot really put it, against the true edge (virtual cell only).
  auto measure = [&](ErrorStats& stats, double from_s, double to_s) {
    if (!truth || !session.world) return;
    const auto flange = session.world->true_flange_at(clock.now());
    if (!flange) return;
    const Eigen::Vector3d focus = (*flange * true_tool).translation();
    const tracking::PathProjection q = truth->project(focus);
    if (q.s_mm < from_s || q.s_mm > to_s) return;
    stats.lateral.push_back(q.lateral_mm);
    stats.vertical.push_back(q.vertical_mm);
  };
  // Where the truth's s is for a point of the drawn seam (the true edge starts elsewhere).
  const double truth_from = truth ? truth->project(drawn->at(0).position).s_mm : 0;
  const double truth_to = truth ? truth->project(drawn->at(length).position).s_mm : length;

  // 2. The focus along the taught path: one move per taught stride of 5 mm.
  ErrorStats taught_errors;
  {
    out.say("  taught pass: the focus along the taught path at {} mm/s", job.speed_mm_s);
    const auto torch = [&](double s) {
      return tracking::torch_pose(path, s, job.work_angle_deg, job.travel_angle_deg);
    };
    if (Status s = robot.move_linear(flange_for(torch(0), tool), 100); !s) return s.error();
    if (Status s = wait_until_still(robot, clock, seconds(30)); !s) return s.error();
    const double stride = 5;
    for (double s = stride; s <= path.length_mm() + stride - 1e-9; s += stride) {
      const double to = std::min(s, path.length_mm());
      if (Status st = robot.move_linear(flange_for(torch(to), tool), job.speed_mm_s); !st)
        return st.error();
      if (Status st = wait_until_still(robot, clock, seconds(2 * stride / job.speed_mm_s + 5),
                                       [&] { measure(taught_errors, truth_from, truth_to); });
          !st)
        return st.error();
      if (to >= path.length_mm()) break;
    }
  }
  result["taught_pass"] = {{"positioning_error_mm", taught_errors.to_json()}};

  // 3. The weld pass along the drawn seam with real-time tracking.
  ErrorStats tracked_errors;
  json tracking_report = nullptr;
  std::string csv = "s_mm,lateral_mm,vertical_mm,age_ms,state,error_lateral_mm,error_vertical_mm\n";
  std::vector<double> plot_s, plot_lat, plot_vert, plot_err_lat, plot_err_vert;
  if (!robot.has_path_correction()) {
    tracking_report = "not run: the robot link has no path-correction capability";
    out.say("  tracked pass {}", tracking_report.get<std::string>());
  } else {
    const double look_ahead = -(hand_eye.inverse() * tool).translation().x();
    out.say("  tracked pass: the drawn seam at {} mm/s, laser {:.0f} mm ahead of the focus",
            job.speed_mm_s, look_ahead);
    tracking::Tracker tracker(*drawn, job.tracker);
    const Eigen::Vector3d t = drawn->at(0).tangent;
    const auto torch = [&](double s) {  // the drawn seam, extended straight before its start
      Pose f = drawn->frame_at(0);
      f.translation() = job.seam_from + s * t;
      return f;
    };
    if (Status s = robot.clear_path_offset(); !s) return s.error();
    if (Status s = robot.move_linear(flange_for(torch(-job.run_in_mm), tool), 100); !s)
      return s.error();
    if (Status s = wait_until_still(robot, clock, seconds(30)); !s) return s.error();
    PoseBufferOptions buffer_options;
    buffer_options.capacity = 1 << 16;
    buffer_options.max_gap = std::chrono::milliseconds(100);
    PoseBuffer poses(buffer_options);
    TimedPose latest;
    auto sample = [&]() -> Status {
      auto pose = robot.read_pose();
      if (!pose) return pose.error();
      latest = *pose;
      (void)poses.push(*pose);
      return {};
    };
    for (int i = 0; i < 2; ++i) {
      if (Status s = sample(); !s) return s.error();
      clock.sleep_for(std::chrono::milliseconds(20));
    }
    if (Status s = robot.move_linear(flange_for(torch(length), tool), job.speed_mm_s); !s)
      return s.error();
    // Any error from here on leaves the robot standing on its programmed path.
    struct StopOnError {
      host::RobotLinkInstance& robot;
      bool armed = true;
      ~StopOnError() {
        if (!armed) return;
        (void)robot.stop();
        (void)robot.clear_path_offset();
      }
    } guard{robot};
    Eigen::Vector3d applied = Eigen::Vector3d::Zero();
    Scan one;
    one.parameters = p;
    one.profiles.resize(1);
    one.poses.resize(1);
    std::vector<double> ages_ms;
    double largest = 0;
    bool stopped = false;
    std::string message;
    const Timestamp deadline =
        clock.now() +
        Duration(std::llround((2 * (length + job.run_in_mm) / job.speed_mm_s + 10) * 1e9));
    for (;;) {
      auto profile = sensor->next_profile(std::chrono::seconds(1));
      if (!profile) return profile.error();
      if (Status s = sample(); !s) return s.error();
      auto flange = poses.pose_at(profile->trigger_time);
      if (flange) {
        one.poses[0] = {profile->trigger_time, *flange};
        one.profiles[0] = std::move(*profile);
        auto found = detector->detect(one);
        if (!found) return found.error();
        for (const Feature& f : found->features)
          if (f.type == "lap-edge") tracker.add(f.point, one.poses[0].time, f.confidence);
      }
      Pose programmed = latest.pose;
      programmed.translation() -= applied;
      const double s = tracker.torch_s((programmed * tool).translation());
      const tracking::Correction c = tracker.update(s, clock.now());
      if (c.state == tracking::TrackState::lost) {
        (void)robot.stop();
        stopped = true;
        message = "stopped: " + c.message;
        out.say("  {}", message);
        break;
      }
      if (Status st = robot.set_path_offset(c.offset_mm, c.age); !st) return st.error();
      applied = c.offset_mm;
      largest = std::max(largest, c.offset_mm.norm());
      const double age_ms = std::chrono::duration<double, std::milli>(c.age).count();
      ages_ms.push_back(age_ms);
      const std::size_t before = tracked_errors.lateral.size();
      if (s >= 0) measure(tracked_errors, truth_from, truth_to);
      const bool measured = tracked_errors.lateral.size() > before;
      const double el = measured ? tracked_errors.lateral.back() : NAN;
      const double ev = measured ? tracked_errors.vertical.back() : NAN;
      csv += fmt::format("{:.3f},{:.4f},{:.4f},{:.1f},{},{:.4f},{:.4f}\n", s, c.lateral_mm,
                         c.vertical_mm, age_ms, to_string(c.state), el, ev);
      plot_s.push_back(s), plot_lat.push_back(c.lateral_mm), plot_vert.push_back(c.vertical_mm);
      plot_err_lat.push_back(el), plot_err_vert.push_back(ev);
      auto moving = robot.is_moving();
      if (!moving) return moving.error();
      if (!*moving) break;
      if (clock.now() > deadline) {
        (void)robot.stop();
        return make_error(ErrorCode::timeout, "the weld pass did not end in time", robot.id());
      }
    }
    guard.armed = false;
    (void)robot.clear_path_offset();
    std::sort(ages_ms.begin(), ages_ms.end());
    const tracking::TrackerStats& st = tracker.stats();
    tracking_report = {{"corrections", st.updates},
                       {"samples", st.samples},
                       {"weak_samples", st.weak_samples},
                       {"limited", st.limited},
                       {"rate_limited", st.rate_limited},
                       {"holding", st.holding},
                       {"max_held_mm", st.max_held_mm},
                       {"max_correction_mm", largest},
                       {"data_age_ms",
                        {{"median", ages_ms.empty() ? 0.0 : ages_ms[ages_ms.size() / 2]},
                         {"max", ages_ms.empty() ? 0.0 : ages_ms.back()}}},
                       {"stopped", stopped},
                       {"message", message}};
    result["tracked_pass"] = {{"positioning_error_mm", tracked_errors.to_json()}};
  }
  result["tracking"] = tracking_report;
  const fs::path csv_file = out_dir / "tracking.csv", png = out_dir / "tracking.png";
  if (Status s = write_file_atomically(csv_file, csv); !s) return s.error();
  if (!plot_s.empty()) {
    std::vector<report::Panel> panels = {
        {"correction (mm)", {{"lateral", plot_s, plot_lat}, {"vertical", plot_s, plot_vert}}, 0},
    };
    if (truth)
      panels.push_back({"focus error (mm)",
                        {{"lateral", plot_s, plot_err_lat}, {"vertical", plot_s, plot_err_vert}},
                        0.06});
    if (Status s = report::write_curves_png(png, fmt::format("Tracked weld pass: {}", job.name),
                                            "travelled distance s (mm)", panels);
        !s)
      return s.error();
    result["plot"] = png.string();
  }
  result["csv"] = csv_file.string();
  result["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  auto say_errors = [&](const char* name, const ErrorStats& e) {
    if (e.lateral.empty()) return;
    const json j = e.to_json();
    out.say(
        "  {}: focus error lateral mean {:+.4f} rms {:.4f} max {:.4f} mm, vertical mean "
        "{:+.4f} rms {:.4f} max {:.4f} mm ({} samples)",
        name, j["lateral"]["mean"].get<double>(), j["lateral"]["rms"].get<double>(),
        j["lateral"]["max"].get<double>(), j["vertical"]["mean"].get<double>(),
        j["vertical"]["rms"].get<double>(), j["vertical"]["max"].get<double>(), e.lateral.size());
  };
  say_errors("taught pass ", taught_errors);
  say_errors("tracked pass", tracked_errors);
  return result;
}

}  // namespace seamtrack::cli
