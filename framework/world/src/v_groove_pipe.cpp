#include "seamtrack/world/v_groove_pipe.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "geometry.hpp"
#include "problems.hpp"

namespace seamtrack::world {
namespace {

constexpr int kMaxHarmonic = 64;
constexpr int kGapSamples = 8192;  // for the gap's extremes over phi
// Entering the material from the air: an end face counts as reached within kFaceTolerance (mm of
// its function, ~ of distance), after at most kMaxNewtonSteps safe steps per face.
constexpr double kFaceTolerance = 1e-12;
constexpr int kMaxNewtonSteps = 100;
// Leaving the material (a ray that starts inside it): the smallest step of the march, the shortest
// interval it searches for a hidden double crossing, the refinement's tolerance in t, and a bound
// on the work.
constexpr double kMinStep = 0.1;
constexpr double kFinestSearch = 1e-6;
constexpr double kTolerance = 1e-10;
constexpr int kMaxEvaluations = 200000;

struct GapExtremes {
  double min = 0, max = 0, phi_of_min = 0;
};

// The gap's extremes over phi, sampled: within 1e-7 of an amplitude for k = 1, 3e-4 for k = 64.
GapExtremes gap_extremes(double gap_mm, const std::vector<VGroovePipe::Harmonic>& harmonics) {
  GapExtremes out{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                  0};
  for (int s = 0; s < kGapSamples; ++s) {
    const double phi = 2 * std::numbers::pi * s / kGapSamples;
    double g = gap_mm;
    for (const auto& h : harmonics) g += h.amplitude_mm * std::cos(h.k * phi - h.phase_rad);
    if (g < out.min) {
      out.min = g;
      out.phi_of_min = phi;
    }
    out.max = std::max(out.max, g);
  }
  return out;
}

}  // namespace

// The material function at a point and its active piece: < 0 in the material, > 0 in the air.
struct VGroovePipe::Probe {
  double value = 0;
  int surface = pipe_outer;
  Eigen::Vector3d gradient = Eigen::Vector3d::UnitZ();  // outward from the material, unnormalised
};

std::vector<GeometryProblem> VGroovePipe::Geometry::problems() const {
  detail::Problems p;
  p.positive("pipe.outer_diameter_mm", outer_diameter_mm);
  p.positive("pipe.wall_mm", wall_mm);
  p.positive("pipe.length_mm", length_mm);
  p.angle_between("groove.included_angle_deg", included_angle_rad, 0, 180);
  p.non_negative("groove.root_face_mm", root_face_mm);
  p.non_negative("groove.gap_mm", gap_mm);
  p.finite("groove.mismatch_mm", mismatch_mm);
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    const std::string key = fmt::format("groove.harmonics[{}]", i);
    if (harmonics[i].k < 1 || harmonics[i].k > kMaxHarmonic)
      p.add(key + ".k",
            fmt::format("must be between 1 and {}, got {}", kMaxHarmonic, harmonics[i].k));
    p.non_negative(key + ".amplitude_mm", harmonics[i].amplitude_mm);
    p.finite(key + ".phase_deg", harmonics[i].phase_rad);
  }
  if (!p.empty()) return std::move(p.list());

  if (wall_mm >= 0.5 * outer_diameter_mm)
    p.add("pipe.wall_mm", fmt::format("must be smaller than the outer radius ({:g} mm), got {:g}",
                                      0.5 * outer_diameter_mm, wall_mm));
  if (root_face_mm >= wall_mm)
    p.add("groove.root_face_mm",
          fmt::format("must be smaller than the wall ({:g} mm), got {:g}", wall_mm, root_face_mm));
  if (mismatch_mm < -root_face_mm || mismatch_mm >= wall_mm)
    p.add("groove.mismatch_mm",
          fmt::format("must be in [-root_face_mm, wall_mm) = [{:g}, {:g}) so that the adapter's "
                      "root face stands on the backing ring, got {:g}",
                      -root_face_mm, wall_mm, mismatch_mm));
  if (!p.empty()) return std::move(p.list());

  const GapExtremes gap = gap_extremes(gap_mm, harmonics);
  if (gap.min < 0)
    p.add("groove.gap_mm",
          fmt::format("the gap goes down to {:.3g} mm at phi = {:.1f} deg; it must stay >= 0 all "
                      "around: raise gap_mm or lower the harmonics' amplitudes",
                      gap.min, detail::to_degrees(gap.phi_of_min)));
  const double bevel = (wall_mm - root_face_mm) * std::tan(0.5 * included_angle_rad);
  if (0.5 * gap.max + bevel >= length_mm)
    p.add("groove.included_angle_deg",
          fmt::format("the groove is {:.4g} mm wide at the outer surface (a gap of up to {:.4g} "
                      "mm and two {:.4g} mm bevels): wider than the {:g} mm long pipe and adapter "
                      "allow",
                      gap.max + 2 * bevel, gap.max, bevel, length_mm));
  return std::move(p.list());
}

Status VGroovePipe::Geometry::validate() const {
  return detail::to_status("v-groove-pipe geometry", problems());
}

std::vector<ScanPass> VGroovePipe::default_scan(const Geometry& g) {
  const double r = 0.5 * g.outer_diameter_mm;
  std::vector<ScanPass> passes;
  for (int section = 0; section < 8; ++section) {
    const double phi = section * std::numbers::pi / 4;
    const Eigen::Vector3d radial(0, std::sin(phi), std::cos(phi));
    const Eigen::Vector3d along(0, std::cos(phi), -std::sin(phi));  // d/dphi
    ScanPass pass;
    pass.from = r * radial - 15 * along;
    pass.to = r * radial + 15 * along;
    pass.up = radial;
    passes.push_back(pass);
  }
  return passes;
}

Result<std::shared_ptr<const VGroovePipe>> VGroovePipe::create(const Geometry& geometry,
                                                               std::string name,
                                                               std::vector<ScanPass> passes) {
  std::vector<GeometryProblem> problems = geometry.problems();
  const std::vector<GeometryProblem> scan = scan_problems(passes);
  problems.insert(problems.end(), scan.begin(), scan.end());
  if (Status s = detail::to_status("v-groove-pipe `" + name + "`", problems); !s) return s.error();
  if (passes.empty()) passes = default_scan(geometry);
  detail::normalise_up(passes);
  return std::shared_ptr<const VGroovePipe>(
      new VGroovePipe(geometry, std::move(name), std::move(passes)));
}

VGroovePipe::VGroovePipe(const Geometry& g, std::string name, std::vector<ScanPass> passes)
    : Scene(std::move(name), std::move(passes)), g_(g) {
  ro_ = 0.5 * g.outer_diameter_mm;
  ri_ = ro_ - g.wall_mm;
  tan_half_ = std::tan(0.5 * g.included_angle_rad);
  bevel_width_ = (g.wall_mm - g.root_face_mm) * tan_half_;
  int k_max = 0;
  for (const Harmonic& h : g.harmonics) k_max = std::max(k_max, h.k);
  harmonic_cs_.assign(static_cast<std::size_t>(k_max) + 1, Eigen::Vector2d::Zero());
  double bound = g.gap_mm, slope_bound = 0;
  for (const Harmonic& h : g.harmonics) {
    harmonic_cs_[static_cast<std::size_t>(h.k)] +=
        h.amplitude_mm * Eigen::Vector2d(std::cos(h.phase_rad), std::sin(h.phase_rad));
    bound += std::abs(h.amplitude_mm);
    slope_bound += h.k * std::abs(h.amplitude_mm);
  }
  const GapExtremes extremes = gap_extremes(g.gap_mm, g.harmonics);
  min_gap_ = extremes.min;
  max_gap_ = extremes.max;
  // Outside this band every section is the plain outer cylinder; `bound` is >= the true maximum.
  band_hi_ = 0.5 * bound + bevel_width_;
  band_lo_ = -band_hi_;
  // |d material / dt| <= |(1, tan, gap' / 2r) . (dx, dr, r dphi)| for a unit direction, with
  // r >= ri / 2 wherever the groove's pieces decide the sign (see march_band).
  const double phi_term = slope_bound / ri_;
  lipschitz_ = std::sqrt(1 + tan_half_ * tan_half_ + phi_term * phi_term);
  // |(gap/2)''| along a unit-speed ray where r >= ri: (gap'' phi'^2 + gap' phi'') / 2 with
  // |phi'| <= 1/r and |phi''| <= 2/r^2.
  double curvature_bound = 0;
  for (const Harmonic& h : g.harmonics) curvature_bound += h.k * h.k * std::abs(h.amplitude_mm);
  curvature_ = (curvature_bound + 2 * slope_bound) / (2 * ri_ * ri_);
}

double VGroovePipe::gap_at(double phi) const {
  double g = g_.gap_mm;
  for (const Harmonic& h : g_.harmonics) g += h.amplitude_mm * std::cos(h.k * phi - h.phase_rad);
  return g;
}

double VGroovePipe::gap_slope_at(double phi) const {
  double s = 0;
  for (const Harmonic& h : g_.harmonics)
    s -= h.k * h.amplitude_mm * std::sin(h.k * phi - h.phase_rad);
  return s;
}

// gap(phi) and gap'(phi) from (cos phi, sin phi), the harmonics by complex multiplication: no
// trigonometric calls on the rays' path.
void VGroovePipe::gap_from_direction(double c1, double s1, double& gap, double& slope) const {
  gap = g_.gap_mm;
  slope = 0;
  double ck = 1, sk = 0;
  for (std::size_t k = 1; k < harmonic_cs_.size(); ++k) {
    const double c = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = c;
    gap += harmonic_cs_[k].x() * ck + harmonic_cs_[k].y() * sk;
    slope += static_cast<double>(k) * (harmonic_cs_[k].y() * ck - harmonic_cs_[k].x() * sk);
  }
}

double VGroovePipe::phi_of(const Eigen::Vector3d& p) {
  return std::atan2(p.y(), p.z());
}

void VGroovePipe::profile_points(double phi, Eigen::Vector2d* out, int& n) const {
  const double half = 0.5 * gap_at(phi), m = g_.mismatch_mm, f = g_.root_face_mm;
  const double length = g_.length_mm;
  const std::array<Eigen::Vector2d, 8> all{Eigen::Vector2d(-length, ro_),
                                           Eigen::Vector2d(-half - bevel_width_, ro_),
                                           Eigen::Vector2d(-half, ri_ + f),
                                           Eigen::Vector2d(-half, ri_),
                                           Eigen::Vector2d(half, ri_),
                                           Eigen::Vector2d(half, ri_ + m + f),
                                           Eigen::Vector2d(half + bevel_width_, ro_ + m),
                                           Eigen::Vector2d(length, ro_ + m)};
  n = 0;
  for (const Eigen::Vector2d& q : all)
    if (n == 0 || q != out[n - 1]) out[n++] = q;
}

std::vector<Eigen::Vector2d> VGroovePipe::profile_at(double phi) const {
  std::array<Eigen::Vector2d, 8> points;
  int n = 0;
  profile_points(phi, points.data(), n);
  return {points.begin(), points.begin() + n};
}

double VGroovePipe::distance(const Eigen::Vector3d& p) const {
  std::array<Eigen::Vector2d, 8> points;
  int n = 0;
  profile_points(phi_of(p), points.data(), n);
  const Eigen::Vector2d q(p.x(), std::sqrt(p.y() * p.y() + p.z() * p.z()));
  double best = detail::kInf;
  for (int i = 0; i + 1 < n; ++i)
    best = std::min(best, detail::segment_distance(q, points[i], points[i + 1]));
  return best;
}

// The material is the union of the pipe {x <= -gap/2 - max(0, r - ri - f) tan, r <= ro}, the
// adapter {x >= gap/2 + max(0, r - ri - m - f) tan, r <= ro + m} and the ring {r <= ri}; the
// function is the min of the three pieces' functions, each the max of its two bounds.
double VGroovePipe::material(const Eigen::Vector3d& p) const {
  const double r = std::sqrt(p.y() * p.y() + p.z() * p.z());
  const double c1 = r > 0 ? p.z() / r : 1.0, s1 = r > 0 ? p.y() / r : 0.0;
  double gap = 0, slope = 0;
  gap_from_direction(c1, s1, gap, slope);
  const double half = 0.5 * gap, f = g_.root_face_mm, m = g_.mismatch_mm;
  const double pipe = std::max(p.x() + half + std::max(0.0, r - ri_ - f) * tan_half_, r - ro_);
  const double adapter =
      std::max(half + std::max(0.0, r - ri_ - m - f) * tan_half_ - p.x(), r - ro_ - m);
  return std::min({pipe, adapter, r - ri_});
}

VGroovePipe::Probe VGroovePipe::probe(const Eigen::Vector3d& p) const {
  const double r = std::sqrt(p.y() * p.y() + p.z() * p.z());
  const double c1 = r > 0 ? p.z() / r : 1.0, s1 = r > 0 ? p.y() / r : 0.0;
  double gap = 0, slope = 0;
  gap_from_direction(c1, s1, gap, slope);
  const Eigen::Vector3d e_x = Eigen::Vector3d::UnitX(), e_r(0, s1, c1), e_phi(0, c1, -s1);
  const Eigen::Vector3d shift = (r > 0 ? 0.5 * slope / r : 0.0) * e_phi;  // grad of gap/2
  const double half = 0.5 * gap, f = g_.root_face_mm, m = g_.mismatch_mm;

  const bool pipe_bevel_side = r > ri_ + f;
  const double pipe_end = p.x() + half + (pipe_bevel_side ? (r - ri_ - f) * tan_half_ : 0.0);
  const bool adapter_bevel_side = r > ri_ + m + f;
  const double adapter_end =
      half + (adapter_bevel_side ? (r - ri_ - m - f) * tan_half_ : 0.0) - p.x();
  const double pipe = std::max(pipe_end, r - ro_);
  const double adapter = std::max(adapter_end, r - ro_ - m);
  const double ring = r - ri_;

  Probe out;
  if (ring <= pipe && ring <= adapter) {
    out = {ring, backing_ring, e_r};
  } else if (pipe <= adapter) {
    if (pipe_end >= r - ro_)
      out = {pipe, pipe_bevel_side ? pipe_bevel : pipe_root_face,
             e_x + shift + (pipe_bevel_side ? tan_half_ : 0.0) * e_r};
    else
      out = {pipe, pipe_outer, e_r};
  } else {
    if (adapter_end >= r - ro_ - m)
      out = {adapter, adapter_bevel_side ? adapter_bevel : adapter_root_face,
             -e_x + shift + (adapter_bevel_side ? tan_half_ : 0.0) * e_r};
    else
      out = {adapter, adapter_outer, e_r};
  }
  return out;
}

// An end face along the ray at p: the pipe's x + gap/2 + tan max(0, r - ri - f) or the adapter's
// gap/2 + tan max(0, r - ri - m - f) - x (<= 0 on the material's side), and its derivative along d
// (the right derivative at the kink between root face and bevel).
void VGroovePipe::end_face(const Eigen::Vector3d& p, const Eigen::Vector3d& d, bool adapter,
                           double& h, double& dh) const {
  const double r2 = p.y() * p.y() + p.z() * p.z(), r = std::sqrt(r2);
  const double c1 = r > 0 ? p.z() / r : 1.0, s1 = r > 0 ? p.y() / r : 0.0;
  double gap = 0, slope = 0;
  gap_from_direction(c1, s1, gap, slope);
  const double dphi = r2 > 0 ? (p.z() * d.y() - p.y() * d.z()) / r2 : 0.0;
  const double dr = r > 0 ? (p.y() * d.y() + p.z() * d.z()) / r : 0.0;
  const double kink = ri_ + g_.root_face_mm + (adapter ? g_.mismatch_mm : 0.0);
  const bool bevel = r > kink || (r == kink && dr > 0);
  const double sign = adapter ? -1.0 : 1.0;
  h = sign * p.x() + 0.5 * gap + (bevel ? (r - kink) * tan_half_ : 0.0);
  dh = sign * d.x() + 0.5 * slope * dphi + (bevel ? tan_half_ * dr : 0.0);
}

// The first t in [t0, t1] at which a ray that is in the air at t0 enters the material. Each piece
// of the material (pipe, adapter, ring) is convex along a line when the gap is constant: the ring
// and the outer radii are quadratics, solved exactly; an end face h is found by safe Newton steps.
// With |(gap/2)''| <= kappa along the ray, h(t + s) >= h(t) + h'(t) s - kappa s^2 / 2, and a step
// to the first zero of that bound never passes a root: the first entry is found, slivers included.
bool VGroovePipe::first_entry(const Ray& ray, double t0, double t1, double& t_hit) const {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  const Eigen::Vector3d p0 = o + t0 * d;
  const double a = d.y() * d.y() + d.z() * d.z();
  const double b = 2 * (p0.y() * d.y() + p0.z() * d.z());
  const double r2 = p0.y() * p0.y() + p0.z() * p0.z();
  // The part of [t0, t1] where r <= radius.
  auto within = [&](double radius, double& lo, double& hi) {
    if (a == 0) {
      lo = t0;
      hi = t1;
      return r2 <= radius * radius;
    }
    double roots[2];
    if (detail::solve_quadratic(a, b, r2 - radius * radius, roots) < 2) return false;
    lo = std::max(t0, t0 + roots[0]);
    hi = std::min(t1, t0 + roots[1]);
    return lo <= hi;
  };
  double best = detail::kInf, lo = 0, hi = 0;
  if (within(ri_, lo, hi)) best = lo;  // the ring
  for (const bool adapter : {false, true}) {
    const double radius = adapter ? ro_ + g_.mismatch_mm : ro_;
    if (!within(radius, lo, hi)) continue;
    hi = std::min(hi, best);  // r >= ri up to here, where kappa holds
    double t = lo;
    for (int step = 0; step < kMaxNewtonSteps && t <= hi; ++step) {
      const Eigen::Vector3d p = o + t * d;
      double h = 0, dh = 0;
      end_face(p, d, adapter, h, dh);
      const double r = std::sqrt(p.y() * p.y() + p.z() * p.z());
      const double c = r - radius, dc = r > 0 ? (p.y() * d.y() + p.z() * d.z()) / r : 0.0;
      if (h <= kFaceTolerance && c <= kFaceTolerance) {
        best = t;
        break;
      }
      double s = 0;
      if (h > kFaceTolerance) s = 2 * h / (std::sqrt(dh * dh + 2 * curvature_ * h) - dh);
      if (c > kFaceTolerance) s = std::max(s, dc < 0 ? c / -dc : detail::kInf);
      t += s;
    }
  }
  if (!(best <= t1)) return false;
  t_hit = best;
  return true;
}

// Finds the first t in [t0, t1] where the material function changes sign from its sign at t0: for
// a ray that starts inside the material.
// A step is the safe |f| / L of the Lipschitz bound L, but at least kMinStep; such a longer step
// that does not cross is accepted only when its ends prove that no crossing pair hides inside it
// (|f0| + |f1| >= L * step), otherwise it is searched by halving down to kFinestSearch. A crossing
// is refined by the Illinois variant of regula falsi; within one kMinStep it may be a later
// crossing of a sliver thinner than the step.
bool VGroovePipe::march_band(const Ray& ray, double t0, double t1, double& t_hit) const {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  const double lip = lipschitz_;
  int evaluations = 0;
  auto f_at = [&](double t) {
    ++evaluations;
    return material(o + t * d);
  };
  double fa = f_at(t0);
  if (fa == 0) {
    t_hit = t0;
    return true;
  }
  const bool inside = fa < 0;
  auto crossed = [&](double f) { return inside ? f > 0 : f <= 0; };

  auto refine = [&](double a, double f_lo, double b, double f_hi) {
    int side = 0;
    while (b - a > kTolerance && evaluations < kMaxEvaluations) {
      double c = (a * f_hi - b * f_lo) / (f_hi - f_lo);
      if (!(c > a && c < b)) c = 0.5 * (a + b);
      const double fc = f_at(c);
      if (fc == 0) return c;
      if (crossed(fc)) {
        b = c;
        f_hi = fc;
        if (side == -1) f_lo *= 0.5;
        side = -1;
      } else {
        a = c;
        f_lo = fc;
        if (side == 1) f_hi *= 0.5;
        side = 1;
      }
    }
    return 0.5 * (a + b);
  };

  // A crossing between a and b, whose ends do not cross, if the bound allows one: the bracket of
  // the first one found, searched from a.
  struct Bracket {
    double a, fa, b, fb;
  };
  auto search = [&](auto&& self, double a, double f_lo, double b, double f_hi,
                    Bracket& out) -> bool {
    if (std::abs(f_lo) + std::abs(f_hi) >= lip * (b - a) || b - a < kFinestSearch ||
        evaluations >= kMaxEvaluations)
      return false;
    const double m = 0.5 * (a + b), fm = f_at(m);
    if (self(self, a, f_lo, m, fm, out)) return true;
    if (crossed(fm)) {
      out = {a, f_lo, m, fm};
      return true;
    }
    return self(self, m, fm, b, f_hi, out);
  };

  double a = t0;
  while (a < t1 && evaluations < kMaxEvaluations) {
    const double b = std::min(a + std::max(std::abs(fa) / lip, kMinStep), t1);
    const double fb = f_at(b);
    Bracket bracket{a, fa, b, fb};
    if (crossed(fb) || search(search, a, fa, b, fb, bracket)) {
      t_hit = refine(bracket.a, bracket.fa, bracket.b, bracket.fb);
      return true;
    }
    a = b;
    fa = fb;
  }
  return false;
}

Hit VGroovePipe::band_hit(const Ray& ray, double t) const {
  Hit hit;
  hit.t = t;
  hit.point = ray.origin + t * ray.direction;
  const Probe p = probe(hit.point);
  hit.surface = p.surface;
  hit.normal = detail::facing(p.gradient, ray.direction);
  return hit;
}

std::optional<Hit> VGroovePipe::intersect(const Ray& ray, double t_min, double t_max) const {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  const double length = g_.length_mm;
  double t0 = t_min, t1 = t_max;
  if (d.x() == 0) {
    if (std::abs(o.x()) > length) return std::nullopt;
  } else {
    double a = (-length - o.x()) / d.x(), b = (length - o.x()) / d.x();
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (!(t0 <= t1)) return std::nullopt;

  // The ray's pieces in x order: outer cylinder, groove band, outer cylinder.
  std::array<double, 4> cuts{t0, 0, 0, 0};
  int n = 1;
  if (d.x() != 0) {
    double a = (band_lo_ - o.x()) / d.x(), b = (band_hi_ - o.x()) / d.x();
    if (a > b) std::swap(a, b);
    if (a > t0 && a < t1) cuts[n++] = a;
    if (b > t0 && b < t1) cuts[n++] = b;
  }
  cuts[n++] = t1;

  const double start = material(o + t0 * d);
  if (start == 0) return band_hit(ray, t0);
  bool inside = start < 0;
  const double r_out = std::max(ro_, ro_ + g_.mismatch_mm);
  const double a_yz = d.y() * d.y() + d.z() * d.z();
  for (int piece = 0; piece + 1 < n; ++piece) {
    const double ta = cuts[piece], tb = cuts[piece + 1];
    const Eigen::Vector3d p = o + ta * d;
    const double b_yz = 2 * (p.y() * d.y() + p.z() * d.z());
    const double r2 = p.y() * p.y() + p.z() * p.z();
    const double x_mid = o.x() + 0.5 * (ta + tb) * d.x();
    double roots[2];
    if (x_mid < band_lo_ || x_mid > band_hi_) {  // a plain cylinder
      const bool pipe_side = x_mid < band_lo_;
      const double radius = pipe_side ? ro_ : ro_ + g_.mismatch_mm;
      const int count =
          a_yz > 0 ? detail::solve_quadratic(a_yz, b_yz, r2 - radius * radius, roots) : 0;
      for (int k = 0; k < count; ++k) {
        if (roots[k] < 0 || roots[k] > tb - ta) continue;
        Hit hit;
        hit.t = ta + roots[k];
        hit.point = p + roots[k] * d;
        hit.normal = detail::facing(Eigen::Vector3d(0, hit.point.y(), hit.point.z()), d);
        hit.surface = pipe_side ? pipe_outer : adapter_outer;
        return hit;
      }
      continue;
    }
    // The groove band, where the ray is within the outermost radius.
    double u0 = ta, u1 = tb;
    if (a_yz > 0) {
      if (detail::solve_quadratic(a_yz, b_yz, r2 - r_out * r_out, roots) < 2) continue;
      u0 = std::max(ta, ta + roots[0]);
      u1 = std::min(tb, ta + roots[1]);
      if (u0 > u1) continue;
    } else if (r2 > r_out * r_out) {
      continue;
    }
    if (u0 > ta) inside = false;  // it comes from beyond the outermost radius
    const double f0 = material(o + u0 * d);
    if (inside ? f0 > 0 : f0 <= 0) return band_hit(ray, u0);
    double t_hit = 0;
    if (inside ? march_band(ray, u0, u1, t_hit) : first_entry(ray, u0, u1, t_hit))
      return band_hit(ray, t_hit);
    if (u1 < tb) inside = false;
  }
  return std::nullopt;
}

}  // namespace seamtrack::world
