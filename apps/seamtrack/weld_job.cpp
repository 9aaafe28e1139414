#include "weld_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <random>
#include <set>

#include <yaml-cpp/yaml.h>

#include "cell_session.hpp"
#include "job_reader.hpp"
#include "scan_job.hpp"
#include "scanner.hpp"
#include "seamtrack/atomic_file.hpp"
#include "seamtrack/capabilities/variables.hpp"
#include "seamtrack/virtual/world.hpp"
#include "seamtrack/world/weld_metal.hpp"
#include "weld_report.hpp"

namespace seamtrack::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kJournalVersion = 1;
constexpr const char* kJournalFormat = "seamtrack-weld-journal";

Pose pose6(const std::array<double, 6>& v) {
  return pose_from_yaskawa({v[0], v[1], v[2], v[3], v[4], v[5]});
}

// ---- the groove at one section, as the scanner saw it, in the pipe's (x, r) half-plane ----

// The surface on fixed bins across the weld, so that scans before and after a layer subtract.
constexpr double kBinX0 = -20.0, kBinDx = 0.05;
constexpr int kBins = 801;
double bin_x(int k) {
  return kBinX0 + kBinDx * k;
}

struct SectionSurface {
  int index = 0;
  double angle_deg = 0;  // the section's centre
  double length_mm = 0;  // along the weld at the outer radius
  std::vector<double> r = std::vector<double>(kBins, std::nan(""));  // median r per bin
  bool groove = false;  // the detector found it (in at least half the profiles)
  Eigen::Vector2d top_left = Eigen::Vector2d::Zero(), top_right = Eigen::Vector2d::Zero();
  double root_gap_mm = 0, width_mm = 0, mismatch_mm = 0, confidence = 0;
  int profiles = 0, grooves = 0;

  // The chord of the top corners: its middle, direction (left to right) and outward normal.
  [[nodiscard]] Eigen::Vector2d mid() const { return 0.5 * (top_left + top_right); }
  [[nodiscard]] Eigen::Vector2d along() const { return (top_right - top_left).normalized(); }
  [[nodiscard]] Eigen::Vector2d outward() const { return {-along().y(), along().x()}; }
  [[nodiscard]] double chord_mm() const { return (top_right - top_left).norm(); }

  // The plate line of this scan: a line fitted to each top surface beside the groove (over 4.5 mm
  // from 1.5 mm outside the corner at x_left and x_right), the corners put on it. Heights measured
  // from it are free of the robot's positioning error, which moves the whole profile.
  // `clear_mm`: the windows start no nearer the middle than this (beyond a cap's overhang).
  void fit_plate_line(double x_left, double x_right, double clear_mm = 0) {
    const auto fit = [&](double from, double to, double at) {
      double n = 0, sx = 0, sr = 0, sxx = 0, sxr = 0;
      for (int k = 0; k < kBins; ++k) {
        const double x = bin_x(k);
        if (x < from || x > to || !std::isfinite(r[k])) continue;
        n += 1, sx += x, sr += r[k], sxx += x * x, sxr += x * r[k];
      }
      if (n < 10) return std::nan("");
      const double slope = (n * sxr - sx * sr) / (n * sxx - sx * sx);
      return (sr - slope * sx) / n + slope * at;
    };
    const double left_end = std::min(x_left - 1.5, -clear_mm);
    const double right_start = std::max(x_right + 1.5, clear_mm);
    const double left = fit(left_end - 4.5, left_end, x_left);
    const double right = fit(right_start, right_start + 4.5, x_right);
    if (std::isfinite(left) && std::isfinite(right)) {
      top_left = {x_left, left};
      top_right = {x_right, right};
    }
  }
  // The cross-section below the plate line within `half_width` of the chord's middle (mm^2):
  // what is left to fill; negative where metal stands above the line.
  [[nodiscard]] double area_below(double half_width) const {
    double area = 0;
    for (int k = 0; k < kBins; ++k) {
      if (!std::isfinite(r[k])) continue;
      const Eigen::Vector2d c = chord_coordinates({bin_x(k), r[k]});
      if (std::abs(c.x()) <= half_width) area -= c.y() * kBinDx;
    }
    return area;
  }

  // Lateral position along the chord and height above it of a point (x, r).
  [[nodiscard]] Eigen::Vector2d chord_coordinates(const Eigen::Vector2d& q) const {
    return {(q - mid()).dot(along()), (q - mid()).dot(outward())};
  }
  [[nodiscard]] Eigen::Vector2d from_chord(double lateral, double height) const {
    return mid() + lateral * along() + height * outward();
  }

  // What is left to fill, for the planner: corner to corner, depth below the chord.
  [[nodiscard]] GrooveSection remaining() const {
    GrooveSection g{angle_deg, length_mm, {}};
    const double half = 0.5 * chord_mm();
    g.profile.emplace_back(-half, 0.0);
    for (int k = 0; k < kBins; ++k) {
      if (!std::isfinite(r[k])) continue;
      const Eigen::Vector2d c = chord_coordinates({bin_x(k), r[k]});
      if (c.x() <= g.profile.back().x() + 1e-6 || c.x() >= half - 1e-6) continue;
      g.profile.emplace_back(c.x(), std::max(0.0, -c.y()));
    }
    g.profile.emplace_back(half, 0.0);
    return g;
  }

  [[nodiscard]] json to_json() const {
    json bins = json::array();
    for (double v : r) bins.push_back(std::isfinite(v) ? json(std::round(v * 1e5) / 1e5) : json());
    return {{"index", index},
            {"angle_deg", angle_deg},
            {"length_mm", length_mm},
            {"groove", groove},
            {"top_left", {top_left.x(), top_left.y()}},
            {"top_right", {top_right.x(), top_right.y()}},
            {"root_gap_mm", root_gap_mm},
            {"width_mm", width_mm},
            {"mismatch_mm", mismatch_mm},
            {"confidence", confidence},
            {"profiles", profiles},
            {"grooves", grooves},
            {"r_mm", bins}};
  }
  static SectionSurface from_json(const json& j) {
    SectionSurface s;
    s.index = j.at("index").get<int>();
    s.angle_deg = j.at("angle_deg").get<double>();
    s.length_mm = j.at("length_mm").get<double>();
    s.groove = j.at("groove").get<bool>();
    s.top_left = {j.at("top_left")[0].get<double>(), j.at("top_left")[1].get<double>()};
    s.top_right = {j.at("top_right")[0].get<double>(), j.at("top_right")[1].get<double>()};
    s.root_gap_mm = j.at("root_gap_mm").get<double>();
    s.width_mm = j.at("width_mm").get<double>();
    s.mismatch_mm = j.at("mismatch_mm").get<double>();
    s.confidence = j.at("confidence").get<double>();
    s.profiles = j.at("profiles").get<int>();
    s.grooves = j.at("grooves").get<int>();
    const json& bins = j.at("r_mm");
    for (int k = 0; k < kBins && k < int(bins.size()); ++k)
      s.r[k] = bins[k].is_null() ? std::nan("") : bins[k].get<double>();
    return s;
  }
};

// The cap's crown above the chord: a parabola `height` high over `width` (as the planner's).
double crown_at(double width, double height, double lateral) {
  const double u = 2 * lateral / width;
  return std::abs(u) < 1 ? height * (1 - u * u) : 0.0;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Bins without points (a shadow at the root) bridged linearly from their neighbours.
void bridge(std::vector<double>& r) {
  int last = -1;
  for (int k = 0; k < kBins; ++k) {
    if (!std::isfinite(r[k])) continue;
    if (last >= 0 && k - last > 1)
      for (int i = last + 1; i < k; ++i)
        r[i] = r[last] + (r[k] - r[last]) * double(i - last) / double(k - last);
    last = k;
  }
}

// ---- the job's geometry ----

struct Geometry {
  Pose pipe = Pose::Identity();  // the pipe frame in the base
  double radius = 100;
  int sections = 8;
  [[nodiscard]] double section_deg() const { return 360.0 / sections; }
  [[nodiscard]] double angle_of(int s) const { return s * section_deg(); }
  // Pass k of the n that scan section s: tangent to the outer surface at its own middle, over
  // 1/n of the section's arc plus 1 mm (the passes of all sections cover the circumference).
  [[nodiscard]] world::ScanPass pass(int s, int k, int n, double speed) const {
    return pass_at(angle_of(s) + section_deg() * ((k + 0.5) / n - 0.5),
                   2 * std::numbers::pi * radius / (sections * n) + 1.0, speed);
  }
  // A pass of `length` tangent to the outer surface at phi_deg, towards increasing phi.
  [[nodiscard]] world::ScanPass pass_at(double phi_deg, double length, double speed) const {
    const double phi = phi_deg * kDeg;
    const Eigen::Vector3d e_r(0, std::sin(phi), std::cos(phi)),
        e_phi(0, std::cos(phi), -std::sin(phi));
    world::ScanPass p;
    p.from = radius * e_r - 0.5 * length * e_phi;
    p.to = radius * e_r + 0.5 * length * e_phi;
    p.up = e_r;
    p.speed_mm_s = speed;
    return p;
  }
  // The torch TCP aiming at (x, r) of section s, square to the weld with the work angle (about
  // the travel direction, + towards +x), travelling towards increasing phi.
  [[nodiscard]] Pose torch_at(double x, double r, double phi_deg, double work_deg) const {
    const double phi = phi_deg * kDeg;
    const Eigen::Vector3d e_r(0, std::sin(phi), std::cos(phi)),
        e_phi(0, std::cos(phi), -std::sin(phi));
    const Eigen::Vector3d z =
        (Eigen::AngleAxisd(-work_deg * kDeg, e_phi) * (-e_r)).normalized();  // into the groove
    Pose local = Pose::Identity();
    local.linear().col(0) = e_phi;
    local.linear().col(2) = z;
    local.linear().col(1) = z.cross(e_phi).normalized();
    local.linear().col(0) = local.linear().col(1).cross(z);
    local.translation() = Eigen::Vector3d(x, r * std::sin(phi), r * std::cos(phi));
    return pipe * local;
  }
};

// ---- the journal ----

struct Journal {
  std::string job;
  std::string stage = "started";  // then scanned, welding, done; or refused
  std::vector<SectionSurface> initial;
  std::vector<double> target_area_mm2;
  double cap_width_mm = 0;
  json layers = json::array();   // each: index, beads (as welded), sections_done per bead, done
  json rescans = json::array();  // the sections after each layer (for the fill per layer)

  [[nodiscard]] json to_json() const {
    json initial_json = json::array();
    for (const SectionSurface& s : initial) initial_json.push_back(s.to_json());
    return {{"format", kJournalFormat},
            {"version", kJournalVersion},
            {"job", job},
            {"stage", stage},
            {"initial", initial_json},
            {"target_area_mm2", target_area_mm2},
            {"cap_width_mm", cap_width_mm},
            {"layers", layers},
            {"rescans", rescans}};
  }
  static Result<Journal> from_json(const json& j, const fs::path& file) {
    if (j.value("format", "") != kJournalFormat)
      return make_error(ErrorCode::invalid_argument, "not a weld journal", file.string());
    if (j.value("version", 0) != kJournalVersion)
      return make_error(ErrorCode::incompatible,
                        fmt::format("journal version {} (this seamtrack reads {})",
                                    j.value("version", 0), kJournalVersion),
                        file.string());
    Journal journal;
    try {
      journal.job = j.at("job").get<std::string>();
      journal.stage = j.at("stage").get<std::string>();
      for (const json& s : j.at("initial")) journal.initial.push_back(SectionSurface::from_json(s));
      journal.target_area_mm2 = j.at("target_area_mm2").get<std::vector<double>>();
      journal.cap_width_mm = j.at("cap_width_mm").get<double>();
      journal.layers = j.at("layers");
      journal.rescans = j.at("rescans");
    } catch (const json::exception& e) {
      return make_error(ErrorCode::invalid_argument, std::string("a damaged journal: ") + e.what(),
                        file.string());
    }
    return journal;
  }
};

Status write_journal(const fs::path& file, const Journal& journal) {
  return write_file_atomically(file, journal.to_json().dump(1));
}

// ---- the run ----

host::DetectorInstance* find_detector(host::Cell& cell, const std::string& id) {
  for (const auto& d : cell.detectors())
    if (id.empty() ? d->plugin().name == "v-groove" : d->id() == id) return d.get();
  return nullptr;
}

host::OptimiserInstance* find_planner(host::Cell& cell, const std::string& id) {
  for (const auto& o : cell.optimisers())
    if ((id.empty() && o->accepts(LayerPlanProblem::kType)) || o->id() == id) return o.get();
  return nullptr;
}

double measure(const Feature& f, const char* key) {
  auto it = f.measures.find(key);
  return it == f.measures.end() ? std::nan("") : it->second;
}

// A bead as welded: per section where it aimed (the pipe's x and r), its area and its speed.
struct Bead {
  int layer = 0, order = 0, slice = 0;
  double start_deg = 0, end_deg = 0, work_angle_deg = 0;
  double width_mm = 8, crown_mm = 0.3;  // what the deposition model lays (virtual cell)
  std::vector<double> x_mm, r_mm, area_mm2, speed_mm_s, heat_input_kj_mm, scatter;

  [[nodiscard]] json to_json() const {
    return {{"layer", layer},
            {"order", order},
            {"slice", slice},
            {"start_deg", start_deg},
            {"end_deg", end_deg},
            {"work_angle_deg", work_angle_deg},
            {"width_mm", width_mm},
            {"crown_mm", crown_mm},
            {"x_mm", x_mm},
            {"r_mm", r_mm},
            {"area_mm2", area_mm2},
            {"speed_mm_s", speed_mm_s},
            {"heat_input_kj_mm", heat_input_kj_mm},
            {"scatter", scatter}};
  }
  static Bead from_json(const json& j) {
    Bead b;
    b.layer = j.at("layer");
    b.order = j.at("order");
    b.slice = j.at("slice");
    b.start_deg = j.at("start_deg");
    b.end_deg = j.at("end_deg");
    b.work_angle_deg = j.at("work_angle_deg");
    b.width_mm = j.at("width_mm");
    b.crown_mm = j.at("crown_mm");
    b.x_mm = j.at("x_mm").get<std::vector<double>>();
    b.r_mm = j.at("r_mm").get<std::vector<double>>();
    b.area_mm2 = j.at("area_mm2").get<std::vector<double>>();
    b.speed_mm_s = j.at("speed_mm_s").get<std::vector<double>>();
    b.heat_input_kj_mm = j.at("heat_input_kj_mm").get<std::vector<double>>();
    b.scatter = j.at("scatter").get<std::vector<double>>();
    return b;
  }
  // The bead's pieces: one per section it crosses, then the overlap.
  [[nodiscard]] int pieces(int sections) const { return sections + 1; }
};

class WeldRunner {
 public:
  WeldRunner(CellSession& session, const WeldJob& job, const fs::path& out_dir, const WeldRun& run,
             const Output& out)
      : session_(session), job_(job), out_dir_(out_dir), run_(run), out_(out) {
    geometry_.pipe = pose6(job.pipe_pose);
    geometry_.radius = job.outer_diameter_mm / 2;
    geometry_.sections = job.sections;
  }

  Result<json> run();

 private:
  Status prepare();
  // Every section scanned and measured. The plate line's corners at the x of the first scan's
  // corners once there is one (the detector's, of this scan, before).
  Result<std::vector<SectionSurface>> scan(const std::string& what);
  // Each section's profiles with their flange poses: by the robot alone (tangent passes), or by
  // one turn of the positioner under the still head.
  Result<std::vector<Scan>> acquire_by_robot();
  Result<std::vector<Scan>> acquire_by_positioner();
  [[nodiscard]] bool uses_positioner() const {
    return job_.scan_with_positioner && session_.cell->robot().has_positioner();
  }
  Result<SectionSurface> measure_section(int s, const Scan& scan) const;
  Result<LayerPlanProblem> plan(const std::vector<SectionSurface>& sections, int layers_done);
  Bead bead_from_plan(const PlannedBead& planned, const PlannedLayer& layer,
                      const LayerPlanProblem& problem,
                      const std::vector<SectionSurface>& now) const;
  Status program(const Bead& bead);
  Status weld_piece(const Bead& bead, int piece);
  Status replay();
  Status journal() { return write_journal(out_dir_ / "job-state.json", journal_); }
  std::vector<SectionMeasure> inspect_sections(const std::vector<SectionSurface>& final) const;
  // The virtual cell's truth: the metal laid at section s so far, over the scan's span (mm^2).
  double true_area(std::size_t s) const;
  json fill_per_section(const std::vector<SectionSurface>& before,
                        const std::vector<SectionSurface>& after,
                        const std::vector<double>& target) const;

  CellSession& session_;
  const WeldJob& job_;
  fs::path out_dir_;
  WeldRun run_;
  const Output& out_;
  Geometry geometry_;
  model::Parameters parameters_{};
  host::DetectorInstance* detector_ = nullptr;
  host::OptimiserInstance* planner_ = nullptr;
  std::shared_ptr<const world::VGroovePipe> true_pipe_;  // virtual cell only
  std::optional<world::WeldMetal> metal_;
  Journal journal_;
  int sections_welded_ = 0;  // in this process, for the crash drill
};

Status WeldRunner::prepare() {
  host::Cell& cell = *session_.cell;
  const std::string manifest = session_.check.manifest.file.string();
  if (!cell.sensor())
    return make_error(ErrorCode::invalid_argument, "the cell has no sensor", manifest);
  detector_ = find_detector(cell, job_.detector);
  if (!detector_)
    return make_error(ErrorCode::invalid_argument,
                      "the cell has no v-groove detector: add `detectors: [{id: groove, plugin: "
                      "v-groove}]`",
                      manifest);
  planner_ = find_planner(cell, job_.optimiser);
  if (!planner_ || !planner_->accepts(LayerPlanProblem::kType))
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("the cell has no optimiser for {}: add `optimisers: [{{id: fill, "
                                  "plugin: multilayer-fill}}]`",
                                  LayerPlanProblem::kType),
                      manifest);
  if (!cell.robot().has_motion())
    return make_error(ErrorCode::invalid_argument, "the robot link cannot move", cell.robot().id());
  if (!session_.world)
    return make_error(
        ErrorCode::unavailable,
        "welding needs the virtual cell's welding process (a `world:` section): "
        "starting and watching a real power source is not built yet (docs/welding.md)",
        manifest);
  true_pipe_ = world::pipe_of(session_.world->shared_scene());
  if (!true_pipe_)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("the virtual cell's scene `{}` is not a V-groove pipe",
                                  session_.world->scene().name()),
                      manifest);
  metal_.emplace(*true_pipe_);
  auto p = choose_calibration(job_.calibration, session_);
  if (!p) return p.error();
  parameters_ = *p;
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  if (ec) return make_error(ErrorCode::io, "cannot create the folder: " + ec.message(), out_dir_);
  return {};
}

Result<std::vector<Scan>> WeldRunner::acquire_by_robot() {
  const Pose hand_eye = model::hand_eye_pose(parameters_);
  std::vector<Scan> scans;
  for (int s = 0; s < job_.sections; ++s) {
    Scan& scan = scans.emplace_back();
    scan.parameters = parameters_;
    for (int k = 0; k < job_.scan_passes; ++k) {
      const world::ScanPass pass = geometry_.pass(s, k, job_.scan_passes, job_.scan_speed_mm_s);
      const PlannedPass planned =
          plan_pass(geometry_.pipe * virtual_cell::sensor_pose_on_pass(pass, 0),
                    geometry_.pipe * virtual_cell::sensor_pose_on_pass(pass, 1), hand_eye,
                    job_.scan_speed_mm_s);
      auto scanned = scan_pass(session_, planned);
      if (!scanned) return scanned.error();
      for (ScannedProfile& p : scanned->profiles) {
        scan.poses.push_back({p.profile.trigger_time, p.flange});
        scan.profiles.push_back(std::move(p.profile));
      }
    }
  }
  return scans;
}

// The head stands over the groove at the top (phi = 0 in the pipe frame at axis 0). Turning the
// axis to a brings the pipe's phi = a under it, so a turn from -half a section (less a run-in)
// to 360 less half a section (plus the run-in) passes every section under the head once, and a
// profile belongs to the section its axis angle is in. Its points are in the pipe frame turned by
// that angle; the (x, r) half-plane the sections are measured in is the same in every turn of
// it, so only the section needs the angle. The axis then turns back to the whole turn it began
// at (the pipe frame of the job again), ready to weld.
Result<std::vector<Scan>> WeldRunner::acquire_by_positioner() {
  host::RobotLinkInstance& robot = session_.cell->robot();
  auto now = robot.read_axis();
  if (!now) return now.error();
  const double zero = 360.0 * std::round(now->angle_deg / 360.0);
  const double half = geometry_.section_deg() / 2;
  const double run_in = 2.0 / geometry_.radius / kDeg;  // 2 mm of the circumference
  PlannedTurn turn;
  const world::ScanPass top = geometry_.pass_at(0, 1.0, job_.scan_speed_mm_s);
  turn.flange = geometry_.pipe * virtual_cell::sensor_pose_on_pass(top, 0.5) *
                model::hand_eye_pose(parameters_).inverse();
  turn.from_deg = zero - half - run_in;
  turn.to_deg = zero + 360 - half + run_in;
  turn.speed_deg_s = job_.scan_speed_mm_s / geometry_.radius / kDeg;
  auto scanned = scan_turn(session_, turn);
  if (!scanned) return scanned.error();
  // Back to where the turn began, so that scan after scan never winds the axis up (a real
  // station has soft limits and cables).
  if (Status s = turn_axis_to(session_, zero, 60); !s) return s.error();
  if (scanned->unresolved * 10 > scanned->profiles.size() + scanned->unresolved)
    return make_error(
        ErrorCode::unavailable,
        fmt::format("{} of {} profiles of the turn have no pose or axis angle at "
                    "their trigger time (gaps in the link's samples)",
                    scanned->unresolved, scanned->profiles.size() + scanned->unresolved),
        session_.cell->robot().id());
  std::vector<Scan> scans(job_.sections);
  for (Scan& scan : scans) scan.parameters = parameters_;
  for (std::size_t k = 0; k < scanned->profiles.size(); ++k) {
    const double a = scanned->axis_deg[k] - zero;
    const int s =
        ((int(std::floor((a + half) / geometry_.section_deg())) % job_.sections) + job_.sections) %
        job_.sections;
    ScannedProfile& p = scanned->profiles[k];
    scans[s].poses.push_back({p.profile.trigger_time, p.flange});
    scans[s].profiles.push_back(std::move(p.profile));
  }
  return scans;
}

Result<std::vector<SectionSurface>> WeldRunner::scan(const std::string& what) {
  const auto started = std::chrono::steady_clock::now();
  const bool by_positioner = uses_positioner();
  auto scans = by_positioner ? acquire_by_positioner() : acquire_by_robot();
  if (!scans) return scans.error();
  std::vector<SectionSurface> sections;
  for (int s = 0; s < job_.sections; ++s) {
    auto section = measure_section(s, (*scans)[s]);
    if (!section) return section.error();
    sections.push_back(std::move(*section));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  out_.say("  {}: {} sections scanned {} in {:.1f} s", what, sections.size(),
           by_positioner ? "in one turn of the positioner" : "by the robot", seconds);
  return sections;
}

Result<SectionSurface> WeldRunner::measure_section(int s, const Scan& scan) const {
  const model::Triangulator tri(parameters_);
  const Pose pipe_from_base = geometry_.pipe.inverse();
  auto detection = detector_->detect(scan);
  if (!detection) return detection.error();
  SectionSurface section;
  section.index = s;
  section.angle_deg = geometry_.angle_of(s);
  section.length_mm = 2 * std::numbers::pi * geometry_.radius / job_.sections;
  section.profiles = int(scan.profiles.size());
  std::vector<std::vector<double>> bins(kBins);
  const auto to_pipe = [&](const Pose& flange, const Eigen::Vector3d& sensor) {
    const Eigen::Vector3d q = pipe_from_base * tri.base_point(flange, sensor);
    return Eigen::Vector2d(q.x(), std::hypot(q.y(), q.z()));
  };
  for (std::size_t k = 0; k < scan.profiles.size(); ++k)
    for (const ProfilePoint& pt : scan.profiles[k].points) {
      const Eigen::Vector3d sp = tri.sensor_point(pt.u, pt.v);
      if (!sp.allFinite()) continue;
      const Eigen::Vector2d q = to_pipe(scan.poses[k].pose, sp);
      const int bin = int(std::lround((q.x() - kBinX0) / kBinDx));
      if (bin >= 0 && bin < kBins) bins[bin].push_back(q.y());
    }
  for (int k = 0; k < kBins; ++k) section.r[k] = median(bins[k]);
  bridge(section.r);
  std::vector<double> lx, lr, rx, rr, gap, width, mismatch, confidence;
  for (const Feature& f : detection->features) {
    if (f.type != "v-groove") continue;
    const Pose& flange = scan.poses[f.profile_index].pose;
    const Eigen::Vector2d l =
        to_pipe(flange, {0, measure(f, "top_left_y_mm"), measure(f, "top_left_z_mm")});
    const Eigen::Vector2d r =
        to_pipe(flange, {0, measure(f, "top_right_y_mm"), measure(f, "top_right_z_mm")});
    // The sensor's y runs along the pipe's x either way round: left is the smaller x.
    const bool flipped = l.x() > r.x();
    lx.push_back(flipped ? r.x() : l.x());
    lr.push_back(flipped ? r.y() : l.y());
    rx.push_back(flipped ? l.x() : r.x());
    rr.push_back(flipped ? l.y() : r.y());
    gap.push_back(measure(f, "root_gap_mm"));
    width.push_back(measure(f, "width_mm"));
    mismatch.push_back((flipped ? -1 : 1) * measure(f, "mismatch_mm"));
    confidence.push_back(f.confidence);
  }
  section.grooves = int(lx.size());
  section.groove = section.grooves > 0 && 2 * section.grooves >= section.profiles;
  if (section.grooves > 0) {
    section.top_left = {median(lx), median(lr)};
    section.top_right = {median(rx), median(rr)};
    section.root_gap_mm = median(gap);
    section.width_mm = median(width);
    section.mismatch_mm = median(mismatch);
    section.confidence = median(confidence);
  }
  if (s < int(journal_.initial.size()))
    section.fit_plate_line(journal_.initial[s].top_left.x(), journal_.initial[s].top_right.x(),
                           0.5 * journal_.cap_width_mm + 1.0);
  else if (section.grooves > 0)
    section.fit_plate_line(section.top_left.x(), section.top_right.x());
  return section;
}

Result<LayerPlanProblem> WeldRunner::plan(const std::vector<SectionSurface>& sections,
                                          int layers_done) {
  LayerPlanProblem problem;
  for (std::size_t k = 0; k < sections.size(); ++k) {
    const SectionSurface& s = sections[k];
    // After the first layer the corners are where the first scan found them (they do not move,
    // and a nearly full groove is too shallow for the detector): scan() puts them there.
    if (layers_done == 0 && !s.groove) {
      return make_error(ErrorCode::not_found,
                        fmt::format("section {} ({:.0f} deg): no groove found in {} of {} profiles",
                                    s.index, s.angle_deg, s.profiles - s.grooves, s.profiles));
    }
    problem.sections.push_back(s.remaining());
  }
  problem.process = job_.process;
  problem.layers = job_.layers - layers_done;
  problem.layers_done = layers_done;
  problem.cap_height_mm = job_.cap_height_mm;
  problem.cap_overhang_mm = job_.cap_overhang_mm;
  auto solved = planner_->optimise(problem);
  if (!solved) return solved.error();
  return problem;
}

Bead WeldRunner::bead_from_plan(const PlannedBead& planned, const PlannedLayer& layer,
                                const LayerPlanProblem& problem,
                                const std::vector<SectionSurface>& now) const {
  Bead b;
  b.layer = planned.layer;
  b.order = planned.order;
  b.slice = planned.slice;
  b.start_deg = planned.start_deg;
  b.end_deg = planned.end_deg;
  b.work_angle_deg = planned.work_angle_deg;
  const bool cap = layer.top_depth_mm < 0;
  const double n = double(layer.beads.size());
  double widest = 0;
  for (const GrooveSection& g : problem.sections)
    widest = std::max(widest, g.profile.back().x() - g.profile.front().x());
  // What the virtual process lays: a cap bead crowned as the job asks over its share of the cap's
  // width; a fill bead wets its share of the groove plus a little and crowns slightly.
  b.width_mm = cap ? (widest + 2 * job_.cap_overhang_mm) / n : widest / n + 1.0;
  b.crown_mm = cap ? job_.cap_height_mm : std::min(0.3, 0.05 * b.width_mm);
  std::mt19937_64 random(session_.world ? session_.world->stream_seed("weld") +
                                              1000003ULL * b.layer + 7919ULL * b.order
                                        : 1);
  std::normal_distribution<double> scatter(0.0, job_.scatter_pct / 100.0);
  for (std::size_t s = 0; s < now.size(); ++s) {
    const Eigen::Vector2d aim = now[s].from_chord(planned.lateral_mm[s], -planned.depth_mm[s]);
    b.x_mm.push_back(aim.x());
    b.r_mm.push_back(aim.y());
    b.area_mm2.push_back(planned.area_mm2[s]);
    b.speed_mm_s.push_back(planned.speed_mm_s[s]);
    b.heat_input_kj_mm.push_back(planned.heat_input_kj_mm[s]);
    b.scatter.push_back(scatter(random));
  }
  return b;
}

Status WeldRunner::program(const Bead& bead) {
  auto* variables = session_.cell->robot().capability<Variables>();
  if (!variables) return {};  // the journal and the report still say what each section gets
  const Pose tool = pose6(job_.torch);
  for (std::size_t s = 0; s < bead.x_mm.size(); ++s) {
    const Pose tcp = geometry_.torch_at(bead.x_mm[s], bead.r_mm[s], geometry_.angle_of(int(s)),
                                        bead.work_angle_deg);
    const int index = job_.first_variable + int(s);
    if (Status st = variables->write_position_variable(index, tcp * tool.inverse()); !st) return st;
    if (Status st = variables->write_variable(VariableKind::real, index, bead.speed_mm_s[s]); !st)
      return st;
  }
  return {};
}

// Piece k < sections: the bead's travel from k to k + 1 sections past its start; the last piece:
// the overlap. The bead starts thin and its overlap makes up for it (linear ramps of the overlap's
// length), so the laid area is the planned one all round.
Status WeldRunner::weld_piece(const Bead& bead, int piece) {
  const double section = geometry_.section_deg();
  const double total = bead.end_deg - bead.start_deg;  // 360 + overlap
  const double overlap = total - 360.0;
  const double from = piece * section, to = piece < job_.sections ? from + section : total;
  const Pose scene_from_pipe = session_.world->scene_pose().inverse() * geometry_.pipe;
  const double rate = job_.process.deposition_mm3_s();
  const int n = job_.sections;
  const auto bead_at = [&](double phi_rad) {
    world::BeadAt at{0, 0, bead.width_mm, bead.crown_mm};
    double a = std::fmod(phi_rad / kDeg - bead.start_deg, 360.0);
    if (a < 0) a += 360.0;
    double fraction = 0;
    for (double travelled : {a, a + 360.0}) {
      if (travelled < from || travelled >= to || travelled > total) continue;
      double f = 1;
      if (overlap > 0) f = std::min({1.0, travelled / overlap, (total - travelled) / overlap});
      fraction += std::max(0.0, f);
    }
    if (fraction <= 0) return at;
    // The torch moves linearly between the sections' programmed points; the speed changes at the
    // middle between them.
    const double u = std::fmod(phi_rad / kDeg + 360.0, 360.0) / section;
    const int s0 = int(std::floor(u)) % n, s1 = (s0 + 1) % n, near = int(std::lround(u)) % n;
    const double w = u - std::floor(u);
    // Where the torch really aims, in the scene: the job's pipe frame is its belief of the pipe.
    const double x = (1 - w) * bead.x_mm[s0] + w * bead.x_mm[s1];
    const double r = (1 - w) * bead.r_mm[s0] + w * bead.r_mm[s1];
    at.aim_x_mm =
        (scene_from_pipe * Eigen::Vector3d(x, r * std::sin(phi_rad), r * std::cos(phi_rad))).x();
    at.area_mm2 = fraction * rate * (1 + bead.scatter[near]) / bead.speed_mm_s[near];
    return at;
  };
  metal_->deposit(*true_pipe_, bead_at);
  session_.world->set_scene(std::make_shared<world::WeldedPipe>(true_pipe_, *metal_));
  return {};
}

// The virtual cell after a restart: the beads the journal says were laid, laid again.
Status WeldRunner::replay() {
  int replayed = 0;
  for (const json& layer : journal_.layers)
    for (std::size_t b = 0; b < layer.at("beads").size(); ++b) {
      const Bead bead = Bead::from_json(layer.at("beads")[b]);
      const int done = layer.at("sections_done")[b].get<int>();
      for (int piece = 0; piece < done; ++piece) {
        if (Status s = weld_piece(bead, piece); !s) return s;
        ++replayed;
      }
    }
  if (replayed > 0)
    out_.say("  the virtual cell's groove restored: {} bead sections from the journal", replayed);
  return {};
}

double WeldRunner::true_area(std::size_t s) const {
  const double half = 0.5 * geometry_.section_deg();  // the whole section, as scanned
  const double centre = geometry_.angle_of(int(s));
  double area = 0;
  int n = 0;
  for (double phi = centre - half; phi < centre + half; phi += world::WeldMetal::kPhiStepDeg, ++n)
    area += metal_->area_at(*true_pipe_, phi * kDeg);
  return area / std::max(1, n);
}

json WeldRunner::fill_per_section(const std::vector<SectionSurface>& before,
                                  const std::vector<SectionSurface>& after,
                                  const std::vector<double>& target) const {
  json list = json::array();
  for (std::size_t s = 0; s < before.size() && s < after.size(); ++s) {
    const double half = 0.5 * journal_.cap_width_mm + 3.0;
    const double area = before[s].area_below(half) - after[s].area_below(half);
    list.push_back({{"section", s},
                    {"laid_mm2", area},
                    {"target_mm2", target[s]},
                    {"error_pct", 100 * (area - target[s]) / target[s]}});
  }
  return list;
}

std::vector<SectionMeasure> WeldRunner::inspect_sections(
    const std::vector<SectionSurface>& final) const {
  std::vector<SectionMeasure> measures;
  for (std::size_t s = 0; s < final.size(); ++s) {
    const SectionSurface& initial = journal_.initial[s];
    const SectionSurface& line = final[s];  // heights from this scan's own plate line
    const double half = 0.5 * initial.chord_mm(), cap_half = 0.5 * journal_.cap_width_mm;
    SectionMeasure m;
    m.section = int(s);
    m.angle_deg = initial.angle_deg;
    std::vector<Eigen::Vector2d> points;  // (lateral, height above the plate line)
    for (int k = 0; k < kBins; ++k)
      if (std::isfinite(final[s].r[k]))
        points.push_back(line.chord_coordinates({bin_x(k), final[s].r[k]}));
    double toe_lo = 0, toe_hi = 0;
    for (const Eigen::Vector2d& c : points) {
      if (std::abs(c.x()) > cap_half + 3) continue;
      m.cap_height_mm = std::max(m.cap_height_mm, c.y());
      if (c.y() > 0.05) toe_lo = std::min(toe_lo, c.x()), toe_hi = std::max(toe_hi, c.x());
      if (std::abs(c.x()) <= half) m.underfill_mm = std::max(m.underfill_mm, -c.y());
      const double target = std::abs(c.x()) < cap_half
                                ? crown_at(journal_.cap_width_mm, job_.cap_height_mm, c.x())
                                : 0.0;
      m.deviation_mm = std::max(m.deviation_mm, std::abs(c.y() - target));
    }
    m.cap_width_mm = toe_hi - toe_lo;
    // Undercut beside the cap's toes (without a cap there are no toes: the underfill says it).
    if (m.cap_width_mm > 0)
      for (const Eigen::Vector2d& c : points)
        if ((c.x() < toe_lo && c.x() > toe_lo - 1.5) || (c.x() > toe_hi && c.x() < toe_hi + 1.5))
          m.undercut_mm = std::max(m.undercut_mm, -c.y());
    m.misalignment_mm = std::abs(initial.mismatch_mm);
    measures.push_back(m);
  }
  return measures;
}

}  // namespace

Result<json> WeldRunner::run() {
  const auto started = std::chrono::steady_clock::now();
  if (Status s = prepare(); !s) return s.error();
  const fs::path journal_file = out_dir_ / "job-state.json";
  if (run_.resume) {
    std::ifstream in(journal_file);
    if (!in)
      return make_error(ErrorCode::not_found, "no journal to resume from (run without --resume)",
                        journal_file.string());
    json j;
    try {
      in >> j;
    } catch (const json::exception& e) {
      return make_error(ErrorCode::invalid_argument, std::string("a damaged journal: ") + e.what(),
                        journal_file.string());
    }
    auto read = Journal::from_json(j, journal_file);
    if (!read) return read.error();
    if (read->job != job_.name)
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("the journal is of job `{}`, not `{}`", read->job, job_.name),
                        journal_file.string());
    if (!read->initial.empty() && int(read->initial.size()) != job_.sections)
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("the journal has {} sections, the job {}: it was written by "
                                    "another version of the job file",
                                    read->initial.size(), job_.sections),
                        journal_file.string());
    if (read->stage == "refused")
      return make_error(ErrorCode::invalid_state,
                        "the job was refused before welding: nothing to resume",
                        journal_file.string());
    journal_ = std::move(*read);
    out_.say("weld {}: resuming from the journal (stage {}, {} layer{} begun)", job_.name,
             journal_.stage, journal_.layers.size(), journal_.layers.size() == 1 ? "" : "s");
    if (Status s = replay(); !s) return s.error();
  } else {
    if (fs::exists(journal_file)) {
      std::ifstream in(journal_file);
      const json j = json::parse(in, nullptr, false);
      const std::string stage = j.is_object() ? j.value("stage", "") : "";
      if (stage != "done" && stage != "refused")
        return make_error(ErrorCode::invalid_argument,
                          fmt::format("an unfinished job's journal (stage {}) is here: continue it "
                                      "with --resume, or choose another --out",
                                      stage.empty() ? "unreadable" : stage),
                          journal_file.string());
    }
    journal_.job = job_.name;
    if (Status s = journal(); !s) return s.error();
    out_.say("weld {}: {} sections, {} layers, level {}", job_.name, job_.sections, job_.layers,
             to_string(job_.level));
  }
  json result{{"job", job_.name},
              {"calibration", job_.calibration},
              {"resumed", run_.resume},
              {"scanned_by", uses_positioner() ? "positioner" : "robot"}};

  // 1. The groove all round, and the plan of everything.
  if (journal_.initial.empty()) {
    auto initial = scan("scan all round");
    if (!initial) return initial.error();
    auto problem = plan(*initial, 0);
    if (!problem) return problem.error();
    journal_.initial = *initial;
    if (!problem->findings.empty()) {
      journal_.stage = "refused";
      if (Status s = journal(); !s) return s.error();
      json findings = json::array();
      std::set<std::size_t> named;
      for (const PlanFinding& f : problem->findings) {
        findings.push_back({{"layer", f.layer}, {"section", f.section}, {"message", f.message}});
        named.insert(f.section);
      }
      std::string list;
      for (std::size_t s : named)
        list += fmt::format("{}{} ({:.0f} deg)", list.empty() ? "" : ", ", s,
                            geometry_.angle_of(int(s)));
      out_.say("  refused before welding: the plan cannot be welded at section{} {}",
               named.size() == 1 ? "" : "s", list);
      for (const PlanFinding& f : problem->findings) out_.say("    {}", f.message);
      result["refused"] = true;
      result["findings"] = findings;
      result["message"] =
          fmt::format("refused before welding: section{} {}", named.size() == 1 ? "" : "s", list);
      return result;
    }
    journal_.target_area_mm2 = problem->target_area_mm2;
    double widest = 0;
    for (const GrooveSection& g : problem->sections)
      widest = std::max(widest, g.profile.back().x() - g.profile.front().x());
    journal_.cap_width_mm = widest + 2 * job_.cap_overhang_mm;
    journal_.stage = "scanned";
    if (Status s = journal(); !s) return s.error();
  }
  std::vector<SectionSurface> current = journal_.initial;
  if (!journal_.rescans.empty()) {
    current.clear();
    for (const json& s : journal_.rescans.back()) current.push_back(SectionSurface::from_json(s));
  }

  // 2. Layer by layer: plan what is left, program, weld, re-scan.
  for (int layer = 0; layer < job_.layers; ++layer) {
    if (layer < int(journal_.layers.size()) && journal_.layers[layer].value("done", false))
      continue;
    if (layer >= int(journal_.layers.size())) {
      auto problem = plan(current, layer);
      if (!problem) return problem.error();
      if (!problem->findings.empty()) {
        std::string why;
        for (const PlanFinding& f : problem->findings) why += (why.empty() ? "" : "; ") + f.message;
        return make_error(
            ErrorCode::invalid_state,
            fmt::format("layer {}: what is left cannot be welded: {}", layer + 1, why));
      }
      const PlannedLayer& next = problem->plan.front();
      json entry{{"index", layer},
                 {"top_depth_mm", next.top_depth_mm},
                 {"bottom_depth_mm", next.bottom_depth_mm},
                 {"planned_area_mm2", next.area_mm2},
                 {"beads", json::array()},
                 {"sections_done", json::array()},
                 {"done", false}};
      for (const PlannedBead& b : next.beads) {
        entry["beads"].push_back(bead_from_plan(b, next, *problem, current).to_json());
        entry["sections_done"].push_back(0);
      }
      journal_.layers.push_back(entry);
      journal_.stage = "welding";
      if (Status s = journal(); !s) return s.error();
    }
    json& entry = journal_.layers[layer];
    const std::size_t beads = entry["beads"].size();
    for (std::size_t b = 0; b < beads; ++b) {
      const Bead bead = Bead::from_json(entry["beads"][b]);
      int done = entry["sections_done"][b].get<int>();
      if (done >= bead.pieces(job_.sections)) continue;
      if (Status s = program(bead); !s) return s.error();
      out_.say("  layer {} bead {}/{}: from {:.0f} deg, {:.1f}-{:.1f} mm/s{}", layer + 1, b + 1,
               beads, bead.start_deg,
               *std::min_element(bead.speed_mm_s.begin(), bead.speed_mm_s.end()),
               *std::max_element(bead.speed_mm_s.begin(), bead.speed_mm_s.end()),
               done > 0 ? fmt::format(" (resumed after section {})", done) : "");
      for (; done < bead.pieces(job_.sections); ++done) {
        if (Status s = weld_piece(bead, done); !s) return s.error();
        entry["sections_done"][b] = done + 1;
        if (Status s = journal(); !s) return s.error();
        if (run_.crash_after_sections >= 0 && ++sections_welded_ >= run_.crash_after_sections) {
          out_.say("  crash drill: the process ends here, as if killed");
          std::fflush(nullptr);
          std::raise(SIGKILL);
        }
      }
    }
    auto after = scan(fmt::format("layer {} re-scan", layer + 1));
    if (!after) return after.error();
    std::vector<double> planned = entry["planned_area_mm2"].get<std::vector<double>>();
    entry["fill"] = fill_per_section(current, *after, planned);
    for (std::size_t s = 0; s < entry["fill"].size(); ++s) {  // the truth, for the report
      const double before =
          layer > 0 ? journal_.layers[layer - 1]["fill"][s].value("true_total_mm2", 0.0) : 0.0;
      entry["fill"][s]["true_total_mm2"] = true_area(s);
      entry["fill"][s]["true_laid_mm2"] = true_area(s) - before;
    }
    json rescan = json::array();
    for (const SectionSurface& s : *after) rescan.push_back(s.to_json());
    journal_.rescans.push_back(rescan);
    entry["done"] = true;
    if (Status s = journal(); !s) return s.error();
    double worst = 0;
    for (const json& f : entry["fill"])
      worst = std::max(worst, std::abs(f["error_pct"].get<double>()));
    out_.say("  layer {} laid: worst section {:.1f} % off its planned area", layer + 1, worst);
    current = std::move(*after);
  }

  // 3. Inspection: the last re-scan against the target and ISO 5817.
  const std::vector<SectionMeasure> measures = inspect_sections(current);
  const std::vector<Finding> findings =
      inspect(measures, job_.level, job_.wall_mm, job_.tolerance_mm);
  const json fill = fill_per_section(journal_.initial, current, journal_.target_area_mm2);
  double fill_worst = 0, deviation_worst = 0;
  for (const json& f : fill)
    fill_worst = std::max(fill_worst, std::abs(f["error_pct"].get<double>()));
  for (const SectionMeasure& m : measures)
    deviation_worst = std::max(deviation_worst, m.deviation_mm);
  bool passed = true;
  json findings_json = json::array();
  for (const Finding& f : findings) {
    passed = passed && f.passed;
    findings_json.push_back(to_json(f));
  }
  journal_.stage = "done";
  if (Status s = journal(); !s) return s.error();

  int bead_count = 0;
  json layers = json::array();
  for (const json& entry : journal_.layers) {
    bead_count += int(entry["beads"].size());
    layers.push_back({{"index", entry["index"]},
                      {"beads", entry["beads"].size()},
                      {"top_depth_mm", entry["top_depth_mm"]},
                      {"planned_area_mm2", entry["planned_area_mm2"]},
                      {"fill", entry.value("fill", json::array())},
                      {"speed_mm_s", entry["beads"][0]["speed_mm_s"]},
                      {"start_deg", entry["beads"][0]["start_deg"]}});
  }
  json sections = json::array();
  for (std::size_t s = 0; s < current.size(); ++s) {
    const SectionMeasure& m = measures[s];
    sections.push_back({{"section", s},
                        {"angle_deg", journal_.initial[s].angle_deg},
                        {"root_gap_mm", journal_.initial[s].root_gap_mm},
                        {"width_mm", journal_.initial[s].width_mm},
                        {"target_area_mm2", journal_.target_area_mm2[s]},
                        {"fill_error_pct", fill[s]["error_pct"]},
                        {"deviation_mm", m.deviation_mm},
                        {"cap_height_mm", m.cap_height_mm},
                        {"cap_width_mm", m.cap_width_mm}});
  }
  result["layers"] = int(journal_.layers.size());
  result["beads"] = bead_count;
  result["fill_error_max_pct"] = fill_worst;
  result["max_deviation_mm"] = deviation_worst;
  result["inspection"] = {{"level", to_string(job_.level)},
                          {"edition", "EN ISO 5817:2014, table 1 (t > 3 mm)"},
                          {"tolerance_mm", job_.tolerance_mm},
                          {"passed", passed},
                          {"findings", findings_json}};
  result["sections"] = sections;
  result["layer_plan"] = layers;
  result["cap_width_mm"] = journal_.cap_width_mm;

  // The truth of the virtual cell: the metal really laid, against the same targets.
  double true_fill = 0;
  json truth = json::array();
  for (std::size_t s = 0; s < current.size(); ++s) {
    const double area = true_area(s);
    const double error = 100 * (area - journal_.target_area_mm2[s]) / journal_.target_area_mm2[s];
    true_fill = std::max(true_fill, std::abs(error));
    truth.push_back({{"section", s}, {"laid_mm2", area}, {"fill_error_pct", error}});
  }
  result["truth"] = {{"fill_error_max_pct", true_fill}, {"sections", truth}};
  result["elapsed_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  // Per section, the final profile against the target, for the report.
  json profiles = json::array();
  for (std::size_t s = 0; s < current.size(); ++s) {
    json lateral = json::array(), measured = json::array(), target = json::array();
    for (int k = 0; k < kBins; k += 2) {
      if (!std::isfinite(current[s].r[k])) continue;
      const Eigen::Vector2d c = current[s].chord_coordinates({bin_x(k), current[s].r[k]});
      if (std::abs(c.x()) > 0.5 * journal_.cap_width_mm + 4) continue;
      lateral.push_back(c.x());
      measured.push_back(c.y());
      target.push_back(crown_at(journal_.cap_width_mm, job_.cap_height_mm, c.x()));
    }
    profiles.push_back({{"lateral_mm", lateral}, {"height_mm", measured}, {"target_mm", target}});
  }
  for (std::size_t s = 0; s < profiles.size(); ++s) result["sections"][s]["profile"] = profiles[s];
  if (Status s = write_weld_report(out_dir_, result, profiles); !s) return s.error();
  result["report"] = (out_dir_ / "weld.html").string();
  out_.say("  fill: worst section {:.2f} % of its target area; deviation from the target {:.3f} mm",
           fill_worst, deviation_worst);
  out_.say("  inspection (ISO 5817 level {}): {}", to_string(job_.level),
           passed ? "passed" : "FAILED");
  for (const Finding& f : findings)
    if (!f.passed)
      out_.say("    section {} ({:.0f} deg): {} {:.2f} mm > {:.2f} mm", f.section, f.angle_deg,
               f.imperfection, f.measured_mm, f.limit_mm);
  out_.say("  report: {}", (out_dir_ / "weld.html").string());
  return result;
}

Result<WeldJob> read_weld_job(const fs::path& file) {
  auto loaded = load_job_file(file);
  if (!loaded) return loaded.error();
  const YAML::Node& root = *loaded;
  WeldJob job;
  job.file = file;
  JobReader r{file, {}};
  r.only(root, "",
         {"job", "cell", "calibration", "pipe", "sections", "layers", "cap", "process", "torch",
          "scan", "variables", "inspection", "virtual_process", "detector", "optimiser"});
  r.common(root, job.name, job.cell, job.calibration);
  if (root["detector"]) job.detector = root["detector"].as<std::string>();
  if (root["optimiser"]) job.optimiser = root["optimiser"].as<std::string>();
  const YAML::Node pipe = root["pipe"];
  if (!pipe) r.fail("pipe", "missing: {pose: [X, Y, Z, Rx, Ry, Rz], outer_diameter_mm, wall_mm}");
  r.only(pipe, "pipe.", {"pose", "outer_diameter_mm", "wall_mm"});
  if (pipe) {
    r.six(pipe, "pose", job.pipe_pose, true, "pipe.");
    r.number(pipe, "outer_diameter_mm", job.outer_diameter_mm, 10, 5000, "pipe.");
    r.number(pipe, "wall_mm", job.wall_mm, 1, 200, "pipe.");
  }
  r.integer(root, "sections", job.sections, 4, 72);
  r.integer(root, "layers", job.layers, 1, 50);
  const YAML::Node cap = root["cap"];
  r.only(cap, "cap.", {"height_mm", "overhang_mm"});
  if (cap) {
    r.number(cap, "height_mm", job.cap_height_mm, 0, 10, "cap.");
    r.number(cap, "overhang_mm", job.cap_overhang_mm, 0, 10, "cap.");
  }
  const YAML::Node process = root["process"];
  r.only(process, "process.",
         {"wire_diameter_mm", "wire_feed_m_min", "deposition_efficiency", "min_travel_mm_s",
          "max_travel_mm_s", "voltage_v", "current_a", "arc_efficiency", "min_heat_input_kj_mm",
          "max_heat_input_kj_mm", "max_bead_width_mm", "wall_angle_deg", "overlap_mm",
          "start_shift_deg"});
  if (process) {
    WeldProcess& p = job.process;
    const std::string w = "process.";
    r.number(process, "wire_diameter_mm", p.wire_diameter_mm, 0.3, 5, w);
    r.number(process, "wire_feed_m_min", p.wire_feed_m_min, 0.5, 30, w);
    r.number(process, "deposition_efficiency", p.deposition_efficiency, 0.5, 1, w);
    r.number(process, "min_travel_mm_s", p.min_travel_mm_s, 0.1, 100, w);
    r.number(process, "max_travel_mm_s", p.max_travel_mm_s, 0.1, 200, w);
    r.number(process, "voltage_v", p.voltage_v, 5, 60, w);
    r.number(process, "current_a", p.current_a, 10, 1000, w);
    r.number(process, "arc_efficiency", p.arc_efficiency, 0.1, 1, w);
    r.number(process, "min_heat_input_kj_mm", p.min_heat_input_kj_mm, 0, 10, w);
    r.number(process, "max_heat_input_kj_mm", p.max_heat_input_kj_mm, 0, 10, w);
    r.number(process, "max_bead_width_mm", p.max_bead_width_mm, 1, 50, w);
    r.number(process, "wall_angle_deg", p.wall_angle_deg, 0, 45, w);
    r.number(process, "overlap_mm", p.overlap_mm, 0, 100, w);
    r.number(process, "start_shift_deg", p.start_shift_deg, 0, 360, w);
  }
  if (root["torch"]) r.six(root, "torch", job.torch, true);
  const YAML::Node scan = root["scan"];
  r.only(scan, "scan.", {"speed_mm_s", "passes_per_section", "positioner"});
  if (scan) {
    r.number(scan, "speed_mm_s", job.scan_speed_mm_s, 0.5, 500, "scan.");
    r.integer(scan, "passes_per_section", job.scan_passes, 1, 20, "scan.");
    r.boolean(scan, "positioner", job.scan_with_positioner, "scan.");
  }
  r.integer(root, "variables", job.first_variable, 0, 127);
  const YAML::Node inspection = root["inspection"];
  r.only(inspection, "inspection.", {"level", "tolerance_mm"});
  if (inspection) {
    if (inspection["level"]) {
      auto level = parse_quality_level(inspection["level"].as<std::string>());
      if (!level)
        r.fail("inspection.level", "must be B, C or D (ISO 5817 quality levels)");
      else
        job.level = *level;
    }
    r.number(inspection, "tolerance_mm", job.tolerance_mm, 0.01, 10, "inspection.");
  }
  const YAML::Node virtual_process = root["virtual_process"];
  r.only(virtual_process, "virtual_process.", {"scatter_pct"});
  if (virtual_process)
    r.number(virtual_process, "scatter_pct", job.scatter_pct, 0, 20, "virtual_process.");
  if (!r.status) return r.status.error();
  if (job.first_variable + job.sections > 128)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("variables: {} + {} sections runs past P127", job.first_variable, job.sections),
        file.string());
  return job;
}

Result<json> run_weld_job(CellSession& session, const WeldJob& job, const fs::path& out_dir,
                          const WeldRun& run, const Output& out) {
  WeldRunner runner(session, job, out_dir, run, out);
  return runner.run();
}

}  // namespace seamtrack::cli
