// A pipe welded to a cast adapter by a circumferential V-groove whose root gap varies around the
// circumference (paper, "Multilayer welding").
//
// Scene frame: the pipe's axis is X; the pipe is at x < 0, the adapter at x > 0, each length_mm
// long, the groove centred on x = 0. phi is the angle about X: phi = 0 at +Z, increasing toward +Y,
// so a point is (x, r sin(phi), r cos(phi)). At each phi the outer surface is a polyline in the
// (x, r) half-plane (profile_at): the pipe's outer cylinder, its bevel (half the included angle
// from the radial direction), its root face (the land at the inner wall) at x = -gap/2, the backing
// ring at the inner radius under the gap, the adapter's root face at x = +gap/2, its bevel and
// outer cylinder. The adapter's radii are the pipe's shifted outward by the mismatch (hi-lo). Only
// that outer surface exists: the far ends are open (a ray through them sees the surface from
// inside).
#pragma once

#include <memory>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/world/scene.hpp"

namespace seamtrack::world {

class VGroovePipe final : public Scene {
 public:
  // Hit::surface ids, in the order of the profile from the pipe's far end.
  enum Surface : int {
    pipe_outer = 0,
    pipe_bevel = 1,
    pipe_root_face = 2,
    backing_ring = 3,
    adapter_root_face = 4,
    adapter_bevel = 5,
    adapter_outer = 6,
  };

  // One term of the gap: amplitude_mm * cos(k * phi - phase_rad).
  struct Harmonic {
    int k = 1;
    double amplitude_mm = 0.5;
    double phase_rad = 0;
  };

  // The defaults are those of v-groove-pipe.yaml.
  struct Geometry {
    double outer_diameter_mm = 200;  // of the pipe
    double wall_mm = 10;
    double length_mm = 100;  // of the pipe and of the adapter, each from x = 0
    double included_angle_rad = 60.0 * std::numbers::pi / 180.0;  // both bevels together
    double root_face_mm = 1;
    double gap_mm = 2;  // the mean root gap
    std::vector<Harmonic> harmonics{Harmonic{}};
    double mismatch_mm = 0;  // the adapter's radii minus the pipe's

    [[nodiscard]] std::vector<GeometryProblem> problems() const;
    [[nodiscard]] Status validate() const;
  };

  // Checks the geometry and the passes; empty passes give default_scan(geometry).
  static Result<std::shared_ptr<const VGroovePipe>> create(const Geometry& geometry,
                                                           std::string name,
                                                           std::vector<ScanPass> passes = {});
  // Eight passes, one per 45 degree section (phi = 0, 45, ..., 315): 30 mm tangent to the pipe's
  // outer radius at x = 0, centred on the section, travelling toward increasing phi, up = radial,
  // 30 mm/s. The laser line then runs along X across the groove.
  static std::vector<ScanPass> default_scan(const Geometry& geometry);

  [[nodiscard]] std::string_view kind() const override { return "v-groove-pipe"; }
  [[nodiscard]] std::optional<Hit> intersect(const Ray& ray, double t_min,
                                             double t_max) const override;
  // The distance in the (x, r) half-plane of p's phi to profile_at(phi): exact where the gap is
  // constant, within (dgap/dphi / 2r)^2 of the distance otherwise (~1e-5 relative).
  [[nodiscard]] double distance(const Eigen::Vector3d& p) const override;

  // The root gap at phi (radians), and its derivative.
  [[nodiscard]] double gap_at(double phi_rad) const;
  [[nodiscard]] double gap_slope_at(double phi_rad) const;
  // The outer surface at phi as (x, r) points from the pipe's far end (-length, R) to the adapter's
  // (length, R + mismatch), groove corners included; points that coincide are given once.
  [[nodiscard]] std::vector<Eigen::Vector2d> profile_at(double phi_rad) const;
  // phi of a point: atan2(y, z).
  [[nodiscard]] static double phi_of(const Eigen::Vector3d& p);

  [[nodiscard]] const Geometry& geometry() const { return g_; }
  [[nodiscard]] double outer_radius_mm() const { return ro_; }  // the pipe's
  [[nodiscard]] double inner_radius_mm() const { return ri_; }  // the pipe's, the backing ring's
  [[nodiscard]] double adapter_outer_radius_mm() const { return ro_ + g_.mismatch_mm; }
  [[nodiscard]] double adapter_inner_radius_mm() const { return ri_ + g_.mismatch_mm; }
  [[nodiscard]] double included_angle_rad() const { return g_.included_angle_rad; }
  [[nodiscard]] double root_face_mm() const { return g_.root_face_mm; }
  [[nodiscard]] double mismatch_mm() const { return g_.mismatch_mm; }
  [[nodiscard]] double length_mm() const { return g_.length_mm; }
  // The axial width of one bevel: (wall - root face) * tan(included angle / 2).
  [[nodiscard]] double bevel_width_mm() const { return bevel_width_; }
  [[nodiscard]] double max_gap_mm() const { return max_gap_; }
  [[nodiscard]] double min_gap_mm() const { return min_gap_; }

 private:
  struct Probe;  // the material function at one point, with its active piece

  VGroovePipe(const Geometry& geometry, std::string name, std::vector<ScanPass> passes);

  void gap_from_direction(double cos_phi, double sin_phi, double& gap, double& slope) const;
  [[nodiscard]] Probe probe(const Eigen::Vector3d& p) const;
  [[nodiscard]] double material(const Eigen::Vector3d& p) const;
  void end_face(const Eigen::Vector3d& p, const Eigen::Vector3d& d, bool adapter, double& h,
                double& dh) const;
  [[nodiscard]] bool first_entry(const Ray& ray, double t0, double t1, double& t_hit) const;
  [[nodiscard]] bool march_band(const Ray& ray, double t0, double t1, double& t_hit) const;
  [[nodiscard]] Hit band_hit(const Ray& ray, double t) const;
  void profile_points(double phi, Eigen::Vector2d* out, int& n) const;

  Geometry g_;
  double ro_ = 0, ri_ = 0, tan_half_ = 0, bevel_width_ = 0;
  double min_gap_ = 0, max_gap_ = 0;
  double band_lo_ = 0, band_hi_ = 0;  // x range of the groove over all phi
  double lipschitz_ = 1;              // of material() along a unit-speed ray
  double curvature_ = 0;              // bound on |(gap/2)''| along a unit-speed ray, r >= ri
  std::vector<Eigen::Vector2d> harmonic_cs_;  // amplitude * (cos, sin)(phase) per harmonic
};

}  // namespace seamtrack::world
