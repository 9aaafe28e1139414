#include "lap_validation.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Geometry>

#include "scanner.hpp"
#include "seamtrack/atomic_file.hpp"
#include "seamtrack/world/lap_joint.hpp"
#include "validation_plot.hpp"

namespace seamtrack::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kRadians = std::numbers::pi / 180.0;

struct PoseDef {
  const char* name;
  double dz_mm, rx_deg, ry_deg;
};

// Edge points of one scan falling into one bin along the seam.
struct Bin {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();  // (y, z) in the seam frame
  int count = 0;
  [[nodiscard]] std::optional<Eigen::Vector2d> mean() const {
    if (count == 0) return std::nullopt;
    return sum / count;
  }
};

host::DetectorInstance* lap_detector(host::Cell& cell, const std::string& id) {
  for (const auto& d : cell.detectors())
    if (id.empty() ? d->plugin().name == "lap-seam" : d->id() == id) return d.get();
  return nullptr;
}

}  // namespace

Result<json> validate_lap_seam(CellSession& session, const model::Parameters& p,
                               const std::string& calibration_name, const LapValidationOptions& o,
                               const fs::path& out_dir, const Output& out) {
  const auto started = std::chrono::steady_clock::now();
  const std::string manifest = session.check.manifest.file.string();
  if (!session.world)
    return make_error(ErrorCode::invalid_argument,
                      "validate lap-seam runs on the virtual cell (a `world:` section with the "
                      "lap-joint scene)",
                      manifest);
  const auto* lap = dynamic_cast<const world::LapJoint*>(&session.world->scene());
  if (!lap)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("the scene is `{}`, a {} scene: validate lap-seam needs a "
                                  "lap-joint scene (world.scene: lap-joint)",
                                  session.world->scene().name(), session.world->scene().kind()),
                      manifest);
  host::DetectorInstance* detector = lap_detector(*session.cell, o.detector);
  if (!detector)
    return make_error(ErrorCode::invalid_argument,
                      o.detector.empty()
                          ? std::string("the cell has no lap-seam detector: add `detectors: [{id: "
                                        "edge, plugin: lap-seam}]`")
                          : fmt::format("the cell has no detector `{}`", o.detector),
                      manifest);
  if (o.repeats < 2)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} repeat(s): repeatability needs at least 2", o.repeats));
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return make_error(ErrorCode::io, "cannot create the folder: " + ec.message(), out_dir);

  const world::ScanPass& pass = lap->scan_passes().front();
  const double pass_mm = (pass.to - pass.from).norm();
  const double length = std::min(o.length_mm, pass_mm);
  const double s0 = 0.5 - 0.5 * length / pass_mm, s1 = 0.5 + 0.5 * length / pass_mm;
  const PoseDef poses[] = {{"REF", 0, 0, 0},         {"+DZ", o.dz_mm, 0, 0},
                           {"-DZ", -o.dz_mm, 0, 0},  {"+RX", 0, o.rx_deg, 0},
                           {"-RX", 0, -o.rx_deg, 0}, {"+RY", 0, 0, o.ry_deg},
                           {"-RY", 0, 0, -o.ry_deg}};
  constexpr std::size_t kPoses = std::size(poses);
  const Pose scene_pose = session.world->scene_pose();
  // The seam frame: X along the edge, Y across it, Z its normal; the origin on the edge at x = 0.
  const Pose base_to_seam = (scene_pose * Eigen::Translation3d(lap->edge_top(0))).inverse();
  const Pose hand_eye = model::hand_eye_pose(p);
  const auto bins = static_cast<std::size_t>(std::ceil(lap->length_mm() / o.bin_mm));
  std::vector<std::vector<std::vector<Bin>>> found(
      kPoses,
      std::vector<std::vector<Bin>>(static_cast<std::size_t>(o.repeats), std::vector<Bin>(bins)));
  std::string csv = "pose,repeat,profile,x_mm,y_mm,z_mm,confidence\n";
  json pose_reports = json::array();
  out.say("validate lap-seam: {} poses x {} repeats over {:.0f} mm of edge, {} calibration", kPoses,
          o.repeats, length, calibration_name);
  std::vector<std::size_t> profiles(kPoses, 0), edges(kPoses, 0);
  std::vector<double> confidence(kPoses, 0);
  for (std::size_t i = 0; i < kPoses; ++i) {
    const PoseDef& def = poses[i];
    auto sensor_at = [&](double s) {
      Pose q = virtual_cell::sensor_pose_on_pass(pass, s);
      q.linear() =
          q.linear() * (Eigen::AngleAxisd(def.rx_deg * kRadians, Eigen::Vector3d::UnitX()) *
                        Eigen::AngleAxisd(def.ry_deg * kRadians, Eigen::Vector3d::UnitY()))
                           .toRotationMatrix();
      q.translation() -= def.dz_mm * q.linear().col(2);
      return scene_pose * q;
    };
    const PlannedPass plan = plan_pass(sensor_at(s0), sensor_at(s1), hand_eye, pass.speed_mm_s);
    for (int r = 0; r < o.repeats; ++r) {
      auto scanned = scan_pass(session, plan);
      if (!scanned) return scanned.error();
      Scan scan;
      scan.parameters = p;
      scan.profiles.reserve(scanned->profiles.size());
      scan.poses.reserve(scanned->profiles.size());
      for (ScannedProfile& s : scanned->profiles) {
        scan.poses.push_back({s.profile.trigger_time, s.flange});
        scan.profiles.push_back(std::move(s.profile));
      }
      auto detection = detector->detect(scan);
      if (!detection) return detection.error();
      std::size_t here = 0;
      for (const Feature& f : detection->features) {
        if (f.type != "lap-edge") continue;
        const Eigen::Vector3d q = base_to_seam * f.point;
        const auto bin = static_cast<std::ptrdiff_t>(std::floor(q.x() / o.bin_mm));
        if (bin < 0 || bin >= static_cast<std::ptrdiff_t>(bins)) continue;
        Bin& b = found[i][static_cast<std::size_t>(r)][static_cast<std::size_t>(bin)];
        b.sum += Eigen::Vector2d(q.y(), q.z());
        ++b.count;
        confidence[i] += f.confidence;
        ++here;
        csv += fmt::format("{},{},{},{:.4f},{:.5f},{:.5f},{:.3f}\n", def.name, r + 1,
                           f.profile_index, q.x(), q.y(), q.z(), f.confidence);
      }
      profiles[i] += scan.profiles.size();
      edges[i] += here;
      out.say("  {:<4} {:>2}/{}: {} profiles, edge in {}", def.name, r + 1, o.repeats,
              scan.profiles.size(), here);
    }
  }

  // Per bin seen in every repeat of a pose and of REF: the mean over the repeats, and their
  // scatter; accuracy = mean over bins of (pose − REF), repeatability = mean over bins of the
  // scatter; on the virtual cell the truth is the edge itself, y = z = 0 in the seam frame.
  auto bin_stats =
      [&](std::size_t pose,
          std::size_t bin) -> std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sq = Eigen::Vector2d::Zero();
    for (int r = 0; r < o.repeats; ++r) {
      auto m = found[pose][static_cast<std::size_t>(r)][bin].mean();
      if (!m) return std::nullopt;
      sum += *m;
      sq += m->cwiseProduct(*m);
    }
    const double n = o.repeats;
    const Eigen::Vector2d mean = sum / n;
    const Eigen::Vector2d var = ((sq - n * mean.cwiseProduct(mean)) / (n - 1)).cwiseMax(0.0);
    return std::pair{mean, var.cwiseSqrt()};
  };
  std::vector<report::PoseAccuracy> plotted;
  bool passed = true;
  for (std::size_t i = 0; i < kPoses; ++i) {
    Eigen::Vector2d accuracy = Eigen::Vector2d::Zero(), scatter = Eigen::Vector2d::Zero(),
                    truth = Eigen::Vector2d::Zero();
    int n = 0;
    // Each repeat's mean over the same bins, of this pose and of REF: what a repeat shares along
    // its whole pass (the robot's positioning error of that move), for the standard error.
    std::vector<Eigen::Vector2d> pass_mean(static_cast<std::size_t>(o.repeats) * 2,
                                           Eigen::Vector2d::Zero());
    for (std::size_t b = 0; b < bins; ++b) {
      const auto pose = bin_stats(i, b);
      const auto ref = bin_stats(0, b);
      if (!pose || !ref) continue;
      accuracy += pose->first - ref->first;
      scatter += pose->second;
      truth += pose->first;
      for (std::size_t r = 0; r < static_cast<std::size_t>(o.repeats); ++r) {
        pass_mean[2 * r] += *found[i][r][b].mean();
        pass_mean[2 * r + 1] += *found[0][r][b].mean();
      }
      ++n;
    }
    if (n == 0)
      return make_error(ErrorCode::unavailable,
                        fmt::format("pose {}: no stretch of the edge was found in every repeat "
                                    "and in REF's ({} edges in {} profiles)",
                                    poses[i].name, edges[i], profiles[i]));
    accuracy /= n, scatter /= n, truth /= n;
    // The standard error of the accuracy: the variance of a mean of `repeats` passes, of this
    // pose and of REF's (the same passes for REF itself: zero).
    Eigen::Vector2d se = Eigen::Vector2d::Zero();
    if (i != 0) {
      for (int side = 0; side < 2; ++side) {
        Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sq = Eigen::Vector2d::Zero();
        for (std::size_t r = 0; r < static_cast<std::size_t>(o.repeats); ++r) {
          const Eigen::Vector2d m = pass_mean[2 * r + std::size_t(side)] / n;
          sum += m, sq += m.cwiseProduct(m);
        }
        const double k = o.repeats;
        const Eigen::Vector2d mean = sum / k;
        se += ((sq - k * mean.cwiseProduct(mean)) / (k - 1)).cwiseMax(0.0) / k;
      }
      se = se.cwiseSqrt();
    }
    report::PoseAccuracy a{poses[i].name, accuracy.x(), accuracy.y(), scatter.x(), scatter.y()};
    plotted.push_back(a);
    const bool ok =
        std::abs(a.accuracy_y_mm) < o.target_y_mm && std::abs(a.accuracy_z_mm) < o.target_z_mm;
    passed = passed && ok;
    pose_reports.push_back({{"name", a.name},
                            {"accuracy_y_mm", a.accuracy_y_mm},
                            {"accuracy_z_mm", a.accuracy_z_mm},
                            {"accuracy_y_se_mm", se.x()},
                            {"accuracy_z_se_mm", se.y()},
                            {"repeatability_y_mm", a.repeatability_y_mm},
                            {"repeatability_z_mm", a.repeatability_z_mm},
                            {"profiles", profiles[i]},
                            {"edges", edges[i]},
                            {"bins", n},
                            {"mean_confidence", edges[i] ? confidence[i] / double(edges[i]) : 0.0},
                            {"truth_error_y_mm", truth.x()},
                            {"truth_error_z_mm", truth.y()},
                            {"within_targets", ok}});
  }
  // The accuracy's standard error (±): the scatter between passes, mostly the robot's positioning
  // error (one per pass).
  out.say("{:<5} {:>22} {:>22} {:>13} {:>13} {:>11} {:>11}", "pose", "accuracy Y (± s.e.)",
          "accuracy Z (± s.e.)", "repeat. Y", "repeat. Z", "truth Y", "truth Z");
  for (const json& r : pose_reports)
    out.say(
        "{:<5} {:>8.4f} ± {:.4f} mm {:>8.4f} ± {:.4f} mm {:>10.4f} mm {:>10.4f} mm {:>8.4f} mm "
        "{:>8.4f} mm",
        r["name"].get<std::string>(), r["accuracy_y_mm"].get<double>(),
        r["accuracy_y_se_mm"].get<double>(), r["accuracy_z_mm"].get<double>(),
        r["accuracy_z_se_mm"].get<double>(), r["repeatability_y_mm"].get<double>(),
        r["repeatability_z_mm"].get<double>(), r["truth_error_y_mm"].get<double>(),
        r["truth_error_z_mm"].get<double>());
  const fs::path plot = out_dir / "lap-seam-validation.png";
  if (Status s = report::write_pose_accuracy_png(plot, plotted, o.target_y_mm, o.target_z_mm); !s)
    return s.error();
  const fs::path csv_file = out_dir / "lap-seam-edges.csv";
  if (Status s = write_file_atomically(csv_file, csv); !s) return s.error();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  out.say(
      "{} within the targets (|accuracy| < {} mm along Y, < {} mm along Z); {} and {} written "
      "in {:.0f} s",
      passed ? "every pose" : "NOT every pose", o.target_y_mm, o.target_z_mm, plot.string(),
      csv_file.string(), seconds);
  return json{{"poses", pose_reports},
              {"targets", {{"accuracy_y_mm", o.target_y_mm}, {"accuracy_z_mm", o.target_z_mm}}},
              {"passed", passed},
              {"calibration", calibration_name},
              {"repeats", o.repeats},
              {"length_mm", length},
              {"plot", plot.string()},
              {"csv", csv_file.string()},
              {"seconds", seconds}};
}

}  // namespace seamtrack::cli
