// Weld paths in the robot base frame. A SeamPath is a polyline of seam points with a frame at
// each one: X along the seam (the travel), Z the approach direction into the material (minus the
// sheets' normal), Y = Z × X across it. It gives the travelled distance s of any point near it
// and the deviation of that point from the path: lateral along Y, vertical along the normal. The
// tracker indexes its look-ahead buffer by s; path teaching turns a pre-scan's edge points into
// one.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"

namespace seamtrack::tracking {

struct PathPoint {
  double s_mm = 0;  // travelled distance from the first point
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();  // unit, along the travel
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit, the sheets' normal (towards the
                                                       // torch), square to the tangent
  double confidence = 1;                               // 0 .. 1
};

// Where a point lies relative to a path: its travelled distance and its deviation.
struct PathProjection {
  double s_mm = 0;
  double lateral_mm = 0;   // along the path frame's Y (tangent × normal)
  double vertical_mm = 0;  // along the sheets' normal (up, towards the torch)
  bool inside = true;      // false: s is before the first or after the last point
};

class SeamPath {
 public:
  SeamPath() = default;
  // At least two points, s strictly increasing, unit tangents and normals. Use make().
  static Result<SeamPath> make(std::vector<PathPoint> points);
  // A straight seam from `from` to `to` with the sheets' normal `normal` (made square to it).
  static Result<SeamPath> straight(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                   const Eigen::Vector3d& normal);

  [[nodiscard]] const std::vector<PathPoint>& points() const { return points_; }
  [[nodiscard]] double length_mm() const { return points_.empty() ? 0 : points_.back().s_mm; }

  // The interpolated point at s (clamped to the path; tangent and normal re-orthonormalised).
  [[nodiscard]] PathPoint at(double s_mm) const;
  // The frame at s: X tangent, Y = Z × X = tangent × normal, Z −normal (the approach into the
  // material).
  [[nodiscard]] Pose frame_at(double s_mm) const;
  // The nearest point of the path to p, searched from segment `hint` outwards (a tracker's points
  // arrive in order, so this is O(1) per call); hint is updated.
  PathProjection project(const Eigen::Vector3d& p, std::size_t& hint) const;
  [[nodiscard]] PathProjection project(const Eigen::Vector3d& p) const;
  // A base-frame offset for a deviation (lateral, vertical) at s.
  [[nodiscard]] Eigen::Vector3d offset_at(double s_mm, double lateral_mm, double vertical_mm) const;

 private:
  explicit SeamPath(std::vector<PathPoint> points) : points_(std::move(points)) {}
  [[nodiscard]] PathProjection project_on_segment(const Eigen::Vector3d& p, std::size_t i,
                                                  double& distance) const;
  std::vector<PathPoint> points_;
};

// ---- Teaching: a pre-scan's edge points to a smoothed path ----

struct EdgeSample {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // base frame
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // the sheet's normal, or zero when unknown
  double confidence = 1;
};

struct TeachOptions {
  double step_mm = 1.0;         // spacing of the taught points
  double smoothing_mm = 4.0;    // width of the local line fit around each point
  double min_confidence = 0.5;  // weaker edge points are left out
  double max_gap_mm = 3.0;      // a stretch without edge points longer than this lowers the
                                // confidence of the points inside it to 0
  double outlier_mm = 0.3;      // points this far from the first local fit are refitted without
  [[nodiscard]] Status validate() const;
};

struct TaughtPath {
  SeamPath path;
  std::size_t samples = 0;      // edge points given
  std::size_t used = 0;         // ... above min_confidence and not outliers
  double residual_rms_mm = 0;   // of the used points from the path (lateral and vertical)
  std::size_t weak_points = 0;  // taught points with confidence below min_confidence
};

// Orders the samples along their main direction (the travel), fits a local line with tricube
// weights over `smoothing_mm` at every `step_mm`, and gives each point a confidence from the
// samples' confidence, their coverage and their scatter. Needs at least two points' worth of
// samples over a stretch longer than two steps.
Result<TaughtPath> teach_path(std::span<const EdgeSample> samples, const TeachOptions& options);

// The torch orientation at a path point: the path frame turned by the work angle about the travel
// direction (X) and then by the travel angle about the frame's Y (positive: the torch leans
// forward, a push angle).
Pose torch_pose(const SeamPath& path, double s_mm, double work_angle_deg, double travel_angle_deg);

// Files: JSON (version 1, the points with s, position, tangent, normal, confidence, and the
// torch's Yaskawa pose for the given angles) and CSV, written atomically.
Status write_path_json(const std::filesystem::path& file, const TaughtPath& taught,
                       double work_angle_deg, double travel_angle_deg);
Status write_path_csv(const std::filesystem::path& file, const TaughtPath& taught,
                      double work_angle_deg, double travel_angle_deg);
Result<SeamPath> read_path_json(const std::filesystem::path& file);

}  // namespace seamtrack::tracking
