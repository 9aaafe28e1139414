// The profile-feature core: what the seam detectors (lap-seam, and v-groove after it) build on.
// A profile here is a polyline of (y, z) points in the sensor frame (mm: y along the laser line,
// z the depth away from the head), in the order the camera columns gave them. The core finds
// straight segments in it, and between segments the steps (parallel surfaces at two depths) and
// corners (surfaces meeting at an angle). Pure functions, no allocation beyond their results, no
// state: safe from any thread. The rules are in README.md.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace seamtrack::profile_features {

using Point = Eigen::Vector2d;  // (y, z) in mm

// A straight line through `point` along the unit `direction` (whose y component is >= 0, so a
// line's direction runs the way the profile does).
struct Line {
  Point point = Point::Zero();
  Point direction = Point::UnitX();

  // Positive on the side of larger z for a line along +y (the normal is the direction turned +90°).
  [[nodiscard]] double signed_distance(const Point& p) const;
  [[nodiscard]] double distance(const Point& p) const;
  [[nodiscard]] Point project(const Point& p) const;
  // The position of p's projection along the direction, from `point`.
  [[nodiscard]] double along(const Point& p) const;
  // The slope angle in degrees, atan2(dz, dy): 0 for a surface square to the sensor's axis.
  [[nodiscard]] double angle_deg() const;
};

// Total least squares: the line minimising the perpendicular distances. Needs two distinct points.
struct LineFit {
  Line line;
  double rms = 0;  // of the perpendicular residuals
  std::size_t count = 0;
};
std::optional<LineFit> fit_line(std::span<const Point> points);

// The crossing of two lines; none when they are parallel within `min_angle_deg`.
std::optional<Point> intersect(const Line& a, const Line& b, double min_angle_deg = 1.0);

// The angle between two lines' directions, 0..90 degrees.
double angle_between_deg(const Line& a, const Line& b);

struct SegmentOptions {
  double tolerance_mm = 0.12;  // largest perpendicular distance of a point from its segment
  std::size_t min_points = 8;  // shorter runs are not segments (spatter, a speck of reflection)
  double max_step_mm = 0.35;   // a jump between neighbours larger than this ends a run
  double max_gap_mm = 1.5;     // so does missing data wider than this along y
};

// A straight run of the profile: points [first, last] (indices into the input), with its line.
struct Segment {
  std::size_t first = 0;
  std::size_t last = 0;
  Line line;
  double rms = 0;
  Point start = Point::Zero();  // the first and last points projected onto the line
  Point end = Point::Zero();
  [[nodiscard]] std::size_t count() const { return last - first + 1; }
  [[nodiscard]] double length() const { return (end - start).norm(); }
};

// Splits the profile into runs (at jumps and gaps), then each run into straight segments by
// recursive splitting at the point farthest from the run's fitted line, then merges neighbours
// that are one line within the tolerance. Points outside every segment are left out (spatter,
// missing data, curved bits). Segments come in profile order.
std::vector<Segment> segment_lines(std::span<const Point> points, const SegmentOptions& options);

// Two neighbouring, near-parallel segments at different depths: a sheet edge, a mismatch.
struct Step {
  std::size_t before = 0;  // segment indices, in profile order
  std::size_t after = 0;
  double height_mm = 0;  // signed: depth of `after` minus depth of `before`, at the step
  double angle_deg = 0;  // between the two surfaces
};
// Steps of at least `min_height_mm` between segments whose lines are within `max_angle_deg` and
// whose facing ends are at most `max_span_mm` apart along y (what lies between may be missing
// data, a shadow or the step's own face).
std::vector<Step> find_steps(std::span<const Segment> segments, double min_height_mm,
                             double max_angle_deg, double max_span_mm);

// Two neighbouring segments meeting at an angle: a groove's flank on its surface, a root.
struct Corner {
  std::size_t before = 0;
  std::size_t after = 0;
  Point point = Point::Zero();  // where the two lines cross
  double angle_deg = 0;         // between the two lines
};
std::vector<Corner> find_corners(std::span<const Segment> segments, double min_angle_deg,
                                 double max_distance_mm);

// Isolated outliers (spatter, a speck of reflection): runs of at most `max_points` points that
// leave the profile's depth by more than `max_step_mm` and after which it comes back. Returns the
// indices of the points kept, in order. A real step never comes back, so it stays.
std::vector<std::size_t> remove_spikes(std::span<const Point> points, double max_step_mm,
                                       std::size_t max_points);

// Typical spacing of neighbouring points (the median), 0 with fewer than two points.
double median_spacing(std::span<const Point> points);

}  // namespace seamtrack::profile_features
