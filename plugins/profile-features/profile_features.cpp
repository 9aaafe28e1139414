#include "profile_features.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

namespace seamtrack::profile_features {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

Point normal_of(const Line& line) {
  return {-line.direction.y(), line.direction.x()};
}

// The two points' mean at each end of [first, last] (up to three points): a chord that one noisy
// end point does not tilt.
Point end_mean(std::span<const Point> points, std::size_t first, std::size_t last, bool at_start) {
  const std::size_t n = std::min<std::size_t>(3, last - first + 1);
  Point sum = Point::Zero();
  for (std::size_t k = 0; k < n; ++k) sum += points[at_start ? first + k : last - k];
  return sum / static_cast<double>(n);
}

double max_residual(std::span<const Point> points, const Line& line, std::size_t* at = nullptr) {
  double worst = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double d = line.distance(points[k]);
    if (d > worst) {
      worst = d;
      if (at) *at = k;
    }
  }
  return worst;
}

Segment make_segment(std::span<const Point> points, std::size_t first, std::size_t last,
                     const LineFit& fit) {
  Segment s;
  s.first = first;
  s.last = last;
  s.line = fit.line;
  s.rms = fit.rms;
  s.start = fit.line.project(points[first]);
  s.end = fit.line.project(points[last]);
  return s;
}

// Douglas–Peucker on [first, last]: split at the point farthest from the chord while it is
// farther than the tolerance; pieces too short to be segments are dropped.
void split(std::span<const Point> points, std::size_t first, std::size_t last,
           const SegmentOptions& o, std::vector<Segment>& out) {
  const std::size_t n = last - first + 1;
  if (n < o.min_points) return;
  const auto range = points.subspan(first, n);
  auto fit = fit_line(range);
  if (!fit) return;
  if (max_residual(range, fit->line) <= o.tolerance_mm) {
    out.push_back(make_segment(points, first, last, *fit));
    return;
  }
  const Point a = end_mean(points, first, last, true), b = end_mean(points, first, last, false);
  Line chord;
  if ((b - a).norm() < 1e-9) {
    chord = fit->line;
  } else {
    chord.point = a;
    chord.direction = (b - a).normalized();
  }
  std::size_t at = 0;
  max_residual(range, chord, &at);
  // The split point goes with the shorter side's neighbour; never an empty side.
  std::size_t k = first + std::clamp<std::size_t>(at, 1, n - 2);
  split(points, first, k, o, out);
  split(points, k + 1, last, o, out);
}

}  // namespace

double Line::signed_distance(const Point& p) const {
  return normal_of(*this).dot(p - point);
}
double Line::distance(const Point& p) const {
  return std::abs(signed_distance(p));
}
Point Line::project(const Point& p) const {
  return point + direction * along(p);
}
double Line::along(const Point& p) const {
  return direction.dot(p - point);
}
double Line::angle_deg() const {
  return std::atan2(direction.y(), direction.x()) * kDegrees;
}

std::optional<LineFit> fit_line(std::span<const Point> points) {
  if (points.size() < 2) return std::nullopt;
  Point mean = Point::Zero();
  for (const Point& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Point& p : points) scatter += (p - mean) * (p - mean).transpose();
  if (scatter.trace() < 1e-18) return std::nullopt;  // all points in one place
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  Point direction = eig.eigenvectors().col(1);  // the largest eigenvalue's
  if (direction.x() < 0) direction = -direction;
  LineFit fit;
  fit.line = {mean, direction.normalized()};
  fit.count = points.size();
  fit.rms = std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / static_cast<double>(points.size()));
  return fit;
}

std::optional<Point> intersect(const Line& a, const Line& b, double min_angle_deg) {
  if (angle_between_deg(a, b) < min_angle_deg) return std::nullopt;
  // a.point + s a.dir = b.point + t b.dir
  Eigen::Matrix2d m;
  m.col(0) = a.direction;
  m.col(1) = -b.direction;
  const Eigen::Vector2d st = m.partialPivLu().solve(b.point - a.point);
  return a.point + st(0) * a.direction;
}

double angle_between_deg(const Line& a, const Line& b) {
  const double c = std::clamp(std::abs(a.direction.dot(b.direction)), 0.0, 1.0);
  return std::acos(c) * kDegrees;
}

std::vector<Segment> segment_lines(std::span<const Point> points, const SegmentOptions& o) {
  std::vector<Segment> pieces;
  std::size_t run = 0;
  for (std::size_t k = 1; k <= points.size(); ++k) {
    // (x, y) of a Point are (y, z) of the profile.
    const bool ends = k == points.size() ||
                      std::abs(points[k].x() - points[k - 1].x()) > o.max_gap_mm ||
                      std::abs(points[k].y() - points[k - 1].y()) > o.max_step_mm;
    if (!ends) continue;
    if (k - run >= o.min_points) split(points, run, k - 1, o, pieces);
    run = k;
  }
  // Neighbouring pieces of one line become one segment again: noise splits a line where one point
  // lies beyond the tolerance, and a short piece between two others may have been dropped. Two
  // pieces are one line when the line through both fits at noise level (rms within half the
  // tolerance) and every piece's ends lie on it (within the tolerance). A merged segment is tried
  // against its predecessor again.
  std::vector<Segment> merged;
  std::vector<Point> both;
  auto one_line = [&](const Segment& a, const Segment& b) -> std::optional<Segment> {
    if (b.first - a.last > o.min_points + 1) return std::nullopt;
    both.assign(points.begin() + static_cast<std::ptrdiff_t>(a.first),
                points.begin() + static_cast<std::ptrdiff_t>(a.last + 1));
    both.insert(both.end(), points.begin() + static_cast<std::ptrdiff_t>(b.first),
                points.begin() + static_cast<std::ptrdiff_t>(b.last + 1));
    auto fit = fit_line(both);
    if (!fit || fit->rms > 0.5 * o.tolerance_mm) return std::nullopt;
    for (const Point& end : {a.start, a.end, b.start, b.end})
      if (fit->line.distance(end) > o.tolerance_mm) return std::nullopt;
    Segment joined = make_segment(points, a.first, b.last, *fit);
    joined.rms = fit->rms;  // of the two pieces' points, not of what lies between
    return joined;
  };
  for (const Segment& piece : pieces) {
    merged.push_back(piece);
    while (merged.size() >= 2) {
      auto joined = one_line(merged[merged.size() - 2], merged.back());
      if (!joined) break;
      merged.pop_back();
      merged.back() = *joined;
    }
  }
  return merged;
}

std::vector<Step> find_steps(std::span<const Segment> segments, double min_height_mm,
                             double max_angle_deg, double max_span_mm) {
  std::vector<Step> steps;
  for (std::size_t k = 0; k + 1 < segments.size(); ++k) {
    const Segment& a = segments[k];
    const Segment& b = segments[k + 1];
    const double angle = angle_between_deg(a.line, b.line);
    if (angle > max_angle_deg) continue;
    if (std::abs(b.start.x() - a.end.x()) > max_span_mm) continue;
    // The depth of each surface at the middle of the step, along the sensor's axis.
    const double y = 0.5 * (a.end.x() + b.start.x());
    auto depth_at = [y](const Line& line) {
      if (std::abs(line.direction.x()) < 1e-6) return line.point.y();
      return line.point.y() + (y - line.point.x()) * line.direction.y() / line.direction.x();
    };
    const double height = depth_at(b.line) - depth_at(a.line);
    if (std::abs(height) < min_height_mm) continue;
    steps.push_back({k, k + 1, height, angle});
  }
  return steps;
}

std::vector<Corner> find_corners(std::span<const Segment> segments, double min_angle_deg,
                                 double max_distance_mm) {
  std::vector<Corner> corners;
  for (std::size_t k = 0; k + 1 < segments.size(); ++k) {
    const Segment& a = segments[k];
    const Segment& b = segments[k + 1];
    const double angle = angle_between_deg(a.line, b.line);
    if (angle < min_angle_deg) continue;
    auto at = intersect(a.line, b.line, min_angle_deg);
    if (!at) continue;
    if ((*at - a.end).norm() > max_distance_mm || (*at - b.start).norm() > max_distance_mm)
      continue;
    corners.push_back({k, k + 1, *at, angle});
  }
  return corners;
}

std::vector<std::size_t> remove_spikes(std::span<const Point> points, double max_step_mm,
                                       std::size_t max_points) {
  std::vector<std::size_t> kept;
  kept.reserve(points.size());
  std::size_t k = 0;
  while (k < points.size()) {
    if (!kept.empty() && std::abs(points[k].y() - points[kept.back()].y()) > max_step_mm) {
      const Point& from = points[kept.back()];
      std::size_t back = k + 1;
      while (back < points.size() && back - k < max_points + 1 &&
             std::abs(points[back].y() - from.y()) > max_step_mm)
        ++back;
      if (back < points.size() && back - k <= max_points &&
          std::abs(points[back].y() - from.y()) <= max_step_mm) {
        k = back;  // points [k, back) left the profile and it came back: spatter
        continue;
      }
    }
    kept.push_back(k++);
  }
  return kept;
}

double median_spacing(std::span<const Point> points) {
  if (points.size() < 2) return 0;
  std::vector<double> d;
  d.reserve(points.size() - 1);
  for (std::size_t k = 1; k < points.size(); ++k) d.push_back((points[k] - points[k - 1]).norm());
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace seamtrack::profile_features
