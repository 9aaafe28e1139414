// A lap joint of two equal sheets on a table (paper, "Lap-seam edge validation").
//
// Scene frame: the upper sheet's edge runs along +X at y = 0 from x = 0 to the sheets' length.
// Lower sheet: x in [0, length], y in [-overlap, width - overlap], z in [-t, 0]. Upper sheet:
// x in [0, length], y in [-width, 0], z in [gap, gap + t]. The table is the plane z = -t.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "seamtrack/world/scene.hpp"

namespace seamtrack::world {

class LapJoint final : public Scene {
 public:
  // Hit::surface ids.
  enum Surface : int {
    upper_top = 0,   // z = gap + t
    upper_edge = 1,  // the upper sheet's edge face, y = 0
    lower_top = 2,   // z = 0
    floor_plane = 3,
    other_face = 4,  // the other sides and bottoms of the sheets
  };

  // The defaults are the paper's sheets (lap-joint.yaml).
  struct Geometry {
    Eigen::Vector2d sheet_size_mm{300, 100};  // length along X (the edge), width along Y
    double thickness_mm = 2;
    double overlap_mm = 40;  // how far the lower sheet reaches under the upper one
    double gap_mm = 0;       // between the sheets
    bool floor = true;       // a table plane at z = -thickness

    [[nodiscard]] std::vector<GeometryProblem> problems() const;
    [[nodiscard]] Status validate() const;
  };

  // Checks the geometry and the passes; empty passes give default_scan(geometry).
  static Result<std::shared_ptr<const LapJoint>> create(const Geometry& geometry, std::string name,
                                                        std::vector<ScanPass> passes = {});
  // One pass along +X over the edge (y = 0, z = gap + t) from x = 10 mm to length - 10 mm, 30 mm/s.
  static std::vector<ScanPass> default_scan(const Geometry& geometry);

  [[nodiscard]] std::string_view kind() const override { return "lap-joint"; }
  [[nodiscard]] std::optional<Hit> intersect(const Ray& ray, double t_min,
                                             double t_max) const override;
  [[nodiscard]] double distance(const Eigen::Vector3d& p) const override;

  [[nodiscard]] const Geometry& geometry() const { return g_; }
  [[nodiscard]] double thickness_mm() const { return g_.thickness_mm; }
  [[nodiscard]] double gap_mm() const { return g_.gap_mm; }
  [[nodiscard]] double overlap_mm() const { return g_.overlap_mm; }
  [[nodiscard]] double length_mm() const { return g_.sheet_size_mm.x(); }
  // The upper sheet's top corner at the edge, (x, 0, gap + t), and the root of the seam on the
  // lower sheet below it, (x, 0, 0).
  [[nodiscard]] Eigen::Vector3d edge_top(double x) const {
    return {x, 0, g_.gap_mm + g_.thickness_mm};
  }
  [[nodiscard]] Eigen::Vector3d edge_root(double x) const { return {x, 0, 0}; }
  [[nodiscard]] const Eigen::AlignedBox3d& lower_sheet() const { return lower_; }
  [[nodiscard]] const Eigen::AlignedBox3d& upper_sheet() const { return upper_; }

 private:
  LapJoint(const Geometry& geometry, std::string name, std::vector<ScanPass> passes);

  Geometry g_;
  Eigen::AlignedBox3d lower_, upper_;
};

}  // namespace seamtrack::world
