#include "v_groove_detector.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace seamtrack::v_groove {

namespace pf = profile_features;

namespace {

// A flank's angle from its top surface's normal: 90° minus the angle between the two lines.
double bevel_deg(const pf::Segment& top, const pf::Segment& flank) {
  return 90.0 - pf::angle_between_deg(top.line, flank.line);
}

// The top corner: where the top surface's line meets the flank's, if that is near the surface's
// end (a rounded or chipped corner leaves the lines' crossing in the air); else the surface's end.
Point top_corner(const pf::Segment& top, const Point& top_end, const pf::Segment& flank,
                 double max_distance_mm) {
  if (auto at = pf::intersect(top.line, flank.line, 5.0);
      at && (*at - top_end).norm() <= max_distance_mm)
    return *at;
  return top_end;
}

// The height of `line` above the chord's point `c`, along the chord's normal n (deeper positive),
// where the line crosses the chord's perpendicular through c.
double depth_at(const pf::Line& line, const Point& c, const Point& d, const Point& n) {
  const double along = d.dot(line.direction);
  if (std::abs(along) < 1e-9) return 0;
  const double t = d.dot(c - line.point) / along;
  return n.dot(line.point + t * line.direction - c);
}

}  // namespace

Result detect_groove(std::span<const Point> raw, const Options& o) {
  Result result;
  if (raw.size() < 3 * o.segments.min_points) {
    result.message = fmt::format("{} points: too few for a groove", raw.size());
    return result;
  }
  std::vector<Point> points;
  points.reserve(raw.size());
  for (std::size_t k : pf::remove_spikes(raw, o.segments.max_step_mm, o.max_spike_points))
    points.push_back(raw[k]);
  const std::vector<pf::Segment> segments = pf::segment_lines(points, o.segments);

  // The top surfaces: the first and the last long segment in profile order.
  std::size_t first = segments.size(), last = segments.size();
  for (std::size_t k = 0; k < segments.size(); ++k)
    if (segments[k].length() >= o.min_surface_mm) {
      if (first == segments.size()) first = k;
      last = k;
    }
  if (first == segments.size() || first == last) {
    result.message = fmt::format("{} straight surface{} longer than {} mm: no groove in view",
                                 first == segments.size() ? 0 : 1,
                                 first == segments.size() ? "s" : "", o.min_surface_mm);
    return result;
  }
  const pf::Segment& top_a = segments[first];
  const pf::Segment& top_b = segments[last];
  const double top_angle = pf::angle_between_deg(top_a.line, top_b.line);
  if (top_angle > o.max_top_angle_deg) {
    result.message = fmt::format("the top surfaces are {:.1f}° apart (at most {}°): no groove",
                                 top_angle, o.max_top_angle_deg);
    return result;
  }
  if (last - first < 2) {
    result.message = "nothing between the top surfaces: no groove";
    return result;
  }
  if (first + 1 == last - 1) {
    result.message = "one flank between the top surfaces: no V-groove";
    return result;
  }
  // The flanks: the segments next to the top surfaces, going down from them.
  const pf::Segment& flank_a = segments[first + 1];
  const pf::Segment& flank_b = segments[last - 1];
  const double bevel_a = bevel_deg(top_a, flank_a), bevel_b = bevel_deg(top_b, flank_b);
  const bool down_a = top_a.line.signed_distance(flank_a.end) >
                      top_a.line.signed_distance(flank_a.start) + o.min_depth_mm / 2;
  const bool down_b = top_b.line.signed_distance(flank_b.start) >
                      top_b.line.signed_distance(flank_b.end) + o.min_depth_mm / 2;
  for (auto [bevel, down, side] :
       {std::tuple{bevel_a, down_a, "first"}, std::tuple{bevel_b, down_b, "second"}}) {
    if (!down) {
      result.message = fmt::format("the {} flank does not go down from its surface", side);
      return result;
    }
    if (bevel < o.min_bevel_deg || bevel > o.max_bevel_deg) {
      result.message = fmt::format("the {} flank is {:.1f}° from the surface's normal ({}–{}°)",
                                   side, bevel, o.min_bevel_deg, o.max_bevel_deg);
      return result;
    }
  }

  // Corners, and the chord between the top corners with its normal pointing deeper (+z).
  const Point corner_a = top_corner(top_a, top_a.end, flank_a, o.max_corner_distance_mm);
  const Point corner_b = top_corner(top_b, top_b.start, flank_b, o.max_corner_distance_mm);
  // The bottom corners. Each flank's line is followed down past the segment's end by up to two
  // points that lie on it (the segmentation gives a corner's point to either side); the corner lies
  // between the last point on it and the next (the root face, the layer below): on the line, in
  // the middle of that column.
  const double tol = o.segments.tolerance_mm;
  auto bottom_corner = [&](const pf::Segment& flank, std::size_t from, long step) {
    std::size_t last = from;
    long k = long(from) + step;
    for (int extra = 0; extra < 2 && k >= 0 && std::size_t(k) < points.size(); ++extra, k += step) {
      if (flank.line.distance(points[std::size_t(k)]) > tol / 2) break;
      last = std::size_t(k);
    }
    const Point end = flank.line.project(points[last]);
    if (k < 0 || std::size_t(k) >= points.size() || std::abs(flank.line.direction.x()) < 0.05)
      return end;
    const double y = 0.5 * (points[last].x() + points[std::size_t(k)].x());
    return Point(flank.line.point +
                 (y - flank.line.point.x()) / flank.line.direction.x() * flank.line.direction);
  };
  const Point bottom_a = bottom_corner(flank_a, flank_a.last, 1);
  const Point bottom_b = bottom_corner(flank_b, flank_b.first, -1);
  const double chord = (corner_b - corner_a).norm();
  if (chord < 1e-6) {
    result.message = "the top corners coincide: no groove";
    return result;
  }
  const Point d = (corner_b - corner_a) / chord;
  Point n(-d.y(), d.x());
  if (n.y() < 0) n = -n;

  // Depth and area: the profile from corner a to corner b, against the chord (chord
  // coordinates s along d, h along n). Missing data is bridged linearly.
  double area = 0, covered = 0;
  double s_prev = 0, h_prev = 0;
  std::vector<double> steps, depths;
  auto add = [&](const Point& p) {
    const double s = d.dot(p - corner_a), h = n.dot(p - corner_a);
    area += (s - s_prev) * (h + h_prev) / 2;
    steps.push_back(std::abs(s - s_prev));
    depths.push_back(h);
    s_prev = s, h_prev = h;
  };
  for (std::size_t k = top_a.last + 1; k < top_b.first; ++k) add(points[k]);
  add(corner_b);
  // The depth: the median of the five deepest points, so that one noisy point does not set it.
  const std::size_t deepest = std::min<std::size_t>(5, depths.size());
  std::partial_sort(depths.begin(), depths.begin() + long(deepest), depths.end(), std::greater<>());
  const double depth = depths[deepest / 2];
  if (depth < o.min_depth_mm) {
    result.message =
        fmt::format("{:.2f} mm deep (at least {} mm): no groove", depth, o.min_depth_mm);
    return result;
  }
  {
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
    const double typical = std::max(sorted[sorted.size() / 2], 1e-6);
    for (double step : steps) covered += step > 3 * typical ? 0.0 : step;
  }

  Groove g;
  // "Left" is the smaller y; profile order may run either way.
  const bool a_left = d.x() > 0;  // d.x() is y
  g.top_left = a_left ? corner_a : corner_b;
  g.top_right = a_left ? corner_b : corner_a;
  g.bottom_left = a_left ? bottom_a : bottom_b;
  g.bottom_right = a_left ? bottom_b : bottom_a;
  g.left_bevel_deg = a_left ? bevel_a : bevel_b;
  g.right_bevel_deg = a_left ? bevel_b : bevel_a;
  g.width_mm = chord;
  g.root_gap_mm = std::abs(d.dot(bottom_b - bottom_a));
  g.depth_mm = depth;
  g.area_mm2 = area;
  g.coverage = std::clamp(covered / chord, 0.0, 1.0);
  // The remaining profile in chord coordinates, left to right; points that double back (an
  // overhang the chord cannot see under) are left out.
  g.profile.reserve(top_b.first - top_a.last + 1);
  auto lateral = [&](const Point& p) {
    const double s = d.dot(p - corner_a) - chord / 2;
    return a_left ? s : -s;
  };
  std::vector<Point> across{Point(lateral(corner_a), 0.0)};
  for (std::size_t k = top_a.last + 1; k < top_b.first; ++k)
    across.emplace_back(lateral(points[k]), std::max(0.0, n.dot(points[k] - corner_a)));
  across.emplace_back(lateral(corner_b), 0.0);
  if (!a_left) std::reverse(across.begin(), across.end());
  for (const Point& q : across)
    if (g.profile.empty() || (q.x() > g.profile.back().x() && q.x() <= chord / 2 + 1e-9))
      g.profile.push_back(q);
  const Point centre = 0.5 * (corner_a + corner_b);
  const double depth_left = depth_at((a_left ? top_a : top_b).line, centre, d, n);
  const double depth_right = depth_at((a_left ? top_b : top_a).line, centre, d, n);
  g.mismatch_mm = depth_left - depth_right;

  // Confidence: how much of each top surface is seen, how straight, how much of the groove has
  // data, and whether the flanks have the joint's bevel.
  std::vector<std::string> doubts;
  double confidence = std::min(1.0, top_a.length() / (2 * o.min_surface_mm)) *
                      std::min(1.0, top_b.length() / (2 * o.min_surface_mm));
  const double rms = std::max(top_a.rms, top_b.rms);
  confidence *= std::clamp(1.0 - (rms - tol / 3) / (2 * tol / 3), 0.2, 1.0);
  confidence *= g.coverage;
  if (g.coverage < 0.9)
    doubts.push_back(fmt::format("{:.0f} % of the width seen", 100 * g.coverage));
  if (o.expected_bevel_deg > 0)
    for (auto [bevel, side] :
         {std::pair{g.left_bevel_deg, "left"}, std::pair{g.right_bevel_deg, "right"}})
      if (std::abs(bevel - o.expected_bevel_deg) > o.bevel_tolerance_deg) {
        confidence *= 0.5;
        doubts.push_back(fmt::format("{} flank at {:.1f}°, the joint's bevel is {}°", side, bevel,
                                     o.expected_bevel_deg));
      }
  if (top_angle > 3.0) {
    confidence *= 0.8;
    doubts.push_back(fmt::format("top surfaces {:.1f}° apart", top_angle));
  }
  g.confidence = std::clamp(confidence, 0.0, 1.0);
  result.message =
      doubts.empty() ? "v-groove" : fmt::format("v-groove; {}", fmt::join(doubts, "; "));
  result.groove = g;
  return result;
}

}  // namespace seamtrack::v_groove
