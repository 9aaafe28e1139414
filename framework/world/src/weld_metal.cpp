#include "seamtrack/world/weld_metal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geometry.hpp"

namespace seamtrack::world {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

double wrap(double phi) {
  phi = std::fmod(phi, kTwoPi);
  return phi < 0 ? phi + kTwoPi : phi;
}

}  // namespace

double profile_height(const std::vector<Eigen::Vector2d>& profile, double x) {
  double best = -detail::kInf;
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const Eigen::Vector2d& a = profile[i];
    const Eigen::Vector2d& b = profile[i + 1];
    const double lo = std::min(a.x(), b.x()), hi = std::max(a.x(), b.x());
    if (x < lo || x > hi) continue;
    const double r =
        hi == lo ? std::max(a.y(), b.y()) : a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
    best = std::max(best, r);
  }
  return best;
}

WeldMetal::WeldMetal(const VGroovePipe& pipe, double margin_mm) {
  const double half = 0.5 * pipe.max_gap_mm() + pipe.bevel_width_mm() + margin_mm;
  x0_ = -half;
  nx_ = int(std::ceil(2 * half / dx_)) + 1;
  nphi_ = int(std::lround(360.0 / kPhiStepDeg));
  dphi_ = kTwoPi / nphi_;
  floor_ = pipe.inner_radius_mm();
  r_min_ = floor_;
  r_max_ = floor_;
  top_.assign(std::size_t(nx_) * nphi_, floor_);
}

void WeldMetal::deposit(const VGroovePipe& pipe, const std::function<BeadAt(double phi)>& bead) {
  std::vector<double> surface(nx_), added(nx_);
  for (int row = 0; row < nphi_; ++row) {
    const double phi = row * dphi_;
    const BeadAt b = bead(phi);
    if (!(b.area_mm2 > 0) || !(b.width_mm > 0)) continue;
    const std::vector<Eigen::Vector2d> profile = pipe.profile_at(phi);
    double lowest = detail::kInf, highest = -detail::kInf;
    for (int j = 0; j < nx_; ++j) {
      surface[j] = std::max(at(row, j), profile_height(profile, x0_ + j * dx_));
      lowest = std::min(lowest, surface[j]);
      highest = std::max(highest, surface[j]);
    }
    // The metal above the surface for a level L: increasing in L, so bisect.
    const auto shape = [&](double x) {
      const double u = 2 * (x - b.aim_x_mm) / b.width_mm;
      return std::abs(u) < 1 ? b.crown_mm * (1 - u * u) : -detail::kInf;
    };
    const auto laid = [&](double level) {
      double area = 0;
      for (int j = 0; j < nx_; ++j)
        area += std::max(0.0, level + shape(x0_ + j * dx_) - surface[j]);
      return area * dx_;
    };
    double lo = lowest - b.crown_mm, hi = highest + b.area_mm2 / b.width_mm + 1;
    while (laid(hi) < b.area_mm2) hi += hi - lo;
    for (int k = 0; k < 60 && hi - lo > 1e-9; ++k) {
      const double mid = 0.5 * (lo + hi);
      (laid(mid) < b.area_mm2 ? lo : hi) = mid;
    }
    const double level = 0.5 * (lo + hi);
    for (int j = 0; j < nx_; ++j) {
      // In a row with metal the top is everything's top, so neighbouring cells interpolate along
      // the surface (see the header).
      top_[std::size_t(row) * nx_ + j] = std::max(surface[j], level + shape(x0_ + j * dx_));
    }
    empty_ = false;
  }
  update_bounds();
}

void WeldMetal::update_bounds() {
  double sx = 0, sphi = 0;
  r_max_ = floor_;
  for (int row = 0; row < nphi_; ++row) {
    const int next = (row + 1) % nphi_;
    for (int j = 0; j < nx_; ++j) {
      r_max_ = std::max(r_max_, at(row, j));
      if (j + 1 < nx_) sx = std::max(sx, std::abs(at(row, j + 1) - at(row, j)) / dx_);
      sphi = std::max(sphi, std::abs(at(next, j) - at(row, j)) / dphi_);
    }
  }
  lipschitz_ = std::sqrt(1 + sx * sx + (sphi / r_min_) * (sphi / r_min_));
}

double WeldMetal::top(double phi, double x) const {
  const double fx = (x - x0_) / dx_;
  if (!(fx >= 0 && fx <= nx_ - 1)) return floor_;
  const double fp = wrap(phi) / dphi_;
  const int j = std::min(int(fx), nx_ - 2), i = int(fp) % nphi_, i1 = (i + 1) % nphi_;
  const double a = fx - j, c = fp - std::floor(fp);
  return (1 - c) * ((1 - a) * at(i, j) + a * at(i, j + 1)) +
         c * ((1 - a) * at(i1, j) + a * at(i1, j + 1));
}

void WeldMetal::slopes(double phi, double x, double& d_x, double& d_phi) const {
  d_x = d_phi = 0;
  const double fx = (x - x0_) / dx_;
  if (!(fx >= 0 && fx <= nx_ - 1)) return;
  const double fp = wrap(phi) / dphi_;
  const int j = std::min(int(fx), nx_ - 2), i = int(fp) % nphi_, i1 = (i + 1) % nphi_;
  const double a = fx - j, c = fp - std::floor(fp);
  d_x = ((1 - c) * (at(i, j + 1) - at(i, j)) + c * (at(i1, j + 1) - at(i1, j))) / dx_;
  d_phi = ((1 - a) * (at(i1, j) - at(i, j)) + a * (at(i1, j + 1) - at(i, j + 1))) / dphi_;
}

double WeldMetal::surface(const VGroovePipe& pipe, double phi, double x) const {
  return std::max(top(phi, x), profile_height(pipe.profile_at(phi), x));
}

double WeldMetal::area_at(const VGroovePipe& pipe, double phi) const {
  const int row = int(std::lround(wrap(phi) / dphi_)) % nphi_;
  const std::vector<Eigen::Vector2d> profile = pipe.profile_at(row * dphi_);
  double area = 0;
  for (int j = 0; j < nx_; ++j)
    area += std::max(0.0, at(row, j) - profile_height(profile, x0_ + j * dx_));
  return area * dx_;
}

WeldedPipe::WeldedPipe(std::shared_ptr<const VGroovePipe> pipe, WeldMetal metal)
    : Scene(pipe->name(), pipe->scan_passes()), pipe_(std::move(pipe)), metal_(std::move(metal)) {}

double WeldedPipe::field(const Eigen::Vector3d& p) const {
  return std::sqrt(p.y() * p.y() + p.z() * p.z()) - metal_.top(VGroovePipe::phi_of(p), p.x());
}

// Sphere tracing on r - R (Lipschitz bound along the ray), then bisection to 1e-7 mm.
bool WeldedPipe::metal_entry(const Ray& ray, double t0, double t1, double& t_hit) const {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  // Within the grid's x range and the metal's outermost radius.
  if (d.x() == 0) {
    if (o.x() < metal_.x_min() || o.x() > metal_.x_max()) return false;
  } else {
    double a = (metal_.x_min() - o.x()) / d.x(), b = (metal_.x_max() - o.x()) / d.x();
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  const double a_yz = d.y() * d.y() + d.z() * d.z();
  const double b_yz = 2 * (o.y() * d.y() + o.z() * d.z());
  const double c_yz = o.y() * o.y() + o.z() * o.z() - metal_.r_max() * metal_.r_max();
  double roots[2];
  if (a_yz > 0) {
    if (detail::solve_quadratic(a_yz, b_yz, c_yz, roots) < 2) return false;
    t0 = std::max(t0, roots[0]);
    t1 = std::min(t1, roots[1]);
  } else if (c_yz > 0) {
    return false;
  }
  if (!(t0 <= t1)) return false;
  const double lip = metal_.lipschitz();
  double t = t0, f = field(o + t * d);
  if (f <= 0) {
    t_hit = t0;
    return true;
  }
  while (t < t1) {
    const double step = std::max(f / lip, 1e-4);
    const double next = std::min(t + step, t1);
    const double fn = field(o + next * d);
    if (fn <= 0) {
      double lo = t, hi = next;
      while (hi - lo > 1e-7) {
        const double mid = 0.5 * (lo + hi);
        (field(o + mid * d) > 0 ? lo : hi) = mid;
      }
      t_hit = hi;
      return true;
    }
    t = next;
    f = fn;
  }
  return false;
}

std::optional<Hit> WeldedPipe::intersect(const Ray& ray, double t_min, double t_max) const {
  std::optional<Hit> base = pipe_->intersect(ray, t_min, t_max);
  if (metal_.empty()) return base;
  double t = 0;
  // The metal only where it is reached first (where its top is the pipe's own surface, the two
  // coincide and the pipe's surface is reported).
  if (!metal_entry(ray, t_min, base ? base->t : t_max, t)) return base;
  if (base && base->t - t < 1e-4) return base;  // the same point, within the grid's interpolation
  Hit hit;
  hit.t = t;
  hit.point = ray.origin + t * ray.direction;
  hit.surface = weld_metal;
  const double r = std::hypot(hit.point.y(), hit.point.z());
  const double phi = VGroovePipe::phi_of(hit.point);
  double d_x = 0, d_phi = 0;
  metal_.slopes(phi, hit.point.x(), d_x, d_phi);
  const Eigen::Vector3d e_r(0, std::sin(phi), std::cos(phi)),
      e_phi(0, std::cos(phi), -std::sin(phi));
  const Eigen::Vector3d gradient = e_r - d_x * Eigen::Vector3d::UnitX() - (d_phi / r) * e_phi;
  hit.normal = detail::facing(gradient.normalized(), ray.direction);
  return hit;
}

double WeldedPipe::distance(const Eigen::Vector3d& p) const {
  const double f = field(p);
  if (metal_.empty() || f > 0.5 || !metal_.has_metal(VGroovePipe::phi_of(p), p.x()))
    return pipe_->distance(p);
  const double to_metal = std::abs(f) / metal_.lipschitz();
  // Inside the metal the pipe's surface under it is no surface.
  return f < 0 ? to_metal : std::min(to_metal, pipe_->distance(p));
}

std::shared_ptr<const VGroovePipe> pipe_of(const std::shared_ptr<const Scene>& scene) {
  if (auto pipe = std::dynamic_pointer_cast<const VGroovePipe>(scene)) return pipe;
  if (auto welded = std::dynamic_pointer_cast<const WeldedPipe>(scene))
    return welded->shared_pipe();
  return nullptr;
}

}  // namespace seamtrack::world
