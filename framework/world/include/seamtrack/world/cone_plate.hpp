// A calibration reference plate: a grid of countersink cones in a flat plate on a table (paper,
// "System calibration"; DESIGN.md "Reference plates").
//
// Plate (reference) frame: origin at the centre of the origin large hole on the top surface, +X
// toward the second large hole (x_offset raster steps along the grid's rows), +Y toward the third
// (y_offset steps along its columns), Z up out of the top surface. The top surface is z = 0, the
// body z in [-thickness, 0]; the plate's rectangle is centred on the grid's centre. Each hole is a
// cone with opening diameter d at z = 0 and radius r(z) = d/2 + z * tan(beta) (beta = half the
// included angle) down to its apex, or down to an optional pilot bore through the plate.
//
// Defects (dirt) make a plate for robustness tests: a plugged hole is flat top surface, a burr
// hole's cavity is the nominal one moved sideways. The reference (holes()) stays nominal.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "seamtrack/world/scene.hpp"

namespace seamtrack::world {

class ConePlate final : public Scene {
 public:
  // Hit::surface ids.
  enum Surface : int {
    top_face = 0,
    cone_wall = 1,
    floor_plane = 2,  // the table, z = -thickness, beyond the plate too
    side_face = 3,
    bore_wall = 4,
    bottom_face = 5,  // only seen without the floor
  };

  struct GridIndex {
    int i = 0;  // column, along X
    int j = 0;  // row, along Y
    bool operator==(const GridIndex&) const = default;
  };

  enum class Defect {
    none,
    plugged,  // filled flush with the top surface: no cavity (cone and bore) at all
    burr,     // the cavity moved by an offset in X/Y (dirt on one side moves the measured centre)
  };
  struct HoleDefect {
    GridIndex hole;
    Defect kind = Defect::plugged;
    Eigen::Vector2d offset_mm = Eigen::Vector2d::Zero();  // burr only: the cavity's displacement
  };
  // A fraction of the regular holes (never the large ones, nor those with an explicit defect),
  // drawn by the seed; half plugged (the odd one too), half burr with the offset in a random
  // direction.
  struct RandomDefects {
    double fraction = 0.05;  // of the regular holes, in [0, 0.5]
    std::uint32_t seed = 1;
    double burr_offset_mm = 0.3;
  };
  struct Defects {
    std::vector<HoleDefect> holes;        // explicit
    std::optional<RandomDefects> random;  // none: no random defects
  };

  // The nominal geometry; the defaults are the small plate of the paper (cone-plate-small.yaml).
  struct Geometry {
    Eigen::Vector2d size_mm{100, 80};  // the plate's extent along X and Y
    double thickness_mm = 15;
    double raster_mm = 4;                // hole pitch along X and Y
    Eigen::Vector2i hole_count{23, 19};  // columns (along X), rows (along Y)
    double included_angle_rad = 120.0 * std::numbers::pi / 180.0;  // of each cone: 2 * beta
    double hole_diameter_mm = 2.5;                                 // opening at z = 0
    double large_hole_diameter_mm = 4;                             // the three that fix the frame
    double bore_diameter_mm = 0;           // pilot bore through the plate below every cone; 0: none
    std::optional<GridIndex> origin_hole;  // default: the grid's centre ((count - 1) / 2)
    int x_offset = 3;                      // second large hole: origin + (x_offset, 0)
    int y_offset = 2;                      // third large hole: origin + (0, y_offset)
    bool floor = true;                     // a table plane at z = -thickness
    Defects defects;                       // none by default

    // The paper's two plates.
    static Geometry small_plate();
    static Geometry large_plate();

    [[nodiscard]] GridIndex origin() const;
    // Every defect: the explicit ones, then the random ones (row by row), deterministic for a
    // seed. Meaningful once problems() finds none.
    [[nodiscard]] std::vector<HoleDefect> resolved_defects() const;
    // Every broken rule, keyed by the file's key paths ("plate.raster_mm").
    [[nodiscard]] std::vector<GeometryProblem> problems() const;
    // ok, or one invalid_argument Error listing the problems.
    [[nodiscard]] Status validate() const;
  };

  struct ReferenceHole {
    int i = 0, j = 0;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // on the top surface, plate frame
    double diameter_mm = 0;
    bool large = false;
    Defect defect = Defect::none;
    // The centre of the cavity as made: `centre` moved by a burr's offset, else `centre`.
    Eigen::Vector3d actual_centre = Eigen::Vector3d::Zero();
  };

  // Checks the geometry and the passes; empty passes give default_scan(geometry).
  static Result<std::shared_ptr<const ConePlate>> create(const Geometry& geometry, std::string name,
                                                         std::vector<ScanPass> passes = {});
  // One pass along +X through y = 0 across the whole plate (5 mm beyond each edge), 30 mm/s.
  static std::vector<ScanPass> default_scan(const Geometry& geometry);

  [[nodiscard]] std::string_view kind() const override { return "cone-plate"; }
  [[nodiscard]] std::optional<Hit> intersect(const Ray& ray, double t_min,
                                             double t_max) const override;
  [[nodiscard]] double distance(const Eigen::Vector3d& p) const override;

  [[nodiscard]] const Geometry& geometry() const { return g_; }
  [[nodiscard]] double raster_mm() const { return g_.raster_mm; }
  [[nodiscard]] Eigen::Vector2i hole_count() const { return g_.hole_count; }
  [[nodiscard]] double hole_diameter_mm() const { return g_.hole_diameter_mm; }
  [[nodiscard]] double large_hole_diameter_mm() const { return g_.large_hole_diameter_mm; }
  [[nodiscard]] double bore_diameter_mm() const { return g_.bore_diameter_mm; }
  [[nodiscard]] double beta_rad() const { return beta_; }  // half the included angle
  [[nodiscard]] double thickness_mm() const { return g_.thickness_mm; }
  [[nodiscard]] bool has_floor() const { return g_.floor; }
  // The plate's body in the plate frame: [x, y] rectangle x [-thickness, 0].
  [[nodiscard]] const Eigen::AlignedBox3d& body() const { return body_; }
  // Depth below the top surface of a cone's apex (d/2 / tan(beta)), bore or not.
  [[nodiscard]] double apex_depth_mm(double diameter_mm) const;

  // Every hole, row by row: holes()[j * hole_count().x() + i].
  [[nodiscard]] const std::vector<ReferenceHole>& holes() const { return holes_; }
  [[nodiscard]] const ReferenceHole& hole(int i, int j) const {
    return holes_[static_cast<std::size_t>(j * g_.hole_count.x() + i)];
  }
  // The origin hole, the one on +X, the one on +Y.
  [[nodiscard]] const std::array<GridIndex, 3>& large_holes() const { return large_; }

 private:
  // One cavity shape (regular or large hole): cone from z = 0 down to z = cone_bottom, then the
  // bore.
  struct Cavity {
    double radius = 0;       // at z = 0
    double cone_bottom = 0;  // z where the cone meets the bore (the apex without a bore)
  };
  enum class Exit { hit, up, down };
  struct March {
    Exit exit = Exit::hit;
    Hit hit;
  };

  ConePlate(const Geometry& geometry, std::string name, std::vector<ScanPass> passes);

  [[nodiscard]] bool is_large(int i, int j) const;
  [[nodiscard]] const Cavity& cavity(int i, int j) const { return cavity_[is_large(i, j)]; }
  // The hole whose cavity's cross-section at height z (radius max(r(z), bore)) contains (x, y),
  // or -1. At z = 0 that is the opening, at z = -thickness the bore's exit.
  [[nodiscard]] int hole_containing(double x, double y, double z) const;
  [[nodiscard]] double cavity_radius(const Cavity& c, double z) const;
  [[nodiscard]] int nearest_cell(double v, int origin, int count) const;
  [[nodiscard]] Eigen::Vector3d wall_normal(int hole, const Eigen::Vector3d& p,
                                            const Eigen::Vector3d& d, int surface) const;
  [[nodiscard]] std::optional<Hit> plate_hit(const Ray& ray, double t_min, double t_max) const;
  [[nodiscard]] March cavity_march(int hole, const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                                   double t) const;
  [[nodiscard]] std::optional<Hit> solid_march(const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                                               double t, double t_exit, int exit_axis) const;
  [[nodiscard]] double hole_wall_distance(int hole, const Eigen::Vector3d& p, double bound) const;

  Geometry g_;
  double beta_ = 0, tan_beta_ = 0;
  double bore_radius_ = 0;
  GridIndex origin_;
  std::array<GridIndex, 3> large_{};
  std::array<Cavity, 2> cavity_{};  // [0] regular, [1] large
  Eigen::AlignedBox3d body_;
  std::vector<ReferenceHole> holes_;
};

}  // namespace seamtrack::world
