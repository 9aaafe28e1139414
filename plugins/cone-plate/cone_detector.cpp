#include "cone_detector.hpp"
#include "huge_pages.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace seamtrack::cone_plate {
namespace {

constexpr int kNoPoint = -1;
constexpr std::size_t kSurfaceStride = 32;  // the top surface is fitted to every 32nd point
// The ring of top surface around each hole that sets its centre's height: from kRingGapMm to
// kRingGapMm + kRingWidthMm beyond the rim (clear of the rim's mixed pixels, and narrowed where a
// neighbouring hole's rim is near).
constexpr double kRingGapMm = 0.2;
constexpr double kRingWidthMm = 0.4;
constexpr double kRingSpareMm = 0.3;  // ring candidates are looked for this much farther
constexpr double kRingSlackMm = 0.1;  // ring candidates kept beyond the ring, for re-detection

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// 1.4826 x the median absolute deviation from the median: sigma for Gaussian data.
double robust_sigma(const std::vector<double>& values) {
  const double m = median(values);
  std::vector<double> deviations(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) deviations[i] = std::abs(values[i] - m);
  return 1.4826 * median(std::move(deviations));
}

// The detector's large working buffers (huge_pages.hpp).
template <class T>
using Buffer = std::vector<T, HugePageAllocator<T>>;

// The scan's points in the base frame on a grid of profiles (rows) by image columns.
struct PointGrid {
  int rows = 0, cols = 0;
  Buffer<Eigen::Vector3d> points;
  Buffer<PointRef> refs;                  // per point: where in the scan it came from
  Buffer<int> cell;                       // rows x cols: index into points, or kNoPoint
  std::vector<std::pair<int, int>> span;  // per row: first and last column with a point
  Buffer<int> column;                     // per profile point, row after row: its column
  std::vector<std::size_t> row_start;     // per row: its first entry in `column`
  [[nodiscard]] int at(int r, int c) const { return cell[std::size_t(r) * std::size_t(cols) + c]; }
};

// The image column of a point: u rounded to the nearest integer (-1 for points left of the image).
int column_of(double u) {
  return u > -0.5 ? static_cast<int>(u + 0.5) : -1;
}

// Makes room for at least n elements in `v`, with a quarter to spare when it has to grow: scans
// differ by a few per cent in size, and each reallocation of a buffer this large is fresh memory.
template <class T, class A>
void reserve_spare(std::vector<T, A>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n + n / 4);
}

// A rows x cols matrix whose pixels are `buffer`'s, a thread's buffer reused from scan to scan
// (OpenCV writes its results into a matrix of the right size and type in place).
template <class T>
cv::Mat matrix_over(Buffer<T>& buffer, int rows, int cols, int type) {
  CV_Assert(CV_ELEM_SIZE(type) == sizeof(T));
  const std::size_t size = std::size_t(rows) * std::size_t(cols);
  reserve_spare(buffer, size);
  buffer.resize(size);
  return {rows, cols, type, buffer.data()};
}

// Sizes `g` for the scan, empty (its buffers are reused from call to call: a scan is some 30 MB of
// points, and fresh memory costs a page fault per 4 kB), with every point's column and each row's
// span: the first and last column the laser line reaches.
void prepare_grid(const Scan& scan, PointGrid& g) {
  g.points.clear();
  g.refs.clear();
  g.column.clear();
  g.row_start.clear();
  g.cols = 0;
  g.rows = static_cast<int>(scan.profiles.size());
  g.span.assign(std::size_t(g.rows), {std::numeric_limits<int>::max(), -1});
  std::size_t total = 0;
  for (const Profile& profile : scan.profiles) total += profile.points.size();
  reserve_spare(g.column, total);
  g.column.resize(total);
  g.row_start.resize(std::size_t(g.rows));
  int* column = g.column.data();  // written in place: a push_back per point cost as much again
  for (int r = 0; r < g.rows; ++r) {
    g.row_start[std::size_t(r)] = std::size_t(column - g.column.data());
    auto& [first, last] = g.span[std::size_t(r)];
    for (const ProfilePoint& point : scan.profiles[std::size_t(r)].points) {
      const int c = column_of(point.u);
      *column++ = c;
      if (c < 0) continue;
      first = std::min(first, c);
      last = std::max(last, c);
    }
    g.cols = std::max(g.cols, last + 1);
  }
  for (auto& [first, last] : g.span) first = std::min(first, g.cols);
  reserve_spare(g.points, total);
  reserve_spare(g.refs, total);
  reserve_spare(g.cell, std::size_t(g.rows) * std::size_t(g.cols));
  g.cell.assign(std::size_t(g.rows) * std::size_t(g.cols), kNoPoint);
}

// Adds the base-frame point of every cell that `wanted_row(row)` and `wanted(row, column)` select
// and that has none yet.
template <class WantedRow, class Wanted>
void add_points(const Scan& scan, const model::Parameters& p, PointGrid& g, WantedRow wanted_row,
                Wanted wanted) {
  const model::Triangulator model(p);
  const Pose hand_eye = model::hand_eye_pose(p);
  // Written through pointers into room made for a whole row, then trimmed: a push_back per point
  // costs more than the triangulation.
  std::size_t n = g.points.size();
  for (int r = 0; r < g.rows; ++r) {
    if (!wanted_row(r)) continue;
    const Profile& profile = scan.profiles[std::size_t(r)];
    const Pose sensor_in_base = scan.poses[std::size_t(r)].pose * hand_eye;
    const Eigen::Matrix3d rotation = sensor_in_base.linear();
    const Eigen::Vector3d translation = sensor_in_base.translation();
    int* cells = g.cell.data() + std::size_t(r) * std::size_t(g.cols);
    const int* columns = g.column.data() + g.row_start[std::size_t(r)];
    const std::size_t count = profile.points.size();
    g.points.resize(n + count);
    g.refs.resize(n + count);
    Eigen::Vector3d* points = g.points.data();
    PointRef* refs = g.refs.data();
    const ProfilePoint* in = profile.points.data();
    const Eigen::Vector3d* in_3d = profile.has_3d() ? profile.sensor_points.data() : nullptr;
    for (std::size_t k = 0; k < count; ++k) {
      const int c = columns[k];
      if (c < 0 || cells[c] != kNoPoint || !wanted(r, c)) continue;
      const Eigen::Vector3d local = in_3d ? in_3d[k] : model.sensor_point(in[k].u, in[k].v);
      if (!local.allFinite()) continue;
      cells[c] = static_cast<int>(n);
      points[n] = rotation * local + translation;
      refs[n] = {r, static_cast<int>(k)};
      ++n;
    }
    g.points.resize(n);
    g.refs.resize(n);
  }
}

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(), point = Eigen::Vector3d::Zero();
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();
  double sigma = 0;
  [[nodiscard]] double height(const Eigen::Vector3d& x) const { return normal.dot(x - point); }
  [[nodiscard]] Eigen::Vector2d in_plane(const Eigen::Vector3d& x) const {
    return {e1.dot(x - point), e2.dot(x - point)};
  }
  [[nodiscard]] Eigen::Vector3d at(const Eigen::Vector2d& q) const {
    return point + q.x() * e1 + q.y() * e2;
  }
};

// Least-squares plane through the selected points.
std::optional<Plane> fit_plane(std::span<const Eigen::Vector3d> points,
                               const std::vector<char>& keep, const Eigen::Vector3d& toward) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (keep[i]) mean += points[i], ++n;
  if (n < 3) return std::nullopt;
  mean /= double(n);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i)
    if (keep[i]) scatter += (points[i] - mean) * (points[i] - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  Plane plane;
  plane.point = mean;
  plane.normal = eigen.eigenvectors().col(0);
  if (plane.normal.dot(toward) < 0) plane.normal = -plane.normal;
  plane.e1 = eigen.eigenvectors().col(2);
  plane.e2 = plane.normal.cross(plane.e1);
  return plane;
}

// The top surface: a first guess by RANSAC, then a plane fitted to the points that stay within a
// shrinking band about it, so that the holes, the floor beyond the plate and stray points drop
// out.
std::optional<Plane> top_surface(const PointGrid& all, const Eigen::Vector3d& toward_sensor,
                                 std::size_t stride, std::vector<int>& inliers) {
  // A plane has three degrees of freedom: every `stride`th point (some 20,000) fits it as well
  // as all of them (its tilt to 1e-6 rad at the surface noise of 0.01 mm).
  struct Sample {
    std::vector<Eigen::Vector3d> points;
  } g;
  g.points.reserve(all.points.size() / stride + 1);
  for (std::size_t i = 0; i < all.points.size(); i += stride) g.points.push_back(all.points[i]);
  if (g.points.size() < 3) return std::nullopt;
  // The first guess by RANSAC on a few thousand points: planes through three of them that face
  // the sensor (within 40 deg), scored by the points within 0.3 mm. The floor beside the plate
  // can hold more points than the plate (far views see twice the plate's width), so of the
  // well-supported planes (at least a third of the best one's support) the one nearest the sensor
  // wins: the plate's top is above the floor.
  const std::size_t few_stride = std::max<std::size_t>(1, g.points.size() / 3000);
  std::vector<Eigen::Vector3d> few;
  for (std::size_t i = 0; i < g.points.size(); i += few_stride) few.push_back(g.points[i]);
  const Eigen::Vector3d up = toward_sensor.normalized();
  struct Candidate {
    Plane plane;
    int support = 0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of its inliers
  };
  std::vector<Candidate> candidates;
  std::uint64_t state = 0x9e3779b97f4a7c15ULL;  // a fixed seed: the same scan, the same plane
  auto next = [&] {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return static_cast<std::size_t>(state % few.size());
  };
  for (int trial = 0; trial < 300 && few.size() >= 3; ++trial) {
    const Eigen::Vector3d& a = few[next()];
    const Eigen::Vector3d& b = few[next()];
    const Eigen::Vector3d& c = few[next()];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    if (n.dot(up) < 0) n = -n;
    if (n.dot(up) < std::cos(40.0 * std::numbers::pi / 180)) continue;
    Candidate candidate;
    candidate.plane.normal = n;
    candidate.plane.point = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& x : few)
      if (std::abs(n.dot(x - a)) < 0.3) ++candidate.support, sum += x;
    if (candidate.support < 10) continue;
    candidate.centroid = sum / candidate.support;
    candidates.push_back(candidate);
  }
  if (candidates.empty()) return std::nullopt;
  const Candidate* best = &candidates.front();
  for (const Candidate& c : candidates)
    if (c.support > best->support) best = &c;
  // Levels along the best plane's normal, not the sensor's axis: in a tilted view a plane through
  // only the near part of the plate has its inliers' centroid nearer the sensor along the axis,
  // though it lies on the same surface (the large plate, 10 deg about X, lost a scan to one).
  const Eigen::Vector3d axis = best->plane.normal;
  auto level = [&](const Candidate& c) { return axis.dot(c.centroid); };
  const Candidate* chosen = nullptr;
  for (const Candidate& c : candidates) {
    if (3 * c.support < best->support) continue;
    // Nearer the sensor by more than 1 mm wins; on one level, the better supported.
    if (!chosen || level(c) > level(*chosen) + 1.0 ||
        (std::abs(level(c) - level(*chosen)) <= 1.0 && c.support > chosen->support))
      chosen = &c;
  }
  std::optional<Plane> plane = chosen->plane;
  std::vector<char> keep(g.points.size(), 1);
  std::vector<double> heights;
  for (std::size_t i = 0; i < g.points.size(); ++i)
    keep[i] = std::abs(plane->height(g.points[i])) < 1.0;
  for (double band : {0.5, 0.25, 0.1, 0.0, 0.0, -1.0}) {
    plane = fit_plane(g.points, keep, toward_sensor);
    if (!plane) return std::nullopt;
    heights.clear();
    for (std::size_t i = 0; i < g.points.size(); ++i)
      if (keep[i]) heights.push_back(plane->height(g.points[i]));
    plane->sigma = robust_sigma(heights);
    if (band < 0) break;  // the last fit, with the band of 4 sigma
    inliers.clear();
    const double limit = band > 0 ? band : std::max(4.0 * plane->sigma, 0.005);
    for (std::size_t i = 0; i < g.points.size(); ++i) {
      keep[i] = std::abs(plane->height(g.points[i])) < limit;
      if (keep[i]) inliers.push_back(static_cast<int>(i * stride));
    }
  }
  return plane;
}

// The plane through the surface points of an earlier segmentation, recomputed: a fit, then one
// more without the points beyond 4 sigma (as top_surface's last step).
std::optional<Plane> refit_surface(std::span<const Eigen::Vector3d> points,
                                   const Eigen::Vector3d& toward_sensor) {
  std::vector<char> keep(points.size(), 1);
  std::optional<Plane> plane;
  std::vector<double> heights;
  for (int pass = 0; pass < 2; ++pass) {
    plane = fit_plane(points, keep, toward_sensor);
    if (!plane) return std::nullopt;
    heights.clear();
    for (std::size_t i = 0; i < points.size(); ++i)
      if (keep[i]) heights.push_back(plane->height(points[i]));
    plane->sigma = robust_sigma(heights);
    const double limit = std::max(4.0 * plane->sigma, 0.005);
    for (std::size_t i = 0; i < points.size(); ++i)
      keep[i] = std::abs(plane->height(points[i])) < limit;
  }
  return plane;
}

struct Region {
  std::vector<int> point_indices;
  // Points around the hole that are on the top surface (within the threshold of the plane): the
  // candidates for the hole's own ring of surface, which sets the height of its centre.
  std::vector<int> ring_indices;
  bool touches_edge = false;
  int first_row = 0, last_row = 0;
};

// Connected regions of points below the top surface by more than the threshold (8-connected on
// the profile x column grid, after closing gaps of up to 6 cells, where a wall is hidden), each
// flagged when it reaches the first or last profile or an end of the laser line.
std::vector<Region> hole_regions(const PointGrid& g, const Plane& plane, double threshold) {
  // Each cell's verdict once: 255 below the threshold (a hole point), else 0.
  thread_local Buffer<unsigned char> below_data, mask_data;
  thread_local Buffer<int> label_data;
  cv::Mat below = matrix_over(below_data, g.rows, g.cols, CV_8U);
  cv::Mat mask = matrix_over(mask_data, g.rows, g.cols, CV_8U);
  cv::Mat labels = matrix_over(label_data, g.rows, g.cols, CV_32S);
  for (int r = 0; r < g.rows; ++r) {
    const int* cells = g.cell.data() + std::size_t(r) * std::size_t(g.cols);
    unsigned char* out = below.ptr<unsigned char>(r);
    for (int c = 0; c < g.cols; ++c)
      out[c] = cells[c] != kNoPoint && plane.height(g.points[std::size_t(cells[c])]) < -threshold
                   ? 255
                   : 0;
  }
  cv::morphologyEx(below, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  const int count = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<Region> regions(std::size_t(std::max(count - 1, 0)));
  for (auto& region : regions) region.first_row = g.rows, region.last_row = -1;
  for (int r = 0; r < g.rows; ++r) {
    const auto [first, last] = g.span[std::size_t(r)];
    const int* label_row = labels.ptr<int>(r);
    const unsigned char* is_below = below.ptr<unsigned char>(r);
    for (int c = 0; c < g.cols; ++c) {
      const int label = label_row[c];
      if (label == 0) continue;
      Region& region = regions[std::size_t(label - 1)];
      region.first_row = std::min(region.first_row, r);
      region.last_row = std::max(region.last_row, r);
      if (r == 0 || r == g.rows - 1 || c <= first + 1 || c >= last - 1) region.touches_edge = true;
      if (is_below[c]) region.point_indices.push_back(g.at(r, c));
    }
  }
  return regions;
}

// Where part of a wall is hidden from the camera (far and tilted views), one hole can fall apart
// into pieces on either side of the gap. Pieces whose centroids are closer than half a raster
// belong to one hole (neighbouring holes are a raster apart): they are merged. Regions wider than
// `max_extent` (the floor around the plate, whose centroid can be anywhere) are never merged.
std::vector<Region> merge_pieces(std::vector<Region> regions, const PointGrid& g,
                                 const Plane& plane, double raster, double max_extent) {
  const std::size_t n = regions.size();
  std::vector<Eigen::Vector2d> centroid(n, Eigen::Vector2d::Zero());
  for (std::size_t r = 0; r < n; ++r) {
    for (int k : regions[r].point_indices) centroid[r] += plane.in_plane(g.points[std::size_t(k)]);
    if (!regions[r].point_indices.empty()) centroid[r] /= double(regions[r].point_indices.size());
  }
  std::vector<char> mergeable(n, 0);
  for (std::size_t r = 0; r < n; ++r) {
    double extent = 0;
    for (int k : regions[r].point_indices)
      extent = std::max(extent, (plane.in_plane(g.points[std::size_t(k)]) - centroid[r]).norm());
    mergeable[r] = !regions[r].point_indices.empty() && extent <= max_extent;
  }
  std::vector<std::size_t> parent(n);
  for (std::size_t r = 0; r < n; ++r) parent[r] = r;
  auto root = [&](std::size_t r) {
    while (parent[r] != r) r = parent[r] = parent[parent[r]];
    return r;
  };
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      if (mergeable[a] && mergeable[b] && (centroid[a] - centroid[b]).norm() < 0.5 * raster)
        parent[root(b)] = root(a);
  std::vector<Region> merged;
  std::vector<int> slot(n, -1);
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t top = root(r);
    if (slot[top] < 0) {
      slot[top] = static_cast<int>(merged.size());
      merged.push_back(std::move(regions[r]));
      continue;
    }
    Region& into = merged[std::size_t(slot[top])];
    into.point_indices.insert(into.point_indices.end(), regions[r].point_indices.begin(),
                              regions[r].point_indices.end());
    into.touches_edge = into.touches_edge || regions[r].touches_edge;
    into.first_row = std::min(into.first_row, regions[r].first_row);
    into.last_row = std::max(into.last_row, regions[r].last_row);
  }
  return merged;
}

// The spacing of neighbouring profiles and of neighbouring columns on the surface, in mm: the
// median over a sample of cells two apart on the coarse grid (every other row and column).
Eigen::Vector2d cell_pitch(const PointGrid& g) {
  std::vector<double> along_rows, along_cols;
  const int row_step = std::max(2, (g.rows / 40) & ~1);
  for (int r = 0; r + 2 < g.rows; r += row_step)
    for (int c = 0; c + 2 < g.cols; c += 32) {
      const int k = g.at(r, c);
      if (k == kNoPoint) continue;
      if (const int kr = g.at(r + 2, c); kr != kNoPoint)
        along_rows.push_back((g.points[std::size_t(kr)] - g.points[std::size_t(k)]).norm() / 2);
      if (const int kc = g.at(r, c + 2); kc != kNoPoint)
        along_cols.push_back((g.points[std::size_t(kc)] - g.points[std::size_t(k)]).norm() / 2);
    }
  return {median(std::move(along_rows)), median(std::move(along_cols))};
}

// Each region's ring candidates: the grid's points within `margin_mm` of its bounding box (in
// profiles and columns), on the coarse cells (every other profile and column), that lie
// within the threshold of the top surface. The box, not a circle about the region's centroid: a
// hole with part of its wall hidden has its centroid off the centre. Run after merge_pieces, so
// a merged hole collects its ring once.
void collect_rings(const PointGrid& g, const Plane& plane, double threshold, double margin_mm,
                   double max_extent, std::vector<Region>& regions) {
  const Eigen::Vector2d pitch = cell_pitch(g);
  if (!(pitch.x() > 0 && pitch.y() > 0)) return;
  const int row_margin =
      static_cast<int>(std::min(std::ceil(margin_mm / pitch.x()), double(g.rows)));
  const int col_margin =
      static_cast<int>(std::min(std::ceil(margin_mm / pitch.y()), double(g.cols)));
  for (Region& region : regions) {
    if (region.point_indices.empty() || region.touches_edge) continue;
    int first_col = g.cols, last_col = -1;
    Eigen::Vector2d low = Eigen::Vector2d::Constant(1e300), high = -low;
    for (int k : region.point_indices) {
      const PointRef ref = g.refs[std::size_t(k)];
      const int c = g.column[g.row_start[std::size_t(ref.row)] + std::size_t(ref.index)];
      first_col = std::min(first_col, c), last_col = std::max(last_col, c);
      const Eigen::Vector2d q = plane.in_plane(g.points[std::size_t(k)]);
      low = low.cwiseMin(q), high = high.cwiseMax(q);
    }
    if ((high - low).maxCoeff() > 2 * max_extent) continue;  // not a hole: the floor, the edge
    const int r0 = std::max(region.first_row - row_margin, 0);
    const int r1 = std::min(region.last_row + row_margin, g.rows - 1);
    const int c0 = std::max(first_col - col_margin, 0);
    const int c1 = std::min(last_col + col_margin, g.cols - 1);
    for (int r = r0 + (r0 & 1); r <= r1; r += 2)
      for (int c = c0 + (c0 & 1); c <= c1; c += 2)
        if (const int k = g.at(r, c);
            k != kNoPoint && std::abs(plane.height(g.points[std::size_t(k)])) <= threshold)
          region.ring_indices.push_back(k);
  }
}

// The height above `plane`, at the hole's centre `c`, of the top surface in the ring between
// `inner` and `outer` mm from it: a plane fitted to the ring's points, once more without those
// beyond 3 rms. The hole's reference point is on the surface around it, and that surface is only
// flat when the parameters are right: the height of a plane fitted to the whole scan there moves
// differently with the parameters than the hole's own points do. Nothing for a ring of fewer
// than 12 points.
std::optional<double> ring_height(const Plane& plane, std::span<const Eigen::Vector3d> points,
                                  const std::vector<int>& ring, const Eigen::Vector2d& c,
                                  double inner, double outer) {
  std::vector<Eigen::Vector3d> rows;  // (x, y, height), x and y from the centre
  rows.reserve(ring.size());
  for (int k : ring) {
    const Eigen::Vector3d& x = points[std::size_t(k)];
    const Eigen::Vector2d q = plane.in_plane(x) - c;
    const double distance = q.norm();
    if (distance >= inner && distance <= outer) rows.emplace_back(q.x(), q.y(), plane.height(x));
  }
  std::vector<char> use(rows.size(), 1);
  Eigen::Vector3d abc = Eigen::Vector3d::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (!use[i]) continue;
      const Eigen::Vector3d a(1, rows[i].x(), rows[i].y());
      normal += a * a.transpose();
      rhs += a * rows[i].z();
      ++n;
    }
    if (n < 12) return std::nullopt;
    abc = normal.ldlt().solve(rhs);
    if (!abc.allFinite()) return std::nullopt;
    double sum = 0;
    std::vector<double> e(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      e[i] = rows[i].z() - abc.dot(Eigen::Vector3d(1, rows[i].x(), rows[i].y()));
      if (use[i]) sum += e[i] * e[i];
    }
    if (pass == 1) break;
    const double limit = std::max(3.0 * std::sqrt(sum / n), 1e-4);
    for (std::size_t i = 0; i < rows.size(); ++i) use[i] = std::abs(e[i]) <= limit;
  }
  return abc.x();
}

struct ConeFit {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0;  // at the top surface
  double rms = 0;
  int points = 0;
};

// A cone of known half-angle beta with its axis along the surface normal: a wall point at plane
// position q and depth d below the surface lies at |q - c| = r - d tan(beta). Gauss-Newton for
// the centre c and the opening radius r, then once more without the points beyond 3 rms.
std::optional<ConeFit> fit_cone(const std::vector<Eigen::Vector2d>& q, const std::vector<double>& d,
                                double tan_beta, double radius_guess) {
  if (q.size() < 6) return std::nullopt;
  ConeFit fit;
  double weight = 0;
  for (std::size_t i = 0; i < q.size(); ++i) fit.centre += d[i] * q[i], weight += d[i];
  if (weight <= 0) return std::nullopt;
  fit.centre /= weight;
  fit.radius = radius_guess;
  std::vector<char> use(q.size(), 1);
  for (int round = 0; round < 2; ++round) {
    for (int iteration = 0; iteration < 12; ++iteration) {
      // The normal equations' six distinct sums, in scalars (Eigen's 3 x 3 outer product per
      // point cost twice the time); the Jacobian row is (-ox / |o|, -oy / |o|, -1).
      double xx = 0, xy = 0, yy = 0, sx = 0, sy = 0, count = 0, ex = 0, ey = 0, e1 = 0;
      for (std::size_t i = 0; i < q.size(); ++i) {
        if (!use[i]) continue;
        const double ox = q[i].x() - fit.centre.x(), oy = q[i].y() - fit.centre.y();
        const double distance = std::sqrt(ox * ox + oy * oy);
        if (distance < 1e-6) continue;
        const double e = distance - fit.radius + d[i] * tan_beta;
        const double jx = -ox / distance, jy = -oy / distance;
        xx += jx * jx, xy += jx * jy, yy += jy * jy;
        sx -= jx, sy -= jy, count += 1;
        ex -= jx * e, ey -= jy * e, e1 += e;
      }
      Eigen::Matrix3d normal;
      normal << xx, xy, sx, xy, yy, sy, sx, sy, count;
      const Eigen::Vector3d step = normal.ldlt().solve(Eigen::Vector3d(ex, ey, e1));
      if (!step.allFinite()) return std::nullopt;
      fit.centre += step.head<2>();
      fit.radius += step.z();
      if (step.norm() < 1e-7) break;
    }
    double sum = 0;
    int n = 0;
    std::vector<double> residuals(q.size());
    for (std::size_t i = 0; i < q.size(); ++i) {
      residuals[i] = (q[i] - fit.centre).norm() - fit.radius + d[i] * tan_beta;
      if (use[i]) sum += residuals[i] * residuals[i], ++n;
    }
    fit.rms = std::sqrt(sum / std::max(n, 1));
    fit.points = n;
    if (round == 0)
      for (std::size_t i = 0; i < q.size(); ++i)
        use[i] = std::abs(residuals[i]) <= std::max(3.0 * fit.rms, 1e-3);
  }
  return fit;
}

// Where the laser plane (X_S = 0) crossed a base-frame point: the fractional profile index, the
// interpolated flange pose there, and the point's image position through the inverse model.
bool locate_in_scan(const Scan& scan, const model::Parameters& p, const Pose& hand_eye,
                    int first_row, int last_row, DetectedHole& hole) {
  const int rows = static_cast<int>(scan.poses.size());
  auto x_at = [&](int r) {
    return ((scan.poses[std::size_t(r)].pose * hand_eye).inverse() * hole.centre_base).x();
  };
  const int from = std::max(first_row - 3, 0), to = std::min(last_row + 3, rows - 1);
  for (int r = from; r < to; ++r) {
    const double x0 = x_at(r), x1 = x_at(r + 1);
    if ((x0 > 0) == (x1 > 0) && x0 != 0) continue;
    const double s = x0 / (x0 - x1);
    hole.profile = r + s;
    hole.flange_in_base =
        interpolate(scan.poses[std::size_t(r)].pose, scan.poses[std::size_t(r + 1)].pose, s);
    Eigen::Vector3d local = (hole.flange_in_base * hand_eye).inverse() * hole.centre_base;
    local.x() = 0;  // on the laser plane (the interpolation leaves nanometres)
    const auto image = model::image_point(p, local);
    if (!image) return false;
    hole.u_px = image->x();
    hole.v_px = image->y();
    return true;
  }
  return false;
}

struct LargeTriple {
  int origin = -1, x = -1, y = -1;
};

// The origin, +X and +Y large holes: the pair at x_offset rasters and the pair at y_offset
// rasters that share a hole, at a right angle.
std::optional<LargeTriple> find_large_triple(const std::vector<DetectedHole>& holes,
                                             const std::vector<int>& large,
                                             const world::ConePlate& plate) {
  const double raster = plate.raster_mm();
  const double dx = plate.geometry().x_offset * raster, dy = plate.geometry().y_offset * raster;
  std::optional<LargeTriple> best;
  double best_score = 1e9;
  for (int o : large)
    for (int a : large)
      for (int b : large) {
        if (o == a || o == b || a == b) continue;
        const Eigen::Vector3d va =
            holes[std::size_t(a)].centre_base - holes[std::size_t(o)].centre_base;
        const Eigen::Vector3d vb =
            holes[std::size_t(b)].centre_base - holes[std::size_t(o)].centre_base;
        const double ea = std::abs(va.norm() / dx - 1), eb = std::abs(vb.norm() / dy - 1);
        const double cosine = std::abs(va.normalized().dot(vb.normalized()));
        if (ea > 0.1 || eb > 0.1 || cosine > 0.1) continue;
        const double score = ea + eb + cosine;
        if (score < best_score) best_score = score, best = LargeTriple{o, a, b};
      }
  return best;
}

}  // namespace

std::string_view to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::indexed:
      return "indexed";
    case Verdict::partial:
      return "partial";
    case Verdict::not_a_hole:
      return "not a hole";
    case Verdict::too_few_points:
      return "too few points";
    case Verdict::poor_fit:
      return "poor fit";
    case Verdict::wrong_size:
      return "wrong size";
    case Verdict::off_grid:
      return "off the grid";
    case Verdict::ambiguous:
      return "ambiguous";
    case Verdict::outside_plate:
      return "outside the plate";
    case Verdict::size_mismatch:
      return "size does not match the plate file";
    case Verdict::not_indexed:
      return "not indexed";
  }
  return "?";
}

int ScanDetection::count(Verdict verdict) const {
  return static_cast<int>(std::count_if(holes.begin(), holes.end(),
                                        [&](const auto& h) { return h.verdict == verdict; }));
}

namespace {

// The depth threshold and fit limit for a surface of this noise (options override them).
struct Limits {
  double threshold_mm = 0, max_rms_mm = 0;
};
Limits limits_for(const world::ConePlate& plate, const Plane& plane,
                  const DetectorOptions& options) {
  const double tan_beta = std::tan(plate.beta_rad());
  const double small_depth =
      (plate.hole_diameter_mm() / 2 - plate.bore_diameter_mm() / 2) / tan_beta;
  return {options.threshold_mm > 0 ? options.threshold_mm
                                   : std::clamp(6.0 * plane.sigma, 0.03, 0.3 * small_depth),
          options.max_fit_rms_mm > 0 ? options.max_fit_rms_mm : std::max(4.0 * plane.sigma, 0.02)};
}

bool usable(const Scan& scan, ScanDetection& result) {
  if (!scan.profiles.empty() && scan.poses.size() == scan.profiles.size()) return true;
  result.message = scan.profiles.empty() ? "the scan has no profiles"
                                         : "the scan has no robot pose for every profile";
  return false;
}

// The sensor looks along +Z_S: the surface normal toward the sensor is -Z_S.
Eigen::Vector3d toward_sensor(const Scan& scan, const Pose& hand_eye) {
  return -(scan.poses.front().pose * hand_eye).linear().col(2);
}

// Every hole region measured (cone fit, size, where the laser crossed it), then the grid indexed
// from the three large holes: the part of a detection that depends on the parameters only
// through the points.
void measure_and_index(const world::ConePlate& plate, const Scan& scan, const model::Parameters& p,
                       const DetectorOptions& options, std::span<const Eigen::Vector3d> points,
                       const Plane& surface, std::vector<Region>& regions, ScanDetection& result) {
  const Plane* plane = &surface;
  const Pose hand_eye = model::hand_eye_pose(p);
  result.plane_normal = plane->normal;
  result.plane_point = plane->point;
  result.surface_sigma_mm = plane->sigma;
  const double tan_beta = std::tan(plate.beta_rad());
  const double small_radius = plate.hole_diameter_mm() / 2;
  const double large_radius = plate.large_hole_diameter_mm() / 2;
  const double bore_radius = plate.bore_diameter_mm() / 2;
  const double small_depth = (small_radius - bore_radius) / tan_beta;
  const auto [threshold, max_rms] = limits_for(plate, surface, options);
  result.threshold_mm = threshold;
  std::vector<int> large;
  for (Region& region : regions) {
    if (region.point_indices.size() < 4) continue;  // a speck of noise, not worth a verdict
    DetectedHole hole;
    std::vector<Eigen::Vector2d> q;
    std::vector<double> d;
    q.reserve(region.point_indices.size());
    d.reserve(region.point_indices.size());
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int k : region.point_indices) {
      const Eigen::Vector3d& x = points[std::size_t(k)];
      q.push_back(plane->in_plane(x));
      d.push_back(-plane->height(x));
      mean += q.back();
    }
    mean /= double(q.size());
    double extent = 0, deepest = 0;
    for (std::size_t i = 0; i < q.size(); ++i)
      extent = std::max(extent, (q[i] - mean).norm()), deepest = std::max(deepest, d[i]);
    hole.centre_base = plane->at(mean);
    if (extent > 1.5 * large_radius || deepest > 1.5 * large_radius / tan_beta + 1.0) {
      hole.verdict = Verdict::not_a_hole;
      result.holes.push_back(hole);
      continue;
    }
    if (region.touches_edge) {
      hole.verdict = Verdict::partial;
      result.holes.push_back(hole);
      continue;
    }
    // Fit with the points above the regular cone's bottom first, classify, then refit with the
    // depth range of its class (the bore's wall below the cone is not on the cone).
    auto fit_within = [&](double max_depth, double radius_guess) {
      std::vector<Eigen::Vector2d> qs;
      std::vector<double> ds;
      for (std::size_t i = 0; i < q.size(); ++i)
        if (d[i] <= max_depth) qs.push_back(q[i]), ds.push_back(d[i]);
      return fit_cone(qs, ds, tan_beta, radius_guess);
    };
    auto fit = fit_within(0.95 * small_depth, small_radius);
    if (fit) {
      hole.large = std::abs(fit->radius - large_radius) < std::abs(fit->radius - small_radius);
      if (hole.large)
        fit = fit_within(0.95 * (large_radius - bore_radius) / tan_beta, large_radius);
    }
    if (!fit || fit->points < options.min_wall_points) {
      hole.verdict = Verdict::too_few_points;
      hole.wall_points = fit ? fit->points : 0;
      result.holes.push_back(hole);
      continue;
    }
    hole.centre_base = plane->at(fit->centre);
    {
      // The ring: clear of the rim's mixed pixels (beyond the nominal or the fitted rim, whichever
      // is wider), and as clear of a neighbouring hole's rim: a regular hole's neighbour may be
      // large, a large hole's are regular (the plate file's large holes are rasters apart).
      const double r = std::max(hole.large ? large_radius : small_radius, fit->radius);
      const double other = hole.large ? small_radius : large_radius;
      const double inner = r + kRingGapMm;
      const double outer = std::min(inner + kRingWidthMm, plate.raster_mm() - other - kRingGapMm);
      // Kept for the re-detection: the ring and a slack about it, for the centre to move in.
      std::erase_if(region.ring_indices, [&](int k) {
        const double distance = (plane->in_plane(points[std::size_t(k)]) - fit->centre).norm();
        return distance < inner - kRingSlackMm || distance > outer + kRingSlackMm;
      });
      if (options.ring_height) {
        const auto h = outer > inner + 0.1 ? ring_height(*plane, points, region.ring_indices,
                                                         fit->centre, inner, outer)
                                           : std::nullopt;
        if (h)
          hole.centre_base += *h * plane->normal;
        else
          ++result.ring_fallbacks;  // the whole scan's plane, as without the option
      }
    }
    hole.diameter_mm = 2 * fit->radius;
    hole.fit_rms_mm = fit->rms;
    hole.wall_points = fit->points;
    const double nominal = hole.large ? large_radius : small_radius;
    if (fit->rms > max_rms) {
      hole.verdict = Verdict::poor_fit;
    } else if (std::abs(fit->radius / nominal - 1) > options.size_tolerance) {
      hole.verdict = Verdict::wrong_size;
    } else if (!locate_in_scan(scan, p, hand_eye, region.first_row, region.last_row, hole)) {
      hole.verdict = Verdict::partial;
    } else {
      hole.verdict = Verdict::not_indexed;
      if (hole.large) large.push_back(static_cast<int>(result.holes.size()));
    }
    result.holes.push_back(hole);
  }

  const auto triple = find_large_triple(result.holes, large, plate);
  const int measured = result.count(Verdict::not_indexed);
  auto rejections = [&] {
    std::string text;
    for (Verdict v : {Verdict::partial, Verdict::not_a_hole, Verdict::too_few_points,
                      Verdict::poor_fit, Verdict::wrong_size, Verdict::off_grid, Verdict::ambiguous,
                      Verdict::outside_plate, Verdict::size_mismatch})
      if (const int n = result.count(v)) text += fmt::format(", {} {}", n, to_string(v));
    return text;
  };
  if (!triple) {
    result.message = fmt::format(
        "{} cones measured{}, but the three large holes (an L of {} and {} rasters) were not found "
        "among the {} large ones: nothing indexed (surface sigma {:.4f} mm, threshold {:.3f} mm)",
        measured, rejections(), plate.geometry().x_offset, plate.geometry().y_offset, large.size(),
        plane->sigma, threshold);
    return;
  }
  // The grid: origin, X toward the second large hole, Y toward the third (right-handed with the
  // normal toward the sensor), each scaled by the measured spacing of the large holes.
  const Eigen::Vector3d origin = result.holes[std::size_t(triple->origin)].centre_base;
  const Eigen::Vector3d to_x = result.holes[std::size_t(triple->x)].centre_base - origin;
  const Eigen::Vector3d to_y = result.holes[std::size_t(triple->y)].centre_base - origin;
  const Eigen::Vector3d x_axis = (to_x - to_x.dot(plane->normal) * plane->normal).normalized();
  const Eigen::Vector3d y_axis = plane->normal.cross(x_axis);
  if (to_y.dot(y_axis) < 0) {
    result.message =
        "the large holes are mirrored (the third is on -Y): check the plate file's x_offset and "
        "y_offset, or the sensor's hand-eye orientation";
    return;
  }
  const double raster = plate.raster_mm();
  const double x_pitch = x_axis.dot(to_x) / plate.geometry().x_offset;
  const double y_pitch = y_axis.dot(to_y) / plate.geometry().y_offset;
  const world::ConePlate::GridIndex o = plate.geometry().origin();
  const Eigen::Vector2i count = plate.hole_count();
  std::vector<int> owner(std::size_t(count.x() * count.y()), -1);
  for (std::size_t h = 0; h < result.holes.size(); ++h) {
    DetectedHole& hole = result.holes[h];
    if (hole.verdict != Verdict::not_indexed) continue;
    const Eigen::Vector3d rel = hole.centre_base - origin;
    const double gx = x_axis.dot(rel) / x_pitch, gy = y_axis.dot(rel) / y_pitch;
    const int di = static_cast<int>(std::lround(gx)), dj = static_cast<int>(std::lround(gy));
    hole.grid_offset_mm = std::hypot(gx - di, gy - dj) * raster;
    hole.i = o.i + di;
    hole.j = o.j + dj;
    if (hole.grid_offset_mm > options.grid_tolerance * raster) {
      hole.verdict = Verdict::off_grid;
    } else if (hole.i < 0 || hole.j < 0 || hole.i >= count.x() || hole.j >= count.y()) {
      hole.verdict = Verdict::outside_plate;
    } else {
      const world::ConePlate::ReferenceHole& reference = plate.hole(hole.i, hole.j);
      if (reference.large != hole.large) {
        hole.verdict = Verdict::size_mismatch;
        continue;
      }
      hole.reference_mm = reference.centre;
      int& slot = owner[std::size_t(hole.j * count.x() + hole.i)];
      if (slot >= 0) {
        result.holes[std::size_t(slot)].verdict = Verdict::ambiguous;
        hole.verdict = Verdict::ambiguous;
      } else {
        slot = static_cast<int>(h);
        hole.verdict = Verdict::indexed;
      }
    }
  }
  result.indexed = true;
  result.message =
      fmt::format("{} cones indexed{}; surface sigma {:.4f} mm, threshold {:.3f} mm",
                  result.count(Verdict::indexed), rejections(), plane->sigma, threshold);
  if (result.ring_fallbacks)
    result.message += fmt::format(
        "; {} measured holes with too little surface around the rim: their height from the "
        "scan's plane",
        result.ring_fallbacks);
}

}  // namespace

void append_point(std::vector<PointRun>& runs, PointRef ref) {
  if (!runs.empty() && runs.back().row == ref.row) {
    PointRun& last = runs.back();
    if (last.count == 1 && ref.index > last.first) {
      last.step = ref.index - last.first;
      last.count = 2;
      return;
    }
    if (ref.index == last.first + last.count * last.step) {
      ++last.count;
      return;
    }
  }
  runs.push_back({ref.row, ref.index, 1, 1});
}

std::size_t point_count(const std::vector<PointRun>& runs) {
  std::size_t n = 0;
  for (const PointRun& run : runs) n += std::size_t(run.count);
  return n;
}

ScanDetection detect_cones(const world::ConePlate& plate, const Scan& scan,
                           const model::Parameters& p, const DetectorOptions& options,
                           Segmentation* segmentation) {
  ScanDetection result;
  if (!usable(scan, result)) return result;
  // First a quarter of the points (every other profile and column): enough for the top surface
  // and to see where the holes are. Then every point in and around the holes.
  thread_local PointGrid grid;
  prepare_grid(scan, grid);
  add_points(
      scan, p, grid, [](int r) { return r % 2 == 0; }, [](int, int c) { return c % 2 == 0; });
  std::vector<int> surface_points;
  const auto plane = top_surface(grid, toward_sensor(scan, model::hand_eye_pose(p)),
                                 kSurfaceStride / 4, surface_points);
  if (!plane || grid.points.size() < 25) {
    result.message =
        fmt::format("only {} points: the plate is not in view", 4 * grid.points.size());
    return result;
  }
  const double threshold = limits_for(plate, *plane, options).threshold_mm;
  const int coarse_rows = (grid.rows + 1) / 2, coarse_cols = (grid.cols + 1) / 2;
  cv::Mat near_hole(coarse_rows, coarse_cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < grid.rows; r += 2)
    for (int c = 0; c < grid.cols; c += 2)
      if (const int k = grid.at(r, c);
          k != kNoPoint && plane->height(grid.points[std::size_t(k)]) < -threshold)
        near_hole.at<unsigned char>(r / 2, c / 2) = 1;
  // Two coarse cells of margin: a wall point between two sampled cells is never missed.
  cv::dilate(near_hole, near_hole, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  std::vector<char> row_near_hole(static_cast<std::size_t>(coarse_rows));
  for (int r = 0; r < coarse_rows; ++r)
    row_near_hole[std::size_t(r)] = cv::countNonZero(near_hole.row(r)) > 0;
  add_points(
      scan, p, grid, [&](int r) { return row_near_hole[std::size_t(r / 2)] != 0; },
      [&](int r, int c) { return near_hole.at<unsigned char>(r / 2, c / 2) != 0; });
  const double large_radius = plate.large_hole_diameter_mm() / 2;
  std::vector<Region> regions = merge_pieces(hole_regions(grid, *plane, threshold), grid, *plane,
                                             plate.raster_mm(), 1.5 * large_radius);
  // The region ends where the wall is the threshold deep, inside the rim; the ring reaches beyond.
  const double ring_margin = threshold * std::tan(plate.beta_rad()) + kRingGapMm + kRingWidthMm +
                             kRingSlackMm + kRingSpareMm;
  if (options.ring_height)
    collect_rings(grid, *plane, threshold, ring_margin, 1.5 * large_radius, regions);
  measure_and_index(plate, scan, p, options, grid.points, *plane, regions, result);
  if (segmentation) {
    segmentation->surface.clear();
    for (int k : surface_points) segmentation->surface.push_back(grid.refs[std::size_t(k)]);
    segmentation->holes.clear();
    for (const Region& region : regions) {
      Segmentation::Hole& hole = segmentation->holes.emplace_back();
      hole.touches_edge = region.touches_edge;
      hole.first_row = region.first_row;
      hole.last_row = region.last_row;
      for (int k : region.point_indices) append_point(hole.points, grid.refs[std::size_t(k)]);
      for (int k : region.ring_indices) append_point(hole.ring, grid.refs[std::size_t(k)]);
    }
  }
  return result;
}

ScanDetection redetect_cones(const world::ConePlate& plate, const Scan& scan,
                             const model::Parameters& p, const Segmentation& segmentation,
                             const DetectorOptions& options) {
  ScanDetection result;
  if (!usable(scan, result)) return result;
  const model::Triangulator model(p);
  const Pose hand_eye = model::hand_eye_pose(p);
  // Each profile's sensor pose as a rotation and a translation (Eigen's Transform * vector goes
  // through the homogeneous form).
  struct Rigid {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation;
  };
  std::vector<Rigid> sensor_in_base(scan.poses.size());
  for (std::size_t r = 0; r < scan.poses.size(); ++r) {
    const Pose pose = scan.poses[r].pose * hand_eye;
    sensor_in_base[r] = {pose.linear(), pose.translation()};
  }
  auto point_of = [&](PointRef ref) -> Eigen::Vector3d {
    const Profile& profile = scan.profiles[std::size_t(ref.row)];
    const auto k = std::size_t(ref.index);
    const Eigen::Vector3d local =
        profile.has_3d() ? profile.sensor_points[k]
                         : model.sensor_point(profile.points[k].u, profile.points[k].v);
    const Rigid& to_base = sensor_in_base[std::size_t(ref.row)];
    return to_base.rotation * local + to_base.translation;
  };
  std::size_t hole_points = 0;
  for (const Segmentation::Hole& hole : segmentation.holes)
    hole_points += point_count(hole.points) + point_count(hole.ring);
  thread_local Buffer<Eigen::Vector3d> points;
  points.clear();
  reserve_spare(points, std::max(segmentation.surface.size(), hole_points));
  for (PointRef ref : segmentation.surface) points.push_back(point_of(ref));
  const auto plane = refit_surface(points, toward_sensor(scan, hand_eye));
  if (!plane) {
    result.message = "the surface of the earlier segmentation has too few points";
    return result;
  }
  // The holes' points again: those still below the threshold of the refitted surface.
  const double threshold = limits_for(plate, *plane, options).threshold_mm;
  points.clear();
  std::vector<Region> regions;
  regions.reserve(segmentation.holes.size());
  for (const Segmentation::Hole& hole : segmentation.holes) {
    Region& region = regions.emplace_back();
    region.touches_edge = hole.touches_edge;
    region.first_row = hole.first_row;
    region.last_row = hole.last_row;
    for_each_point(hole.points, [&](PointRef ref) {
      const Eigen::Vector3d x = point_of(ref);
      if (!x.allFinite() || plane->height(x) >= -threshold) return;
      region.point_indices.push_back(static_cast<int>(points.size()));
      points.push_back(x);
    });
    for_each_point(hole.ring, [&](PointRef ref) {
      const Eigen::Vector3d x = point_of(ref);
      if (!x.allFinite() || std::abs(plane->height(x)) > threshold) return;
      region.ring_indices.push_back(static_cast<int>(points.size()));
      points.push_back(x);
    });
  }
  measure_and_index(plate, scan, p, options, points, *plane, regions, result);
  return result;
}

}  // namespace seamtrack::cone_plate
