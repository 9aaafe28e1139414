#include "seamtrack/world/lap_joint.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "geometry.hpp"
#include "problems.hpp"

namespace seamtrack::world {
std::vector<GeometryProblem> LapJoint::Geometry::problems() const {
  detail::Problems p;
  if (!(sheet_size_mm.x() > 0 && sheet_size_mm.y() > 0))
    p.add("sheets.size_mm", fmt::format("must be > 0 along X and Y, got [{:g}, {:g}]",
                                        sheet_size_mm.x(), sheet_size_mm.y()));
  p.positive("sheets.thickness_mm", thickness_mm);
  p.positive("sheets.overlap_mm", overlap_mm);
  p.non_negative("sheets.gap_mm", gap_mm);
  if (p.empty() && overlap_mm > sheet_size_mm.y())
    p.add("sheets.overlap_mm", fmt::format("must not exceed the sheets' width ({:g} mm), got {:g}",
                                           sheet_size_mm.y(), overlap_mm));
  return std::move(p.list());
}

Status LapJoint::Geometry::validate() const {
  return detail::to_status("lap-joint geometry", problems());
}

std::vector<ScanPass> LapJoint::default_scan(const Geometry& g) {
  const double length = g.sheet_size_mm.x(), margin = std::min(10.0, 0.25 * length);
  ScanPass pass;
  pass.from = {margin, 0, g.gap_mm + g.thickness_mm};
  pass.to = {length - margin, 0, g.gap_mm + g.thickness_mm};
  return {pass};
}

Result<std::shared_ptr<const LapJoint>> LapJoint::create(const Geometry& geometry, std::string name,
                                                         std::vector<ScanPass> passes) {
  std::vector<GeometryProblem> problems = geometry.problems();
  const std::vector<GeometryProblem> scan = scan_problems(passes);
  problems.insert(problems.end(), scan.begin(), scan.end());
  if (Status s = detail::to_status("lap-joint `" + name + "`", problems); !s) return s.error();
  if (passes.empty()) passes = default_scan(geometry);
  detail::normalise_up(passes);
  return std::shared_ptr<const LapJoint>(
      new LapJoint(geometry, std::move(name), std::move(passes)));
}

LapJoint::LapJoint(const Geometry& g, std::string name, std::vector<ScanPass> passes)
    : Scene(std::move(name), std::move(passes)), g_(g) {
  const double length = g.sheet_size_mm.x(), width = g.sheet_size_mm.y(), t = g.thickness_mm;
  lower_ = Eigen::AlignedBox3d(Eigen::Vector3d(0, -g.overlap_mm, -t),
                               Eigen::Vector3d(length, width - g.overlap_mm, 0));
  upper_ = Eigen::AlignedBox3d(Eigen::Vector3d(0, -width, g.gap_mm),
                               Eigen::Vector3d(length, 0, g.gap_mm + t));
}

std::optional<Hit> LapJoint::intersect(const Ray& ray, double t_min, double t_max) const {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  std::optional<Hit> best;
  auto consider_box = [&](const Eigen::AlignedBox3d& box, bool upper) {
    detail::BoxSpan span;
    if (!detail::ray_box(o, d, box, t_min, t_max, span)) return;
    // From outside: the face it enters by; from inside: the face it leaves by.
    const bool enters = span.t_near >= t_min;
    const double t = enters ? span.t_near : span.t_far;
    const int face = enters ? span.near_face : span.far_face;
    if (t > t_max || (best && best->t <= t)) return;
    Hit hit;
    hit.t = t;
    hit.point = o + t * d;
    hit.point[face / 2] = detail::face_coordinate(box, face);
    hit.normal = detail::facing(detail::face_normal(face), d);
    if (face == 5)
      hit.surface = upper ? upper_top : lower_top;
    else if (upper && face == 3)
      hit.surface = upper_edge;
    else
      hit.surface = other_face;
    best = hit;
  };
  consider_box(upper_, true);
  consider_box(lower_, false);
  if (g_.floor && d.z() != 0) {
    const double t = (-g_.thickness_mm - o.z()) / d.z();
    if (t >= t_min && t <= t_max && (!best || t < best->t)) {
      Hit hit;
      hit.t = t;
      hit.point = o + t * d;
      hit.point.z() = -g_.thickness_mm;
      hit.normal = detail::facing(Eigen::Vector3d::UnitZ(), d);
      hit.surface = floor_plane;
      best = hit;
    }
  }
  return best;
}

double LapJoint::distance(const Eigen::Vector3d& p) const {
  double best =
      std::min(detail::box_surface_distance(lower_, p), detail::box_surface_distance(upper_, p));
  if (g_.floor) best = std::min(best, std::abs(p.z() + g_.thickness_mm));
  return best;
}

}  // namespace seamtrack::world
