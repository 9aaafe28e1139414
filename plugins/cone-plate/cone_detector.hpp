// Cone detection on one scan of a cone-hole reference plate (paper: "shape feature detection"):
// segment the scan into the flat top surface and the holes, fit each hole's cone for its centre,
// find the three large holes and index the grid from them, and give every indexed cone centre
// the image point (u, v) and robot pose it was seen at: one row of the observation table.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/detector.hpp"
#include "seamtrack/model.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/world/cone_plate.hpp"

namespace seamtrack::cone_plate {

struct DetectorOptions {
  double threshold_mm = 0;      // depth below the top surface that makes a hole point; 0: auto
  int min_wall_points = 20;     // fewer points on a cone's wall: not measured
  double max_fit_rms_mm = 0;    // worse cone fits are rejected; 0: auto (from the surface noise)
  double grid_tolerance = 0.3;  // largest distance of a centre from its grid node, in rasters
  double size_tolerance = 0.2;  // largest relative deviation of a fitted diameter from the file's
  // Each centre's height from the ring of top surface around its hole (true), or from the plane
  // fitted to the whole scan (false: as before session 13). Wrong parameters bend the measured
  // surface, and the plane's height at a hole moves differently with them than the hole does.
  bool ring_height = true;
};

// What became of a hole-like region of the scan.
enum class Verdict : std::uint8_t {
  indexed,         // a reference point
  partial,         // cut by the scan's edge (first or last profile, end of the laser line)
  not_a_hole,      // too large or too deep for a cone of this plate (the plate's edge, the floor)
  too_few_points,  // too little of its wall was measured
  poor_fit,        // the points do not lie on a cone of the plate's angle
  wrong_size,      // its diameter matches neither hole size of the plate file
  off_grid,        // not on a node of the grid the large holes define
  ambiguous,       // two holes on one grid node
  outside_plate,   // on a node beyond the plate file's grid
  size_mismatch,   // a large hole where the file has a regular one, or the reverse
  not_indexed,     // the scan's three large holes were not found, so nothing could be indexed
};
std::string_view to_string(Verdict verdict);

struct DetectedHole {
  Verdict verdict = Verdict::not_indexed;
  Eigen::Vector3d centre_base = Eigen::Vector3d::Zero();  // on the top surface, base frame
  double diameter_mm = 0;
  double fit_rms_mm = 0;
  int wall_points = 0;
  bool large = false;
  // Indexed holes: grid index, reference point (plate frame), and the observation.
  int i = 0, j = 0;
  double grid_offset_mm = 0;  // distance of the centre from its grid node
  Eigen::Vector3d reference_mm = Eigen::Vector3d::Zero();
  double profile = 0;         // fractional profile index where the laser plane crosses the centre
  double u_px = 0, v_px = 0;  // the centre's image point at that pose
  Pose flange_in_base = Pose::Identity();
};

struct ScanDetection {
  std::vector<DetectedHole> holes;  // every hole-like region, indexed or not
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitZ();  // top surface, toward the sensor
  Eigen::Vector3d plane_point = Eigen::Vector3d::Zero();
  double surface_sigma_mm = 0;  // robust scatter of the top surface about its plane
  double threshold_mm = 0;      // the depth threshold used
  int ring_fallbacks = 0;       // measured holes whose ring was too thin: height from the plane
  bool indexed = false;         // the three large holes were found
  std::string message;          // what was found, or why nothing could be indexed
  [[nodiscard]] int count(Verdict verdict) const;
};

// A point of a scan: profile (row) and index in it.
struct PointRef {
  int row = 0, index = 0;
};

// Points of one profile at evenly spaced indices: first, first + step, ... (count of them). A
// hole's points are runs along its profiles, its ring's every other point: a few runs per profile
// hold what would be thousands of references, so a calibration's segmentations take kilobytes
// per scan instead of megabytes of fresh memory (each new page is a page fault).
struct PointRun {
  int row = 0, first = 0, count = 0, step = 1;
};
// Appends `ref` to `runs`, extending the last run where it continues it.
void append_point(std::vector<PointRun>& runs, PointRef ref);
// The number of points in `runs`.
std::size_t point_count(const std::vector<PointRun>& runs);
// f(ref) for every point of `runs`, in order.
template <class F>
void for_each_point(const std::vector<PointRun>& runs, F&& f) {
  for (const PointRun& run : runs)
    for (int n = 0; n < run.count; ++n) f(PointRef{run.row, run.first + n * run.step});
}

// Which points of a scan formed the top surface (its fitted sample) and each hole region: what
// a re-detection with refined parameters reuses. The segmentation hardly depends on the
// parameters (they move points by micrometres, the regions' edges are millimetres away), the
// centres do.
struct Segmentation {
  std::vector<PointRef> surface;
  struct Hole {
    std::vector<PointRun> points;  // below the surface by more than the threshold
    std::vector<PointRun> ring;    // around it, on the surface: where its centre's height is
    bool touches_edge = false;
    int first_row = 0, last_row = 0;
  };
  std::vector<Hole> holes;
};

// Detects and indexes the cones of `plate` in `scan`, with the parameters `p` (the scan's own
// `parameters` are ignored). Profiles without sensor points are triangulated with `p`. With
// `segmentation`, it also keeps which points made the surface and each hole.
ScanDetection detect_cones(const world::ConePlate& plate, const Scan& scan,
                           const model::Parameters& p, const DetectorOptions& options = {},
                           Segmentation* segmentation = nullptr);

// Re-measures the same scan with other parameters on an earlier segmentation: the surface refitted
// to its points, each hole's points triangulated again (those still below the threshold), every
// cone fitted, located and indexed as by detect_cones. A few times faster: the segmentation
// (triangulating every point, the surface's RANSAC, the hole mask) is most of a detection.
ScanDetection redetect_cones(const world::ConePlate& plate, const Scan& scan,
                             const model::Parameters& p, const Segmentation& segmentation,
                             const DetectorOptions& options = {});

}  // namespace seamtrack::cone_plate
