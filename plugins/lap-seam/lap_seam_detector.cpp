#include "lap_seam_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <fmt/format.h>

namespace seamtrack::lap_seam {

namespace pf = profile_features;

namespace {

struct Candidate {
  pf::Step step;
  const pf::Segment* upper = nullptr;
  const pf::Segment* lower = nullptr;
  bool upper_first = true;  // the upper sheet comes first in profile order
  double support = 0;       // the shorter surface's length: how well the step is seen
};

// The part of column `end` (a surface's last point on one side) that the surface covers: its
// stripe's brightness against the median of the surface's own next 11 points inward. Not capped
// at 1: speckle scatters a full column's brightness both ways, and the mean over profiles stays
// unbiased only if both ways count.
double covered_part(std::span<const float> intensity, const pf::Segment& s, std::size_t end) {
  const std::size_t n = std::min<std::size_t>(s.count() - 1, 11);
  if (n < 3) return 1.0;
  const std::size_t from = end == s.last ? end - n : end + 1;
  std::array<float, 11> inner{};
  std::copy_n(intensity.begin() + long(from), n, inner.begin());
  std::nth_element(inner.begin(), inner.begin() + long(n / 2), inner.begin() + long(n));
  const double reference = inner[n / 2];
  return reference > 0 ? std::clamp(intensity[end] / reference, 0.0, 1.5) : 1.0;
}

// How much farther from the upper sheet, in columns of the lower sheet, its dark part ends than
// the edge's own column place. The lower sheet is dark up to the farthest of: the face's foot
// (square below the edge), where the camera's view past the edge meets it (the edge runs along
// X_S, so the camera counts by its projection on the plane), and the laser's shadow of the edge.
// 0 where a column cannot be computed.
double dark_parallax(const Optics& optics, const pf::Line& lower, const Point& edge,
                     const Point& toward) {
  const Point foot = lower.project(edge);
  std::array<Point, 3> ends = {foot, foot, foot};
  const std::array<Point, 2> from = {optics.camera, optics.laser};
  for (std::size_t k = 0; k < 2; ++k) {
    const pf::Line ray{edge, (edge - from[k]).normalized()};
    if (auto at = pf::intersect(ray, lower, 1.0)) ends[k + 1] = *at;
  }
  Point dark = ends[0];
  for (const Point& p : ends)
    if (p.dot(toward) > dark.dot(toward)) dark = p;
  const auto u_edge = optics.column(edge), u_dark = optics.column(dark),
             u_next = optics.column(dark + 0.05 * toward);
  if (!u_edge || !u_dark || !u_next || *u_next == *u_dark) return 0.0;
  const double sign = *u_next > *u_dark ? 1.0 : -1.0;  // columns counted away from the upper sheet
  return sign * (*u_dark - *u_edge);
}

}  // namespace

Result detect_lap_edge(std::span<const Point> raw, const Options& o,
                       std::span<const float> raw_intensity, const Optics* optics) {
  Result result;
  if (raw.size() < 2 * o.segments.min_points) {
    result.message = fmt::format("{} points: too few for two surfaces", raw.size());
    return result;
  }
  // Spatter out, then straight segments; the sheets' surfaces are the long ones.
  const bool has_intensity = raw_intensity.size() == raw.size();
  std::vector<Point> points;
  std::vector<float> intensity;
  points.reserve(raw.size());
  for (std::size_t k : pf::remove_spikes(raw, o.segments.max_step_mm, o.max_spike_points)) {
    points.push_back(raw[k]);
    if (has_intensity) intensity.push_back(raw_intensity[k]);
  }
  const std::vector<pf::Segment> segments = pf::segment_lines(points, o.segments);
  std::vector<pf::Segment> surfaces;
  for (const pf::Segment& s : segments)
    if (s.length() >= o.min_surface_mm) surfaces.push_back(s);
  if (surfaces.size() < 2) {
    result.message =
        fmt::format("{} straight surface{} longer than {} mm: no lap joint in view",
                    surfaces.size(), surfaces.size() == 1 ? "" : "s", o.min_surface_mm);
    return result;
  }
  std::vector<Candidate> candidates;
  for (const pf::Step& step :
       pf::find_steps(surfaces, o.min_step_mm, o.max_angle_deg, o.max_span_mm)) {
    if (std::abs(step.height_mm) > o.max_step_mm) continue;
    Candidate c;
    c.step = step;
    // The upper sheet is the nearer one: the smaller depth.
    c.upper_first = step.height_mm > 0;
    c.upper = &surfaces[c.upper_first ? step.before : step.after];
    c.lower = &surfaces[c.upper_first ? step.after : step.before];
    c.support = std::min(c.upper->length(), c.lower->length());
    candidates.push_back(c);
  }
  if (candidates.empty()) {
    result.message = fmt::format(
        "no step of {}–{} mm between {} surfaces within {}° of each other: no lap joint in view",
        o.min_step_mm, o.max_step_mm, surfaces.size(), o.max_angle_deg);
    return result;
  }
  const auto best = std::max_element(
      candidates.begin(), candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.support < b.support; });
  const Candidate& c = *best;
  const pf::Segment& upper = *c.upper;
  const pf::Segment& lower = *c.lower;

  // The edge. Where the edge's face is seen (three or more points between the surfaces, off both,
  // spanning at least 40 % of the step), it is where the upper surface meets the face. Otherwise
  // it is half a column past the upper surface's last point (below).
  const std::size_t inner_first = c.upper_first ? upper.last + 1 : lower.last + 1;
  const std::size_t inner_last = c.upper_first ? lower.first : upper.first;  // exclusive
  const double height = std::abs(c.step.height_mm);
  LapEdge e;
  const Point upper_end = c.upper_first ? upper.end : upper.start;
  std::vector<Point> face;
  for (std::size_t k = inner_first; k < inner_last; ++k)
    if (upper.line.distance(points[k]) > o.segments.tolerance_mm &&
        lower.line.distance(points[k]) > o.segments.tolerance_mm &&
        std::abs(points[k].x() - upper_end.x()) <= 2 * height)
      face.push_back(points[k]);
  bool placed = false;
  if (face.size() >= 3) {
    double z_min = face.front().y(), z_max = z_min;
    for (const Point& p : face) z_min = std::min(z_min, p.y()), z_max = std::max(z_max, p.y());
    auto face_fit = pf::fit_line(face);
    if (face_fit && z_max - z_min >= 0.4 * height) {
      if (auto at = pf::intersect(upper.line, face_fit->line, 30.0);
          at && (*at - upper_end).norm() <= 1.0) {
        e.edge = *at;
        e.from_face = true;
        placed = true;
      }
    }
  }
  if (!placed) {
    // Each point is a column, half a point spacing either side of it. The upper surface covers
    // its last column from the inner side up to the edge, and the camera integrates over the
    // column: the column's brightness against the surface's own just before it is the part
    // covered. Where the lower sheet's last point is in the very next column, it lights that
    // column only up to where the upper sheet's edge hides or shadows it, which is the edge but
    // for the parallax between the two depths: the part of it left dark is the part of the edge's
    // column on the upper sheet's side. Without intensities both columns count as full, which is
    // the middle of where the edge can be.
    const std::size_t n = std::min<std::size_t>(upper.count(), 12);
    const std::size_t from = c.upper_first ? upper.last + 1 - n : upper.first;
    const double spacing = pf::median_spacing(std::span<const Point>(points).subspan(from, n));
    const Point toward = c.upper_first ? upper.line.direction : Point(-upper.line.direction);
    double offset = 0.5;  // from the upper surface's last point, in point spacings
    if (has_intensity) {
      const std::size_t upper_last = c.upper_first ? upper.last : upper.first;
      const std::size_t lower_first = c.upper_first ? lower.first : lower.last;
      const double upper_part = covered_part(intensity, upper, upper_last);
      offset = upper_part - 0.5;
      const bool next_column =
          (c.upper_first ? lower_first == upper_last + 1 : upper_last == lower_first + 1) &&
          std::abs(points[lower_first].x() - points[upper_last].x()) < 1.5 * spacing;
      double lower_part = 1.0;
      if (next_column) lower_part = covered_part(intensity, lower, lower_first);
      offset += 1.0 - lower_part;
      // With the parallax δ (columns the lower sheet's dark part reaches past the edge's own
      // column place): while the edge is in the upper sheet's last column, the next column's dark
      // part is at most δ and says nothing the coverage does not; once the edge is in the next
      // column, its dark part is the part on the upper sheet's side plus δ. So the dark part
      // counts only beyond δ. The estimate is monotone in the dark part, so a median over
      // profiles (the tracker's) is unbiased; a mean is pulled toward the upper sheet where the
      // noise straddles 0..δ (noise below 0 still counts, so with δ = 0 it is the estimate
      // without the optics). δ is computed at the edge placed without it, then at the new place.
      if (optics && optics->column && next_column) {
        const double dark = 1.0 - lower_part;
        for (int pass = 0; pass < 2; ++pass) {
          const Point at = upper_end + offset * spacing * toward;
          const double parallax = std::max(0.0, dark_parallax(*optics, lower.line, at, toward));
          offset = upper_part - 0.5 + dark - std::clamp(dark, 0.0, parallax);
        }
      }
      e.edge_coverage = upper_part;
    }
    e.edge = upper_end + offset * spacing * toward;
  }
  e.step_height_mm = lower.line.distance(e.edge);
  e.gap_mm = std::max(0.0, e.step_height_mm - o.thickness_mm);
  e.inclination_deg = upper.line.angle_deg();
  e.upper_on_negative_y = c.upper_first;
  e.candidates = candidates.size();

  // Confidence: how much of each sheet is seen, how straight they are, how much is missing at the
  // edge, whether the step fits the sheet, and whether it is the only candidate.
  std::vector<std::string> doubts;
  double confidence = std::min(1.0, upper.length() / (2 * o.min_surface_mm)) *
                      std::min(1.0, lower.length() / (2 * o.min_surface_mm));
  // The tolerance is about three times the noise: noise up to a third of it is expected.
  const double rms = std::max(upper.rms, lower.rms), tol = o.segments.tolerance_mm;
  confidence *= std::clamp(1.0 - (rms - tol / 3) / (2 * tol / 3), 0.2, 1.0);
  const double span =
      c.upper_first ? lower.start.x() - upper.end.x() : upper.start.x() - lower.end.x();
  if (span > 0.5 * o.max_span_mm) {
    confidence *= 0.7;
    doubts.push_back(fmt::format("{:.1f} mm missing at the edge", span));
  }
  if (o.thickness_mm > 0 && e.step_height_mm < 0.8 * o.thickness_mm) {
    confidence *= 0.3;
    doubts.push_back(fmt::format("step {:.2f} mm, thinner than the {} mm sheet", e.step_height_mm,
                                 o.thickness_mm));
  }
  if (c.step.angle_deg > 5.0) {
    confidence *= 0.7;
    doubts.push_back(fmt::format("sheets {:.1f}° apart", c.step.angle_deg));
  }
  // Another step seen about as well (not a sliver of the table at the view's end): ambiguous.
  std::size_t rivals = 0;
  for (const Candidate& other : candidates)
    if (&other != &c && other.support >= 0.5 * c.support) ++rivals;
  if (rivals > 0) {
    confidence *= 0.3;
    doubts.push_back(fmt::format("{} candidate edges", rivals + 1));
  }
  e.confidence = std::clamp(confidence, 0.0, 1.0);
  result.message =
      doubts.empty() ? "lap edge" : fmt::format("lap edge; {}", fmt::join(doubts, "; "));
  result.edge = e;
  return result;
}

}  // namespace seamtrack::lap_seam
