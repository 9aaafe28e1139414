#include "seamtrack/world/cone_plate.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "geometry.hpp"
#include "problems.hpp"

namespace seamtrack::world {
using detail::kInf;

ConePlate::Geometry ConePlate::Geometry::small_plate() {
  return Geometry{};
}

ConePlate::Geometry ConePlate::Geometry::large_plate() {
  Geometry g;
  g.size_mm = {210, 185};
  g.thickness_mm = 20;
  g.raster_mm = 15;
  g.hole_count = {13, 11};
  g.included_angle_rad = detail::to_radians(90);
  g.hole_diameter_mm = 8;
  g.large_hole_diameter_mm = 12;
  return g;
}

ConePlate::GridIndex ConePlate::Geometry::origin() const {
  return origin_hole.value_or(GridIndex{(hole_count.x() - 1) / 2, (hole_count.y() - 1) / 2});
}

namespace {
using GridIndex = ConePlate::GridIndex;
using Geometry = ConePlate::Geometry;

bool in_grid(const Geometry& g, GridIndex h) {
  return h.i >= 0 && h.i < g.hole_count.x() && h.j >= 0 && h.j < g.hole_count.y();
}

std::array<GridIndex, 3> large_holes_of(const Geometry& g) {
  const GridIndex o = g.origin();
  return {o, GridIndex{o.i + g.x_offset, o.j}, GridIndex{o.i, o.j + g.y_offset}};
}

// Uniform in [0, n), the same on every platform (std::uniform_int_distribution is not).
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t threshold = (0 - n) % n;  // rejecting below it removes the modulo bias
  for (;;)
    if (const std::uint64_t v = rng(); v >= threshold) return v % n;
}

// The longest burr offset that keeps every displaced opening off its neighbours, off the large
// holes and on the plate, and the rule that sets it. An opening that moves by less than
// (raster - d) / 2 also stays inside its own raster cell, which the hole lookup relies on.
struct BurrLimit {
  double mm = 0;
  const char* rule = "";
};

BurrLimit burr_limit(const Geometry& g, const std::array<GridIndex, 3>& large) {
  BurrLimit limit{0.5 * (g.raster_mm - g.hole_diameter_mm),
                  "((raster - hole diameter) / 2) so that neighbouring cavities never overlap"};
  const int nx = g.hole_count.x(), ny = g.hole_count.y();
  const double r = 0.5 * g.hole_diameter_mm;
  const double reach_x = 0.5 * (nx - 1) * g.raster_mm, reach_y = 0.5 * (ny - 1) * g.raster_mm;
  double to_large = kInf, to_edge = kInf;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (std::find(large.begin(), large.end(), GridIndex{i, j}) != large.end()) continue;
      for (const GridIndex& l : large)
        to_large = std::min(to_large, g.raster_mm * std::hypot(i - l.i, j - l.j) -
                                          0.5 * (g.large_hole_diameter_mm + g.hole_diameter_mm));
      to_edge = std::min({to_edge, 0.5 * g.size_mm.x() - std::abs(i * g.raster_mm - reach_x) - r,
                          0.5 * g.size_mm.y() - std::abs(j * g.raster_mm - reach_y) - r});
    }
  if (to_large < limit.mm)
    limit = {to_large, "(the clearance between the regular holes and the large ones)"};
  if (to_edge < limit.mm)
    limit = {to_edge, "(the clearance between the outer holes and the plate's edges)"};
  return limit;
}

const char* defect_name(ConePlate::Defect d) {
  switch (d) {
    case ConePlate::Defect::plugged:
      return "plugged";
    case ConePlate::Defect::burr:
      return "burr";
    default:
      return "none";
  }
}

// The `defects` rules; the grid and the large holes are known to be valid.
void check_defects(const Geometry& g, const std::array<GridIndex, 3>& large,
                   const std::string& grid, detail::Problems& p) {
  const int nx = g.hole_count.x(), ny = g.hole_count.y();
  const BurrLimit limit = burr_limit(g, large);
  auto check_offset = [&](const std::string& key, double length) {
    if (limit.mm > 0 && !(length < limit.mm))  // limit <= 0: the holes' own problem is reported
      p.add(key, fmt::format("must be shorter than {:g} mm {}, got {:g} mm", limit.mm, limit.rule,
                             length));
  };
  static constexpr const char* kLargeName[] = {"the origin hole", "the second large hole (+X)",
                                               "the third large hole (+Y)"};
  std::vector<int> first_at(static_cast<std::size_t>(nx * ny), -1);  // explicit defect per hole
  for (std::size_t k = 0; k < g.defects.holes.size(); ++k) {
    const ConePlate::HoleDefect& d = g.defects.holes[k];
    const std::string key = fmt::format("defects.holes[{}]", k);
    const GridIndex h = d.hole;
    if (!in_grid(g, h)) {
      p.add(key + ".hole", fmt::format("({}, {}) is outside {}", h.i, h.j, grid));
    } else if (auto l = std::find(large.begin(), large.end(), h); l != large.end()) {
      p.add(key + ".hole",
            fmt::format("({}, {}) is {}: the three large holes fix the plate's frame, with one "
                        "of them defective the plate could not be indexed; pick a regular hole",
                        h.i, h.j, kLargeName[l - large.begin()]));
    } else if (int& first = first_at[static_cast<std::size_t>(h.j * nx + h.i)]; first >= 0) {
      p.add(key + ".hole",
            fmt::format("({}, {}) already has a defect (defects.holes[{}])", h.i, h.j, first));
    } else {
      first = static_cast<int>(k);
    }
    const Eigen::Vector2d& o = d.offset_mm;
    if (d.kind == ConePlate::Defect::plugged) {
      if (!(o.array() == 0).all())
        p.add(key + ".offset_mm", "only a burr has an offset; this hole is plugged");
    } else if (d.kind == ConePlate::Defect::burr) {
      if (!o.allFinite())
        p.add(key + ".offset_mm", fmt::format("must be finite, got [{:g}, {:g}]", o.x(), o.y()));
      else if (o.norm() == 0)
        p.add(key + ".offset_mm", "must not be zero: a burr with no offset is a nominal hole");
      else
        check_offset(key + ".offset_mm", o.norm());
    } else {
      p.add(key + ".kind", fmt::format("must be plugged or burr, got {}", defect_name(d.kind)));
    }
  }
  if (!g.defects.random) return;
  const ConePlate::RandomDefects& r = *g.defects.random;
  if (!(r.fraction >= 0 && r.fraction <= 0.5))
    p.add("defects.random.fraction", fmt::format("must be in [0, 0.5], got {:g}", r.fraction));
  if (!(r.burr_offset_mm > 0))
    p.add("defects.random.burr_offset_mm", fmt::format("must be > 0, got {:g}", r.burr_offset_mm));
  else
    check_offset("defects.random.burr_offset_mm", r.burr_offset_mm);
}

}  // namespace

std::vector<ConePlate::HoleDefect> ConePlate::Geometry::resolved_defects() const {
  std::vector<HoleDefect> all = defects.holes;
  const int nx = hole_count.x(), ny = hole_count.y();
  if (!defects.random || nx < 1 || ny < 1) return all;
  const std::array<GridIndex, 3> large = large_holes_of(*this);
  std::vector<bool> taken(static_cast<std::size_t>(nx * ny), false);
  for (const GridIndex& l : large)
    if (in_grid(*this, l)) taken[static_cast<std::size_t>(l.j * nx + l.i)] = true;
  const long regular = static_cast<long>(std::count(taken.begin(), taken.end(), false));
  for (const HoleDefect& d : defects.holes)
    if (in_grid(*this, d.hole)) taken[static_cast<std::size_t>(d.hole.j * nx + d.hole.i)] = true;
  std::vector<GridIndex> candidates;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (!taken[static_cast<std::size_t>(j * nx + i)]) candidates.push_back({i, j});

  const RandomDefects& r = *defects.random;
  const std::size_t count = std::min(
      static_cast<std::size_t>(std::max(std::lround(r.fraction * regular), 0L)), candidates.size());
  std::mt19937_64 rng(r.seed);             // its sequence is fixed by the standard
  for (std::size_t k = 0; k < count; ++k)  // a partial Fisher-Yates shuffle
    std::swap(candidates[k], candidates[k + uniform_below(rng, candidates.size() - k)]);
  const std::size_t plugged = count - count / 2;
  std::vector<HoleDefect> drawn;
  for (std::size_t k = 0; k < count; ++k) {
    HoleDefect d{candidates[k], k < plugged ? Defect::plugged : Defect::burr, {0, 0}};
    if (d.kind == Defect::burr) {
      const double angle = 2 * std::numbers::pi * static_cast<double>(rng() >> 11) * 0x1p-53;
      d.offset_mm = r.burr_offset_mm * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    drawn.push_back(d);
  }
  std::sort(drawn.begin(), drawn.end(), [](const HoleDefect& a, const HoleDefect& b) {
    return std::pair(a.hole.j, a.hole.i) < std::pair(b.hole.j, b.hole.i);
  });
  all.insert(all.end(), drawn.begin(), drawn.end());
  return all;
}

std::vector<GeometryProblem> ConePlate::Geometry::problems() const {
  detail::Problems p;
  if (!(size_mm.x() > 0 && size_mm.y() > 0))
    p.add("plate.size_mm",
          fmt::format("must be > 0 along X and Y, got [{:g}, {:g}]", size_mm.x(), size_mm.y()));
  p.positive("plate.thickness_mm", thickness_mm);
  p.positive("plate.raster_mm", raster_mm);
  if (hole_count.x() < 1 || hole_count.y() < 1)
    p.add("plate.hole_count", fmt::format("must be at least 1 along X and Y, got [{}, {}]",
                                          hole_count.x(), hole_count.y()));
  p.angle_between("plate.cone_angle_deg", included_angle_rad, 0, 180);
  p.positive("plate.hole_diameter_mm", hole_diameter_mm);
  p.positive("plate.large_hole_diameter_mm", large_hole_diameter_mm);
  p.non_negative("plate.bore_diameter_mm", bore_diameter_mm);
  if (x_offset < 1) p.add("plate.x_offset", fmt::format("must be at least 1, got {}", x_offset));
  if (y_offset < 1) p.add("plate.y_offset", fmt::format("must be at least 1, got {}", y_offset));
  if (!p.empty()) return std::move(p.list());  // the checks below need sane numbers

  const int nx = hole_count.x(), ny = hole_count.y();
  auto in_grid = [&](GridIndex g) { return g.i >= 0 && g.i < nx && g.j >= 0 && g.j < ny; };
  const std::string grid =
      fmt::format("the {} x {} grid (i in 0..{}, j in 0..{})", nx, ny, nx - 1, ny - 1);
  const GridIndex o = origin();
  if (!in_grid(o)) {
    p.add("plate.origin_hole", fmt::format("({}, {}) is outside {}", o.i, o.j, grid));
    return std::move(p.list());
  }
  const GridIndex second{o.i + x_offset, o.j}, third{o.i, o.j + y_offset};
  if (!in_grid(second))
    p.add("plate.x_offset",
          fmt::format("the second large hole ({}, {}) is outside {}", second.i, second.j, grid));
  if (!in_grid(third))
    p.add("plate.y_offset",
          fmt::format("the third large hole ({}, {}) is outside {}", third.i, third.j, grid));
  if (bore_diameter_mm >= std::min(hole_diameter_mm, large_hole_diameter_mm))
    p.add("plate.bore_diameter_mm",
          fmt::format("must be smaller than the holes ({:g} mm), got {:g}",
                      std::min(hole_diameter_mm, large_hole_diameter_mm), bore_diameter_mm));
  if (!p.empty()) return std::move(p.list());

  // Neighbouring openings must not touch: regular holes along the raster, each large hole against
  // every other hole (a large hole may be wider than half the raster).
  if (hole_diameter_mm >= raster_mm && nx * ny > 3)
    p.add("plate.hole_diameter_mm",
          fmt::format("neighbouring holes overlap: a {:g} mm hole on a {:g} mm raster",
                      hole_diameter_mm, raster_mm));
  const std::array<GridIndex, 3> large = large_holes_of(*this);
  auto is_large = [&](int i, int j) {
    return std::any_of(large.begin(), large.end(),
                       [&](GridIndex g) { return g.i == i && g.j == j; });
  };
  bool overlap_reported = false;
  for (std::size_t a = 0; a < large.size() && !overlap_reported; ++a)
    for (int j = 0; j < ny && !overlap_reported; ++j)
      for (int i = 0; i < nx && !overlap_reported; ++i) {
        if (GridIndex{i, j} == large[a]) continue;
        const double d = raster_mm * std::hypot(i - large[a].i, j - large[a].j);
        const double other = is_large(i, j) ? large_hole_diameter_mm : hole_diameter_mm;
        if (d > 0.5 * (large_hole_diameter_mm + other)) continue;
        p.add("plate.large_hole_diameter_mm",
              fmt::format("the large hole ({}, {}) overlaps the hole ({}, {}): their centres are "
                          "{:g} mm apart, their radii add up to {:g} mm",
                          large[a].i, large[a].j, i, j, d, 0.5 * (large_hole_diameter_mm + other)));
        overlap_reported = true;
      }

  // Every opening lies inside the plate, which is centred on the grid's centre.
  const double half_x = 0.5 * size_mm.x(), half_y = 0.5 * size_mm.y();
  const double reach_x = 0.5 * (nx - 1) * raster_mm, reach_y = 0.5 * (ny - 1) * raster_mm;
  double worst_x = 0, worst_y = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double r = 0.5 * (is_large(i, j) ? large_hole_diameter_mm : hole_diameter_mm);
      worst_x = std::max(worst_x, std::abs(i * raster_mm - reach_x) + r);
      worst_y = std::max(worst_y, std::abs(j * raster_mm - reach_y) + r);
    }
  if (worst_x >= half_x || worst_y >= half_y)
    p.add("plate.size_mm",
          fmt::format("the holes do not fit on the plate: their openings reach {:g} x {:g} mm "
                      "from the grid's centre, the plate's edges are {:g} x {:g} mm away",
                      worst_x, worst_y, half_x, half_y));

  // A cone (or its bore) must stay inside the body.
  const double tan_beta = std::tan(0.5 * included_angle_rad);
  auto check_depth = [&](const std::string& key, double diameter) {
    const double depth = (0.5 * diameter - 0.5 * bore_diameter_mm) / tan_beta;
    if (depth >= thickness_mm)
      p.add(key,
            fmt::format("the cone of a {:g} mm hole ({:g} deg) reaches {:g} mm deep, through "
                        "the {:g} mm plate",
                        diameter, detail::to_degrees(included_angle_rad), depth, thickness_mm));
  };
  check_depth("plate.hole_diameter_mm", hole_diameter_mm);
  check_depth("plate.large_hole_diameter_mm", large_hole_diameter_mm);
  check_defects(*this, large, grid, p);
  return std::move(p.list());
}

Status ConePlate::Geometry::validate() const {
  return detail::to_status("cone-plate geometry", problems());
}

std::vector<ScanPass> ConePlate::default_scan(const Geometry& g) {
  const GridIndex o = g.origin();
  const double xc = (0.5 * (g.hole_count.x() - 1) - o.i) * g.raster_mm;
  ScanPass pass;
  pass.from = {xc - 0.5 * g.size_mm.x() - 5, 0, 0};
  pass.to = {xc + 0.5 * g.size_mm.x() + 5, 0, 0};
  return {pass};
}

Result<std::shared_ptr<const ConePlate>> ConePlate::create(const Geometry& geometry,
                                                           std::string name,
                                                           std::vector<ScanPass> passes) {
  std::vector<GeometryProblem> problems = geometry.problems();
  const std::vector<GeometryProblem> scan = scan_problems(passes);
  problems.insert(problems.end(), scan.begin(), scan.end());
  if (Status s = detail::to_status("cone-plate `" + name + "`", problems); !s) return s.error();
  if (passes.empty()) passes = default_scan(geometry);
  detail::normalise_up(passes);
  return std::shared_ptr<const ConePlate>(
      new ConePlate(geometry, std::move(name), std::move(passes)));
}

ConePlate::ConePlate(const Geometry& g, std::string name, std::vector<ScanPass> passes)
    : Scene(std::move(name), std::move(passes)), g_(g) {
  beta_ = 0.5 * g.included_angle_rad;
  tan_beta_ = std::tan(beta_);
  bore_radius_ = 0.5 * g.bore_diameter_mm;
  origin_ = g.origin();
  large_ = large_holes_of(g);
  for (int k = 0; k < 2; ++k) {
    const double r = 0.5 * (k ? g.large_hole_diameter_mm : g.hole_diameter_mm);
    cavity_[k] = Cavity{r, -(r - bore_radius_) / tan_beta_};
  }
  const Eigen::Vector2d centre((0.5 * (g.hole_count.x() - 1) - origin_.i) * g.raster_mm,
                               (0.5 * (g.hole_count.y() - 1) - origin_.j) * g.raster_mm);
  body_ = Eigen::AlignedBox3d(
      Eigen::Vector3d(centre.x() - 0.5 * g.size_mm.x(), centre.y() - 0.5 * g.size_mm.y(),
                      -g.thickness_mm),
      Eigen::Vector3d(centre.x() + 0.5 * g.size_mm.x(), centre.y() + 0.5 * g.size_mm.y(), 0));
  holes_.reserve(static_cast<std::size_t>(g.hole_count.x() * g.hole_count.y()));
  for (int j = 0; j < g.hole_count.y(); ++j)
    for (int i = 0; i < g.hole_count.x(); ++i) {
      const bool large = is_large(i, j);
      const Eigen::Vector3d centre((i - origin_.i) * g.raster_mm, (j - origin_.j) * g.raster_mm, 0);
      holes_.push_back(ReferenceHole{i, j, centre,
                                     large ? g.large_hole_diameter_mm : g.hole_diameter_mm, large,
                                     Defect::none, centre});
    }
  for (const HoleDefect& d : g.resolved_defects()) {
    ReferenceHole& h = holes_[static_cast<std::size_t>(d.hole.j * g.hole_count.x() + d.hole.i)];
    h.defect = d.kind;
    h.actual_centre.head<2>() += d.offset_mm;
  }
}

double ConePlate::apex_depth_mm(double diameter_mm) const {
  return 0.5 * diameter_mm / tan_beta_;
}

bool ConePlate::is_large(int i, int j) const {
  return (i == large_[0].i && j == large_[0].j) || (i == large_[1].i && j == large_[1].j) ||
         (i == large_[2].i && j == large_[2].j);
}

double ConePlate::cavity_radius(const Cavity& c, double z) const {
  if (z > 0 || z < -g_.thickness_mm) return 0;
  return std::max(c.radius + tan_beta_ * z, bore_radius_);
}

// The normal of a hole's cone or bore wall at p, facing the ray: toward the axis and, on the cone,
// up. At the apex, straight up.
Eigen::Vector3d ConePlate::wall_normal(int index, const Eigen::Vector3d& p,
                                       const Eigen::Vector3d& d, int surface) const {
  const ReferenceHole& h = holes_[static_cast<std::size_t>(index)];
  const double ex = h.actual_centre.x() - p.x(), ey = h.actual_centre.y() - p.y();
  const double w = std::max(cavity(h.i, h.j).radius + tan_beta_ * p.z(), 0.0);
  const Eigen::Vector3d n(ex, ey, surface == cone_wall ? w * tan_beta_ : 0.0);
  return n.squaredNorm() > 0 ? detail::facing(n, d) : detail::facing(Eigen::Vector3d::UnitZ(), d);
}

int ConePlate::nearest_cell(double v, int origin, int count) const {
  const double c = std::floor(v / g_.raster_mm + 0.5) + origin;
  return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(count - 1)));
}

int ConePlate::hole_containing(double x, double y, double z) const {
  const int nx = g_.hole_count.x(), ny = g_.hole_count.y();
  const double fi = std::floor(x / g_.raster_mm + 0.5) + origin_.i;
  const double fj = std::floor(y / g_.raster_mm + 0.5) + origin_.j;
  int nearest = -1;
  if (fi >= 0 && fi < nx && fj >= 0 && fj < ny) {
    const int i = static_cast<int>(fi), j = static_cast<int>(fj);
    nearest = j * nx + i;
    const ReferenceHole& h = holes_[static_cast<std::size_t>(nearest)];
    const Eigen::Vector3d& c = h.actual_centre;  // a burr's cavity stays inside its cell
    const double r = cavity_radius(cavity(i, j), z);
    if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) < r * r &&
        h.defect != Defect::plugged)
      return nearest;
  }
  // A large hole may reach beyond its own raster cell.
  const double r = cavity_radius(cavity_[1], z);
  for (const GridIndex& g : large_) {
    const int index = g.j * nx + g.i;
    if (index == nearest) continue;
    const Eigen::Vector3d& c = holes_[static_cast<std::size_t>(index)].actual_centre;
    if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) < r * r) return index;
  }
  return -1;
}

// The ray is inside the cavity of `hole` at point p (parameter t): where does it leave it? Through
// the cone wall or the bore wall (a hit), through the opening (up) or out of the bore (down).
ConePlate::March ConePlate::cavity_march(int hole, const Eigen::Vector3d& p_in,
                                         const Eigen::Vector3d& d, double t) const {
  const ReferenceHole& h = holes_[static_cast<std::size_t>(hole)];
  const Cavity& cav = cavity(h.i, h.j);
  const double k = tan_beta_;
  Eigen::Vector3d p = p_in;
  March out;
  for (int leg = 0; leg < 4; ++leg) {
    const double qx = p.x() - h.actual_centre.x(), qy = p.y() - h.actual_centre.y();
    const bool in_cone = p.z() > cav.cone_bottom || (p.z() == cav.cone_bottom && d.z() >= 0);
    double roots[2];
    if (in_cone) {
      const double w0 = cav.radius + k * p.z();
      const int n = detail::solve_quadratic(d.x() * d.x() + d.y() * d.y() - k * k * d.z() * d.z(),
                                            2 * (qx * d.x() + qy * d.y() - w0 * k * d.z()),
                                            qx * qx + qy * qy - w0 * w0, roots);
      double s_wall = kInf;
      for (int r = 0; r < n; ++r)
        if (roots[r] > 0) {
          s_wall = roots[r];
          break;
        }
      const double s_top = d.z() > 0 ? -p.z() / d.z() : kInf;
      const double s_bottom = d.z() < 0 ? (cav.cone_bottom - p.z()) / d.z() : kInf;
      if (s_top <= s_wall && s_top <= s_bottom) {
        out.exit = Exit::up;
        return out;
      }
      if (s_bottom < s_wall && bore_radius_ > 0) {  // into the bore
        p += s_bottom * d;
        p.z() = cav.cone_bottom;
        t += s_bottom;
        continue;
      }
      const double s = std::min(s_wall, s_bottom);  // s_bottom without a bore: the apex
      out.hit.t = t + s;
      out.hit.point = p + s * d;
      out.hit.normal = wall_normal(hole, out.hit.point, d, cone_wall);
      out.hit.surface = cone_wall;
      return out;
    }
    // In the bore, radius bore_radius_, from cone_bottom down to -thickness.
    const double a = d.x() * d.x() + d.y() * d.y();
    double s_wall = kInf;
    if (a > 0 &&
        detail::solve_quadratic(a, 2 * (qx * d.x() + qy * d.y()),
                                qx * qx + qy * qy - bore_radius_ * bore_radius_, roots) == 2)
      s_wall = std::max(roots[1], 0.0);
    const double s_up = d.z() > 0 ? (cav.cone_bottom - p.z()) / d.z() : kInf;
    const double s_down = d.z() < 0 ? (-g_.thickness_mm - p.z()) / d.z() : kInf;
    if (s_down <= s_wall && s_down <= s_up) {
      out.exit = Exit::down;
      return out;
    }
    if (s_up < s_wall) {
      p += s_up * d;
      p.z() = cav.cone_bottom;
      t += s_up;
      continue;
    }
    out.hit.t = t + s_wall;
    out.hit.point = p + s_wall * d;
    out.hit.normal = wall_normal(hole, out.hit.point, d, bore_wall);
    out.hit.surface = bore_wall;
    return out;
  }
  out.exit = Exit::up;  // not reached: a ray changes between cone and bore at most twice
  return out;
}

// The ray starts inside the solid at p (parameter t) and leaves the body's box at t_exit: the first
// hole wall it meets on the way, or the face it leaves by.
std::optional<Hit> ConePlate::solid_march(const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                                          double t, double t_exit, int exit_face) const {
  const Eigen::Vector3d e = p + (t_exit - t) * d;
  const int nx = g_.hole_count.x(), ny = g_.hole_count.y();
  auto cell = [&](double v, int origin, int n) { return nearest_cell(v, origin, n); };
  // Large holes may reach one cell beyond their own.
  const int i0 = std::max(cell(std::min(p.x(), e.x()), origin_.i, nx) - 1, 0);
  const int i1 = std::min(cell(std::max(p.x(), e.x()), origin_.i, nx) + 1, nx - 1);
  const int j0 = std::max(cell(std::min(p.y(), e.y()), origin_.j, ny) - 1, 0);
  const int j1 = std::min(cell(std::max(p.y(), e.y()), origin_.j, ny) + 1, ny - 1);
  const double k = tan_beta_, bottom = -g_.thickness_mm;
  double best = t_exit - t;
  int best_hole = -1, best_surface = side_face;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const ReferenceHole& h = hole(i, j);
      if (h.defect == Defect::plugged) continue;
      const Cavity& cav = cavity(i, j);
      const double qx = p.x() - h.actual_centre.x(), qy = p.y() - h.actual_centre.y();
      double roots[2];
      const double w0 = cav.radius + k * p.z();
      int n = detail::solve_quadratic(d.x() * d.x() + d.y() * d.y() - k * k * d.z() * d.z(),
                                      2 * (qx * d.x() + qy * d.y() - w0 * k * d.z()),
                                      qx * qx + qy * qy - w0 * w0, roots);
      for (int r = 0; r < n; ++r) {
        const double z = p.z() + roots[r] * d.z();
        if (roots[r] >= 0 && roots[r] < best && z <= 0 && z >= cav.cone_bottom) {
          best = roots[r];
          best_hole = j * nx + i;
          best_surface = cone_wall;
        }
      }
      const double a = d.x() * d.x() + d.y() * d.y();
      if (bore_radius_ <= 0 || a == 0) continue;
      n = detail::solve_quadratic(a, 2 * (qx * d.x() + qy * d.y()),
                                  qx * qx + qy * qy - bore_radius_ * bore_radius_, roots);
      for (int r = 0; r < n; ++r) {
        const double z = p.z() + roots[r] * d.z();
        if (roots[r] >= 0 && roots[r] < best && z <= cav.cone_bottom && z >= bottom) {
          best = roots[r];
          best_hole = j * nx + i;
          best_surface = bore_wall;
        }
      }
    }
  Hit hit;
  hit.t = t + best;
  hit.point = p + best * d;
  if (best_hole < 0) {
    hit.point[exit_face / 2] = detail::face_coordinate(body_, exit_face);
    hit.normal = detail::facing(detail::face_normal(exit_face), d);
    hit.surface = exit_face == 5 ? top_face : (exit_face == 4 ? bottom_face : side_face);
  } else {
    hit.normal = wall_normal(best_hole, hit.point, d, best_surface);
    hit.surface = best_surface;
  }
  return hit;
}

std::optional<Hit> ConePlate::plate_hit(const Ray& ray, double t_min, double t_max) const {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  detail::BoxSpan span;
  if (!detail::ray_box(o, d, body_, t_min, t_max, span)) return std::nullopt;
  std::optional<Hit> hit;
  if (span.t_near >= t_min) {  // enters through a face
    Hit face;
    face.t = span.t_near;
    face.point = o + span.t_near * d;
    face.point[span.near_face / 2] = detail::face_coordinate(body_, span.near_face);
    face.normal = detail::facing(detail::face_normal(span.near_face), d);
    int hole = -1;
    if (span.near_face == 5) {
      face.surface = top_face;
      hole = hole_containing(face.point.x(), face.point.y(), 0);
    } else if (span.near_face == 4) {
      face.surface = bottom_face;
      if (bore_radius_ > 0)
        hole = hole_containing(face.point.x(), face.point.y(), -g_.thickness_mm);
    } else {
      face.surface = side_face;
    }
    if (hole < 0) return face;
    const March m = cavity_march(hole, face.point, d, face.t);
    if (m.exit == Exit::hit) hit = m.hit;
  } else {  // starts inside the box
    const Eigen::Vector3d p = o + t_min * d;
    const int hole = hole_containing(p.x(), p.y(), p.z());
    if (hole >= 0) {
      const March m = cavity_march(hole, p, d, t_min);
      if (m.exit == Exit::hit) hit = m.hit;
    } else {
      hit = solid_march(p, d, t_min, span.t_far, span.far_face);
    }
  }
  if (hit && hit->t > t_max) return std::nullopt;
  return hit;
}

std::optional<Hit> ConePlate::intersect(const Ray& ray, double t_min, double t_max) const {
  std::optional<Hit> hit = plate_hit(ray, t_min, t_max);
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  if (g_.floor && d.z() != 0) {
    const double t = (-g_.thickness_mm - o.z()) / d.z();
    // The table wins a tie: the plate's bottom face lies on it.
    if (t >= t_min && t <= t_max && (!hit || t <= hit->t)) {
      Hit table;
      table.t = t;
      table.point = o + t * d;
      table.point.z() = -g_.thickness_mm;
      table.normal = detail::facing(Eigen::Vector3d::UnitZ(), d);
      table.surface = floor_plane;
      hit = table;
    }
  }
  return hit;
}

// Distance to a hole's cone and bore walls, in the hole's meridional half-plane (rho, z); +inf
// when the hole's footprint alone is farther than `bound`.
double ConePlate::hole_wall_distance(int index, const Eigen::Vector3d& p, double bound) const {
  const ReferenceHole& h = holes_[static_cast<std::size_t>(index)];
  if (h.defect == Defect::plugged) return kInf;
  const Cavity& cav = cavity(h.i, h.j);
  const double dx = p.x() - h.actual_centre.x(), dy = p.y() - h.actual_centre.y();
  const double rho2 = dx * dx + dy * dy, reach = bound + cav.radius;
  if (rho2 >= reach * reach) return kInf;
  const Eigen::Vector2d q(std::sqrt(rho2), p.z());
  double d = detail::segment_distance(q, {cav.radius, 0}, {bore_radius_, cav.cone_bottom});
  if (bore_radius_ > 0)
    d = std::min(d, detail::segment_distance(q, {bore_radius_, cav.cone_bottom},
                                             {bore_radius_, -g_.thickness_mm}));
  return d;
}

double ConePlate::distance(const Eigen::Vector3d& p) const {
  const double x = p.x(), y = p.y(), z = p.z(), bottom = -g_.thickness_mm;
  const Eigen::Vector3d& lo = body_.min();
  const Eigen::Vector3d& hi = body_.max();
  auto norm = [](double a, double b, double c = 0) { return std::sqrt(a * a + b * b + c * c); };
  double best = g_.floor ? std::abs(z - bottom) : kInf;

  // The four sides.
  const double in_x = detail::interval_distance(x, lo.x(), hi.x());
  const double in_y = detail::interval_distance(y, lo.y(), hi.y());
  const double in_z = detail::interval_distance(z, bottom, 0);
  best = std::min(best, norm(x - lo.x(), in_y, in_z));
  best = std::min(best, norm(x - hi.x(), in_y, in_z));
  best = std::min(best, norm(in_x, y - lo.y(), in_z));
  best = std::min(best, norm(in_x, y - hi.y(), in_z));

  // The top and bottom faces without their openings: the height above the face and the distance
  // within its plane (to the rim of the opening p is over, or to the plate's outline).
  const bool over_plate = in_x == 0 && in_y == 0;
  auto in_plane = [&](double face_z, bool with_openings) {
    if (!over_plate) return norm(in_x, in_y);
    const int h = with_openings ? hole_containing(x, y, face_z) : -1;
    if (h < 0) return 0.0;
    const ReferenceHole& hole = holes_[static_cast<std::size_t>(h)];
    const double r = face_z == 0 ? cavity(hole.i, hole.j).radius : bore_radius_;
    return std::max(r - norm(x - hole.actual_centre.x(), y - hole.actual_centre.y()), 0.0);
  };
  best = std::min(best, norm(z, in_plane(0, true)));
  best = std::min(best, norm(z - bottom, in_plane(bottom, bore_radius_ > 0)));

  // The walls of the nearest holes and of the large ones (which may reach beyond their cell).
  const int nx = g_.hole_count.x(), ny = g_.hole_count.y();
  const int ci = nearest_cell(x, origin_.i, nx), cj = nearest_cell(y, origin_.j, ny);
  for (int j = std::max(cj - 1, 0); j <= std::min(cj + 1, ny - 1); ++j)
    for (int i = std::max(ci - 1, 0); i <= std::min(ci + 1, nx - 1); ++i)
      best = std::min(best, hole_wall_distance(j * nx + i, p, best));
  for (const GridIndex& g : large_)
    best = std::min(best, hole_wall_distance(g.j * nx + g.i, p, best));
  return best;
}

}  // namespace seamtrack::world
