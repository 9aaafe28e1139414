// Small geometric kernels shared by the scenes: quadratic roots, the ray/box slab test, distances.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace seamtrack::world::detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Real roots of a t^2 + b t + c = 0, ascending; returns how many (0, 1 or 2). A slightly negative
// discriminant (rounding, a ray that touches) counts as a double root.
inline int solve_quadratic(double a, double b, double c, double roots[2]) {
  if (a == 0) {
    if (b == 0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  double disc = b * b - 4 * a * c;
  if (disc < 0) {
    if (disc < -1e-12 * b * b) return 0;
    disc = 0;
  }
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (q == 0) {  // b == 0 and c == 0
    roots[0] = roots[1] = 0;
    return 2;
  }
  roots[0] = q / a;
  roots[1] = c / q;
  if (roots[0] > roots[1]) std::swap(roots[0], roots[1]);
  return 2;
}

// The part of a ray inside a box, clipped to [t_min, t_max], and the faces it enters and leaves by.
// A face is axis * 2 + (0 for the low side, 1 for the high side).
struct BoxSpan {
  double t_near = -kInf, t_far = kInf;  // unclipped by t_min: t_near < t_min means it starts inside
  int near_face = -1, far_face = -1;
};

inline bool ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    const Eigen::AlignedBox3d& box, double t_min, double t_max, BoxSpan& span) {
  span = BoxSpan{};
  for (int a = 0; a < 3; ++a) {
    const double lo = box.min()[a], hi = box.max()[a];
    if (d[a] == 0) {
      if (o[a] < lo || o[a] > hi) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double t0 = (lo - o[a]) * inv, t1 = (hi - o[a]) * inv;
    int f0 = 2 * a, f1 = 2 * a + 1;
    if (t0 > t1) {
      std::swap(t0, t1);
      std::swap(f0, f1);
    }
    if (t0 > span.t_near) {
      span.t_near = t0;
      span.near_face = f0;
    }
    if (t1 < span.t_far) {
      span.t_far = t1;
      span.far_face = f1;
    }
  }
  return span.t_near <= span.t_far && span.t_far >= t_min && std::max(span.t_near, t_min) <= t_max;
}

// The outward normal of a box face.
inline Eigen::Vector3d face_normal(int face) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[face / 2] = (face % 2) ? 1.0 : -1.0;
  return n;
}

// The coordinate of a box face along its axis.
inline double face_coordinate(const Eigen::AlignedBox3d& box, int face) {
  return (face % 2) ? box.max()[face / 2] : box.min()[face / 2];
}

// Unsigned distance from p to the surface of a box.
inline double box_surface_distance(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = (p - box.center()).cwiseAbs() - 0.5 * box.sizes();
  if ((q.array() > 0).any()) return q.cwiseMax(0.0).norm();
  return -q.maxCoeff();
}

// Distance from v to the interval [lo, hi] (0 inside).
inline double interval_distance(double v, double lo, double hi) {
  return v < lo ? lo - v : (v > hi ? v - hi : 0.0);
}

// Distance from p to the segment [a, b] in the plane.
inline double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                               const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// A unit normal that faces the ray's origin (against the direction).
inline Eigen::Vector3d facing(Eigen::Vector3d n, const Eigen::Vector3d& d) {
  n.normalize();
  return n.dot(d) > 0 ? Eigen::Vector3d(-n) : n;
}

}  // namespace seamtrack::world::detail
