// Weld metal in the V-groove of a VGroovePipe (docs/welding.md, "Bead deposition"): the bead
// deposition model of the virtual cell, and the scene it makes (the pipe with the metal laid so
// far).
//
// The metal's top is a height field over the groove, r = R(phi, x) on a grid (0.5 deg x 0.05 mm,
// bilinear). Where metal lies, R is the top of everything (metal or the pipe's own surface, the
// larger); where none lies, R is the backing ring's radius, below every surface, so it is hidden.
// A bead of cross-section A(phi) aimed at x_b over a wetting width w flows like a liquid held by
// surface tension: its top is L + c (1 - (2 (x - x_b) / w)^2) within the width, the level L solved
// per phi so that the metal it adds above the present surface is A(phi). The walls hold it.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "seamtrack/world/v_groove_pipe.hpp"

namespace seamtrack::world {

// What a bead lays at one angle of the circumference.
struct BeadAt {
  double aim_x_mm = 0;    // the scene's x where the torch aims
  double area_mm2 = 0;    // cross-section of the metal laid (already scaled by the start ramp)
  double width_mm = 8;    // the width the bead wets
  double crown_mm = 0.3;  // its top's rise above its edges
};

class WeldMetal {
 public:
  // An empty grid over the pipe's groove band, `margin_mm` wider on each side (for a cap's
  // overhang).
  explicit WeldMetal(const VGroovePipe& pipe, double margin_mm = 6.0);

  // Lays metal at every grid angle phi (radians, [0, 2 pi)) for which `bead` returns a positive
  // area.
  void deposit(const VGroovePipe& pipe, const std::function<BeadAt(double phi)>& bead);

  // The top of the metal at (phi, x), bilinear; the backing ring's radius where there is none.
  [[nodiscard]] double top(double phi, double x) const;
  // Its derivatives along x and phi (mm per mm, mm per radian), of the bilinear cell.
  void slopes(double phi, double x, double& d_x, double& d_phi) const;
  // The surface at (phi, x): the metal's top or the pipe's profile, the larger.
  [[nodiscard]] double surface(const VGroovePipe& pipe, double phi, double x) const;
  // The metal's cross-section at the grid row nearest phi: the integral of top - pipe profile
  // where positive (mm^2).
  [[nodiscard]] double area_at(const VGroovePipe& pipe, double phi) const;
  [[nodiscard]] bool empty() const { return empty_; }
  // Whether the grid cell at (phi, x) holds metal (its row was laid on).
  [[nodiscard]] bool has_metal(double phi, double x) const { return top(phi, x) > floor_; }

  [[nodiscard]] double x_min() const { return x0_; }
  [[nodiscard]] double x_max() const { return x0_ + dx_ * (nx_ - 1); }
  [[nodiscard]] double r_max() const { return r_max_; }
  // sqrt(1 + max|dR/dx|^2 + max|dR/dphi / r_min|^2): the Lipschitz bound of r - R along a ray.
  [[nodiscard]] double lipschitz() const { return lipschitz_; }

  static constexpr double kPhiStepDeg = 0.5;
  static constexpr double kXStepMm = 0.05;

 private:
  [[nodiscard]] double at(int row, int column) const {
    return top_[std::size_t(row) * nx_ + column];
  }
  void update_bounds();

  double x0_ = 0, dx_ = kXStepMm, dphi_ = 0;
  int nx_ = 0, nphi_ = 0;
  double floor_ = 0;  // the backing ring's radius: "no metal"
  double r_min_ = 0, r_max_ = 0, lipschitz_ = 1;
  bool empty_ = true;
  std::vector<double> top_;  // nphi_ rows of nx_
};

// The pipe of a VGroovePipe scene with the weld metal laid so far. Same frame, same scan passes,
// the base's surface ids plus `weld_metal`.
class WeldedPipe final : public Scene {
 public:
  static constexpr int weld_metal = 7;  // Hit::surface of the metal

  WeldedPipe(std::shared_ptr<const VGroovePipe> pipe, WeldMetal metal);

  [[nodiscard]] std::string_view kind() const override { return "v-groove-pipe"; }
  [[nodiscard]] std::optional<Hit> intersect(const Ray& ray, double t_min,
                                             double t_max) const override;
  // The base's distance where the point is outside the metal and the metal's height-field
  // distance (|r - R| / Lipschitz bound, a lower bound) near it: within 1 um at the surface.
  [[nodiscard]] double distance(const Eigen::Vector3d& p) const override;

  [[nodiscard]] const VGroovePipe& pipe() const { return *pipe_; }
  [[nodiscard]] std::shared_ptr<const VGroovePipe> shared_pipe() const { return pipe_; }
  [[nodiscard]] const WeldMetal& metal() const { return metal_; }

 private:
  [[nodiscard]] double field(const Eigen::Vector3d& p) const;  // r - R(phi, x); > 0 outside
  [[nodiscard]] bool metal_entry(const Ray& ray, double t0, double t1, double& t_hit) const;

  std::shared_ptr<const VGroovePipe> pipe_;
  WeldMetal metal_;
};

// The pipe of a scene: the VGroovePipe itself, or a WeldedPipe's; null for other scenes.
std::shared_ptr<const VGroovePipe> pipe_of(const std::shared_ptr<const Scene>& scene);

// The height of a profile polyline (x, r) at x: the largest r of the segments spanning x (a
// vertical segment counts at its x); -inf outside.
double profile_height(const std::vector<Eigen::Vector2d>& profile, double x);

}  // namespace seamtrack::world
