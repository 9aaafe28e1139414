#include "seamtrack/tracking/path.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "seamtrack/atomic_file.hpp"
#include "seamtrack/options.hpp"

namespace seamtrack::tracking {
namespace {

using nlohmann::json;
constexpr double kRadians = std::numbers::pi / 180.0;

// n made square to the unit t and unit length; zero when n is (nearly) parallel to t.
Eigen::Vector3d square_to(const Eigen::Vector3d& n, const Eigen::Vector3d& t) {
  const Eigen::Vector3d m = n - n.dot(t) * t;
  return m.norm() > 1e-9 ? Eigen::Vector3d(m.normalized()) : Eigen::Vector3d::Zero();
}

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

}  // namespace

Result<SeamPath> SeamPath::make(std::vector<PathPoint> points) {
  if (points.size() < 2)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("a path needs at least 2 points, not {}", points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    PathPoint& p = points[i];
    if (!std::isfinite(p.s_mm) || !finite(p.position) || !finite(p.tangent) || !finite(p.normal) ||
        !std::isfinite(p.confidence))
      return make_error(ErrorCode::invalid_argument, fmt::format("path point {}: not finite", i));
    if (i > 0 && !(p.s_mm > points[i - 1].s_mm))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("path point {}: s {} mm does not increase (point {}: {} mm)", i,
                                    p.s_mm, i - 1, points[i - 1].s_mm));
    if (p.tangent.norm() < 1e-9)
      return make_error(ErrorCode::invalid_argument, fmt::format("path point {}: no tangent", i));
    p.tangent.normalize();
    p.normal = square_to(p.normal, p.tangent);
    if (p.normal.isZero())
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("path point {}: the normal is parallel to the tangent", i));
    p.confidence = std::clamp(p.confidence, 0.0, 1.0);
  }
  return SeamPath(std::move(points));
}

Result<SeamPath> SeamPath::straight(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                    const Eigen::Vector3d& normal) {
  const double length = (to - from).norm();
  if (!(length > 0))
    return make_error(ErrorCode::invalid_argument, "a straight seam needs two distinct ends");
  const Eigen::Vector3d t = (to - from) / length;
  return make({{0, from, t, normal, 1}, {length, to, t, normal, 1}});
}

PathPoint SeamPath::at(double s_mm) const {
  const double s = std::clamp(s_mm, points_.front().s_mm, points_.back().s_mm);
  auto it = std::upper_bound(points_.begin(), points_.end(), s,
                             [](double v, const PathPoint& p) { return v < p.s_mm; });
  const std::size_t i = std::min<std::size_t>(
      points_.size() - 2, it == points_.begin() ? 0 : (it - points_.begin()) - 1);
  const PathPoint& a = points_[i];
  const PathPoint& b = points_[i + 1];
  const double w = (s - a.s_mm) / (b.s_mm - a.s_mm);
  PathPoint p;
  p.s_mm = s;
  p.position = a.position + w * (b.position - a.position);
  p.tangent = (a.tangent + w * (b.tangent - a.tangent)).normalized();
  p.normal = square_to(a.normal + w * (b.normal - a.normal), p.tangent);
  p.confidence = a.confidence + w * (b.confidence - a.confidence);
  return p;
}

Pose SeamPath::frame_at(double s_mm) const {
  const PathPoint p = at(s_mm);
  Pose f = Pose::Identity();
  f.linear().col(0) = p.tangent;
  f.linear().col(2) = -p.normal;
  f.linear().col(1) = (-p.normal).cross(p.tangent);
  f.translation() = p.position;
  return f;
}

Eigen::Vector3d SeamPath::offset_at(double s_mm, double lateral_mm, double vertical_mm) const {
  const PathPoint p = at(s_mm);
  return lateral_mm * p.tangent.cross(p.normal) + vertical_mm * p.normal;
}

PathProjection SeamPath::project_on_segment(const Eigen::Vector3d& p, std::size_t i,
                                            double& distance) const {
  const PathPoint& a = points_[i];
  const PathPoint& b = points_[i + 1];
  const Eigen::Vector3d ab = b.position - a.position;
  double u = (p - a.position).dot(ab) / ab.squaredNorm();
  PathProjection r;
  // Beyond the ends the first and last segments extend straight on.
  if (u < 0 && i > 0) u = 0;
  if (u > 1 && i + 2 < points_.size()) u = 1;
  r.inside = u >= 0 && u <= 1;
  r.s_mm = a.s_mm + u * (b.s_mm - a.s_mm);
  const Eigen::Vector3d q = a.position + u * ab;
  const PathPoint frame = at(r.s_mm);
  const Eigen::Vector3d d = p - q;
  r.lateral_mm = d.dot(frame.tangent.cross(frame.normal));
  r.vertical_mm = d.dot(frame.normal);
  distance = d.norm();
  return r;
}

PathProjection SeamPath::project(const Eigen::Vector3d& p, std::size_t& hint) const {
  const std::size_t segments = points_.size() - 1;
  std::size_t i = std::min(hint, segments - 1);
  double best = 0;
  PathProjection r = project_on_segment(p, i, best);
  for (int direction : {+1, -1}) {
    for (std::size_t j = i;;) {
      if (direction > 0 ? j + 1 >= segments : j == 0) break;
      j = direction > 0 ? j + 1 : j - 1;
      double d = 0;
      const PathProjection c = project_on_segment(p, j, d);
      if (d >= best) break;
      best = d, r = c, i = j;
    }
  }
  hint = i;
  return r;
}

PathProjection SeamPath::project(const Eigen::Vector3d& p) const {
  // Without a hint: the nearest vertex's segments first.
  std::size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const double d = (points_[i].position - p).squaredNorm();
    if (d < best) best = d, nearest = i;
  }
  std::size_t hint = nearest == 0 ? 0 : nearest - 1;
  return project(p, hint);
}

// ---- Teaching ----

Status TeachOptions::validate() const {
  OptionChecker check("teach");
  check.positive("step_mm", step_mm);
  check.positive("smoothing_mm", smoothing_mm);
  check.require(min_confidence >= 0 && min_confidence <= 1, "min_confidence", min_confidence,
                "must be in [0, 1]");
  check.positive("max_gap_mm", max_gap_mm);
  check.positive("outlier_mm", outlier_mm);
  return check.status();
}

namespace {

struct Ordered {
  double r = 0;  // position along the main direction
  const EdgeSample* sample = nullptr;
  bool outlier = false;
};

struct LocalFit {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double confidence = 0;
  double rms = 0;
  std::size_t count = 0;
  double nearest = 0;  // distance along r from the station to the nearest sample
};

// A weighted line fit p(r) = a + b (r − r0) over the samples within ±h of r0 (tricube weights).
LocalFit fit_at(const std::vector<Ordered>& samples, double r0, double h) {
  LocalFit f;
  auto first = std::lower_bound(samples.begin(), samples.end(), r0 - h,
                                [](const Ordered& o, double v) { return o.r < v; });
  double sw = 0, swr = 0, swc = 0;
  Eigen::Vector3d swp = Eigen::Vector3d::Zero(), swn = Eigen::Vector3d::Zero();
  f.nearest = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, const Ordered*>> used;
  for (auto it = first; it != samples.end() && it->r <= r0 + h; ++it) {
    f.nearest = std::min(f.nearest, std::abs(it->r - r0));
    if (it->outlier) continue;
    const double x = std::abs(it->r - r0) / h;
    const double w = std::pow(1 - x * x * x, 3);
    if (!(w > 0)) continue;
    sw += w, swr += w * it->r, swp += w * it->sample->point;
    swc += w * it->sample->confidence;
    swn += w * it->sample->normal;
    used.emplace_back(w, &*it);
  }
  f.count = used.size();
  if (used.size() < 3) return f;
  const double rbar = swr / sw;
  const Eigen::Vector3d pbar = swp / sw;
  double srr = 0;
  Eigen::Vector3d srp = Eigen::Vector3d::Zero();
  for (const auto& [w, o] : used) {
    srr += w * (o->r - rbar) * (o->r - rbar);
    srp += w * (o->r - rbar) * (o->sample->point - pbar);
  }
  if (!(srr > 1e-12)) return f;
  const Eigen::Vector3d b = srp / srr;
  f.position = pbar + b * (r0 - rbar);
  f.tangent = b.normalized();
  f.normal = swn / sw;
  f.confidence = swc / sw;
  double ss = 0;
  for (const auto& [w, o] : used) {
    const Eigen::Vector3d d = o->sample->point - (pbar + b * (o->r - rbar));
    ss += w * (d - d.dot(f.tangent) * f.tangent).squaredNorm();
  }
  f.rms = std::sqrt(ss / sw);
  return f;
}

}  // namespace

Result<TaughtPath> teach_path(std::span<const EdgeSample> samples, const TeachOptions& o) {
  if (Status s = o.validate(); !s) return s.error();
  std::vector<Ordered> ordered;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const EdgeSample& e : samples) {
    if (!(e.confidence >= o.min_confidence) || !finite(e.point) || !finite(e.normal)) continue;
    ordered.push_back({0, &e, false});
    mean += e.point;
  }
  if (ordered.size() < 3)
    return make_error(ErrorCode::unavailable,
                      fmt::format("{} of {} edge points have a confidence of at least {}: too few "
                                  "to teach a path (is the seam in view?)",
                                  ordered.size(), samples.size(), o.min_confidence));
  mean /= static_cast<double>(ordered.size());
  // The main direction, oriented from the first sample (in scan order) to the last.
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Ordered& s : ordered) {
    const Eigen::Vector3d d = s.sample->point - mean;
    scatter += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  Eigen::Vector3d direction = eigen.eigenvectors().col(2);
  if (direction.dot(ordered.back().sample->point - ordered.front().sample->point) < 0)
    direction = -direction;
  for (Ordered& s : ordered) s.r = (s.sample->point - mean).dot(direction);
  std::sort(ordered.begin(), ordered.end(),
            [](const Ordered& a, const Ordered& b) { return a.r < b.r; });
  const double r0 = ordered.front().r, r1 = ordered.back().r;
  const auto stations = static_cast<std::size_t>(std::floor((r1 - r0) / o.step_mm)) + 1;
  if (stations < 3)
    return make_error(ErrorCode::unavailable,
                      fmt::format("the edge points span {:.2f} mm: too short for a path with "
                                  "{} mm steps",
                                  r1 - r0, o.step_mm));
  // The density a full window would hold, for the coverage term.
  const double density = static_cast<double>(ordered.size()) / std::max(r1 - r0, o.step_mm);
  const double h = o.smoothing_mm / 2;
  Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();
  for (const Ordered& s : ordered) mean_normal += s.sample->normal;

  auto fit_all = [&]() {
    std::vector<LocalFit> fits(stations);
    for (std::size_t k = 0; k < stations; ++k) {
      const double r = r0 + static_cast<double>(k) * o.step_mm;
      // Widen a window that holds too few samples (a short gap), up to the longest gap allowed.
      double width = h;
      do {
        fits[k] = fit_at(ordered, r, width);
        width *= 1.5;
      } while (fits[k].count < 3 && width <= std::max(h, o.max_gap_mm));
    }
    return fits;
  };
  std::vector<LocalFit> fits = fit_all();
  // Outliers: samples far from the first fit are left out of the second.
  std::size_t outliers = 0;
  for (Ordered& s : ordered) {
    const auto k = std::min<std::size_t>(
        stations - 1, static_cast<std::size_t>(std::lround((s.r - r0) / o.step_mm)));
    const LocalFit& f = fits[k];
    if (f.count < 3) continue;
    const Eigen::Vector3d d = s.sample->point - f.position;
    const Eigen::Vector3d across = d - d.dot(f.tangent) * f.tangent;
    if (across.norm() > o.outlier_mm) s.outlier = true, ++outliers;
  }
  if (outliers > 0) fits = fit_all();

  std::vector<PathPoint> points;
  TaughtPath taught;
  taught.samples = samples.size();
  taught.used = ordered.size() - outliers;
  for (std::size_t k = 0; k < stations; ++k) {
    const LocalFit& f = fits[k];
    if (f.count < 3) continue;  // a gap: the neighbours span it, see the confidence below
    PathPoint p;
    p.position = f.position;
    p.tangent = f.tangent;
    Eigen::Vector3d n = f.normal.norm() > 1e-9 ? f.normal : mean_normal;
    if (n.norm() < 1e-9) n = Eigen::Vector3d::UnitZ();  // no normals measured: the base's up
    p.normal = square_to(n, p.tangent);
    const double coverage =
        std::min(1.0, static_cast<double>(f.count) / std::max(1.0, density * o.smoothing_mm * 0.5));
    const double scatter = 1 / (1 + std::pow(f.rms / o.outlier_mm, 2));
    p.confidence = f.confidence * coverage * scatter;
    if (f.nearest > o.max_gap_mm / 2) p.confidence = 0;
    if (!points.empty()) {
      // Taught points further apart than the gap allowed: the stretch between them was not seen.
      const double gap = (p.position - points.back().position).norm();
      if (gap > o.max_gap_mm) p.confidence = points.back().confidence = 0;
      p.s_mm = points.back().s_mm + gap;
      if (!(gap > 0)) continue;
    }
    points.push_back(p);
  }
  auto path = SeamPath::make(std::move(points));
  if (!path) return path.error();
  taught.path = std::move(*path);
  double ss = 0;
  std::size_t n = 0, hint = 0;
  for (const Ordered& s : ordered) {
    if (s.outlier) continue;
    const PathProjection q = taught.path.project(s.sample->point, hint);
    ss += q.lateral_mm * q.lateral_mm + q.vertical_mm * q.vertical_mm;
    ++n;
  }
  taught.residual_rms_mm = n ? std::sqrt(ss / static_cast<double>(n)) : 0;
  for (const PathPoint& p : taught.path.points())
    if (p.confidence < o.min_confidence) ++taught.weak_points;
  return taught;
}

Pose torch_pose(const SeamPath& path, double s_mm, double work_angle_deg, double travel_angle_deg) {
  Pose f = path.frame_at(s_mm);
  f.linear() =
      f.linear() * (Eigen::AngleAxisd(work_angle_deg * kRadians, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(travel_angle_deg * kRadians, Eigen::Vector3d::UnitY()))
                       .toRotationMatrix();
  return f;
}

// ---- Files ----

namespace {

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

}  // namespace

Status write_path_json(const std::filesystem::path& file, const TaughtPath& taught,
                       double work_angle_deg, double travel_angle_deg) {
  json points = json::array();
  for (const PathPoint& p : taught.path.points()) {
    const YaskawaPose t =
        to_yaskawa(torch_pose(taught.path, p.s_mm, work_angle_deg, travel_angle_deg));
    points.push_back({{"s_mm", p.s_mm},
                      {"position_mm", vec(p.position)},
                      {"tangent", vec(p.tangent)},
                      {"normal", vec(p.normal)},
                      {"confidence", p.confidence},
                      {"torch", {t.x_mm, t.y_mm, t.z_mm, t.rx_deg, t.ry_deg, t.rz_deg}}});
  }
  const json doc = {{"format", "seamtrack-path"},
                    {"version", 1},
                    {"frame", "robot base"},
                    {"torch_convention", "X Y Z mm, Rx Ry Rz deg, R = Rz*Ry*Rx"},
                    {"work_angle_deg", work_angle_deg},
                    {"travel_angle_deg", travel_angle_deg},
                    {"length_mm", taught.path.length_mm()},
                    {"samples", taught.samples},
                    {"used", taught.used},
                    {"residual_rms_mm", taught.residual_rms_mm},
                    {"weak_points", taught.weak_points},
                    {"points", points}};
  return write_file_atomically(file, doc.dump(1) + "\n");
}

Status write_path_csv(const std::filesystem::path& file, const TaughtPath& taught,
                      double work_angle_deg, double travel_angle_deg) {
  std::string csv = "s_mm,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg,confidence\n";
  for (const PathPoint& p : taught.path.points()) {
    const YaskawaPose t =
        to_yaskawa(torch_pose(taught.path, p.s_mm, work_angle_deg, travel_angle_deg));
    csv += fmt::format("{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.3f}\n", p.s_mm, t.x_mm,
                       t.y_mm, t.z_mm, t.rx_deg, t.ry_deg, t.rz_deg, p.confidence);
  }
  return write_file_atomically(file, csv);
}

Result<SeamPath> read_path_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return make_error(ErrorCode::not_found, "cannot open the path file", file.string());
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    return make_error(ErrorCode::invalid_argument, std::string("not JSON: ") + e.what(),
                      file.string());
  }
  if (doc.value("format", "") != "seamtrack-path")
    return make_error(ErrorCode::invalid_argument,
                      "not a seamtrack path (`format` is not "
                      "\"seamtrack-path\")",
                      file.string());
  if (doc.value("version", 0) != 1)
    return make_error(ErrorCode::incompatible,
                      fmt::format("path file version {}: this seamtrack reads version 1",
                                  doc.value("version", 0)),
                      file.string());
  std::vector<PathPoint> points;
  try {
    for (const json& j : doc.at("points")) {
      auto v = [&](const char* key) {
        const auto a = j.at(key).get<std::vector<double>>();
        if (a.size() != 3) throw std::runtime_error(std::string(key) + " needs 3 numbers");
        return Eigen::Vector3d(a[0], a[1], a[2]);
      };
      points.push_back({j.at("s_mm").get<double>(), v("position_mm"), v("tangent"), v("normal"),
                        j.at("confidence").get<double>()});
    }
  } catch (const std::exception& e) {
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("point {}: {}", points.size(), e.what()), file.string());
  }
  auto path = SeamPath::make(std::move(points));
  if (!path) return path.error().with_source(file.string());
  return path;
}

}  // namespace seamtrack::tracking
