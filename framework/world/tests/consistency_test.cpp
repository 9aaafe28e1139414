// intersect() and distance() agree: for thousands of random rays per scene every hit lies on the
// surface, its normal faces the ray, and it is the first point where the ray meets the surface
// (checked by sphere tracing distance(), an independent path).
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "seamtrack/world/cone_plate.hpp"
#include "seamtrack/world/lap_joint.hpp"
#include "seamtrack/world/scene.hpp"
#include "seamtrack/world/v_groove_pipe.hpp"

namespace seamtrack::world {
namespace {

using Rng = std::mt19937_64;

double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Eigen::Vector3d random_unit(Rng& rng) {
  std::normal_distribution<double> n;
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// The first t where the ray comes within 1e-10 mm of the surface, by sphere tracing the unsigned
// distance (a step of 0.99 of it never passes through a surface).
std::optional<double> sphere_trace(const Scene& scene, const Ray& ray, double t_max) {
  double t = 0;
  for (int i = 0; i < 200000 && t <= t_max; ++i) {
    const double d = scene.distance(ray.origin + t * ray.direction);
    if (d < 1e-10) return t;
    t += 0.99 * d;
  }
  return std::nullopt;
}

// Casts `count` rays from `make_ray`; checks every hit, and the first-hit property on the first
// `traced` of them.
void check_scene(const Scene& scene, const std::function<Ray(Rng&)>& make_ray, int count,
                 int traced, double tolerance_t) {
  Rng rng(20240611);
  struct {
    int rays = 0, hits = 0, traced = 0;
  } totals;
  std::map<int, int> surfaces;
  for (int i = 0; i < count; ++i) {
    const Ray ray = make_ray(rng);
    const auto hit = scene.intersect(ray, 0, 1e4);
    ++totals.rays;
    if (hit) {
      ++totals.hits;
      ++surfaces[hit->surface];
      EXPECT_LT(scene.distance(hit->point), 1e-6)
          << "ray " << i << " hit " << hit->point.transpose() << " surface " << hit->surface;
      EXPECT_NEAR((ray.origin + hit->t * ray.direction - hit->point).norm(), 0, 1e-9);
      EXPECT_NEAR(hit->normal.norm(), 1, 1e-12);
      EXPECT_LE(hit->normal.dot(ray.direction), 1e-12) << "ray " << i;
      EXPECT_GE(hit->t, 0);
    }
    if (i < traced) {
      ++totals.traced;
      const auto reference = sphere_trace(scene, ray, 1e4);
      EXPECT_EQ(reference.has_value(), hit.has_value())
          << "ray " << i << " from " << ray.origin.transpose() << " along "
          << ray.direction.transpose();
      if (hit && reference) {
        EXPECT_NEAR(hit->t, *reference, tolerance_t)
            << "ray " << i << " from " << ray.origin.transpose() << " along "
            << ray.direction.transpose() << ", surface " << hit->surface;
      }
    }
  }
  std::string by_surface;
  for (const auto& [surface, n] : surfaces)
    by_surface += " " + std::to_string(surface) + ":" + std::to_string(n);
  std::printf("  %s: %d rays, %d hits (by surface id%s), %d checked against sphere tracing\n",
              std::string(scene.name()).c_str(), totals.rays, totals.hits, by_surface.c_str(),
              totals.traced);
}

// A ray from a random point above toward a random point of a target box.
std::function<Ray(Rng&)> aimed(Eigen::Vector3d from_lo, Eigen::Vector3d from_hi,
                               Eigen::Vector3d to_lo, Eigen::Vector3d to_hi) {
  return [=](Rng& rng) {
    Eigen::Vector3d a, b;
    for (int k = 0; k < 3; ++k) {
      a[k] = uniform(rng, from_lo[k], from_hi[k]);
      b[k] = uniform(rng, to_lo[k], to_hi[k]);
    }
    return Ray{a, (b - a).normalized()};
  };
}

TEST(Consistency, ConePlateHitsLieOnTheSurfaceAndComeFirst) {
  for (const auto& geometry :
       {ConePlate::Geometry::small_plate(), ConePlate::Geometry::large_plate()}) {
    auto plate = ConePlate::create(geometry, "plate");
    ASSERT_TRUE(plate.ok());
    const double r = geometry.raster_mm;
    // Around the large holes, where every kind of hole is.
    check_scene(**plate,
                aimed({-30, -30, 20}, {30, 30, 200}, {-2 * r, -2 * r, -3}, {4 * r, 3 * r, 0.5}),
                5000, 1500, 1e-6);
    // Anywhere, in any direction, from anywhere (the solid and the cavities too).
    check_scene(
        **plate,
        [&](Rng& rng) {
          const Eigen::Vector3d o(uniform(rng, -130, 130), uniform(rng, -110, 110),
                                  uniform(rng, -30, 40));
          return Ray{o, random_unit(rng)};
        },
        5000, 0, 0);
  }
  ConePlate::Geometry bored;
  bored.bore_diameter_mm = 1.2;
  bored.floor = false;
  auto plate = ConePlate::create(bored, "bored");
  ASSERT_TRUE(plate.ok());
  check_scene(**plate, aimed({-20, -20, 10}, {20, 20, 100}, {-6, -6, -15}, {14, 10, 0}), 5000, 1500,
              1e-6);
}

TEST(Consistency, DirtyConePlateHitsLieOnTheSurfaceAndComeFirst) {
  // Half the regular holes corrupted (burrs at nearly the largest offset), and the README's two
  // explicit defects: (3, 4) plugged, (5, 6) a burr at (-23.7, -12.1).
  for (const double bore : {0.0, 1.2}) {
    ConePlate::Geometry g;
    g.bore_diameter_mm = bore;
    g.floor = bore == 0;
    g.defects.holes = {{{3, 4}, ConePlate::Defect::plugged, {0, 0}},
                       {{5, 6}, ConePlate::Defect::burr, {0.3, -0.1}}};
    g.defects.random = ConePlate::RandomDefects{0.5, 7, 0.7};
    auto plate = ConePlate::create(g, bore > 0 ? "dirty-bored" : "dirty");
    ASSERT_TRUE(plate.ok()) << plate.error().what();
    check_scene(**plate, aimed({-40, -30, 10}, {-10, 5, 100}, {-34, -22, -2}, {-20, -10, 0.2}),
                4000, 1500, 1e-6);
    check_scene(**plate, aimed({-30, -30, 20}, {30, 30, 200}, {-8, -8, -3}, {16, 12, 0.5}), 4000,
                1000, 1e-6);
    check_scene(
        **plate,
        [&](Rng& rng) {
          const Eigen::Vector3d o(uniform(rng, -40, -10), uniform(rng, -30, 0),
                                  uniform(rng, -16, 2));
          return Ray{o, random_unit(rng)};
        },
        4000, 0, 0);
  }
}

TEST(Consistency, LapJointHitsLieOnTheSurfaceAndComeFirst) {
  for (const double gap : {0.0, 0.3}) {
    LapJoint::Geometry g;
    g.gap_mm = gap;
    auto joint = LapJoint::create(g, "joint");
    ASSERT_TRUE(joint.ok());
    check_scene(**joint, aimed({0, -60, 5}, {300, 60, 200}, {0, -10, -2}, {300, 10, 3}), 5000, 1500,
                1e-6);
    check_scene(
        **joint,
        [&](Rng& rng) {
          const Eigen::Vector3d o(uniform(rng, -20, 320), uniform(rng, -120, 80),
                                  uniform(rng, -5, 10));
          return Ray{o, random_unit(rng)};
        },
        5000, 0, 0);
  }
}

TEST(Consistency, VGroovePipeHitsLieOnTheSurfaceAndComeFirst) {
  VGroovePipe::Geometry skewed;
  skewed.harmonics = {{1, 0.5, 0.3}, {3, 0.2, 1.0}};
  skewed.mismatch_mm = 0.8;
  for (const auto& geometry : {VGroovePipe::Geometry{}, skewed}) {
    auto pipe = VGroovePipe::create(geometry, "pipe");
    ASSERT_TRUE(pipe.ok());
    // From around the pipe toward points in and near the groove, at any phi.
    const auto toward_groove = [](Rng& rng) {
      const double phi = uniform(rng, -std::numbers::pi, std::numbers::pi);
      const double phi_to = phi + uniform(rng, -0.15, 0.15);
      const double r = uniform(rng, 120, 220), r_to = uniform(rng, 88, 101);
      const Eigen::Vector3d a(uniform(rng, -40, 40), r * std::sin(phi), r * std::cos(phi));
      const Eigen::Vector3d b(uniform(rng, -9, 9), r_to * std::sin(phi_to),
                              r_to * std::cos(phi_to));
      return Ray{a, (b - a).normalized()};
    };
    check_scene(**pipe, toward_groove, 5000, 1500, 1e-6);
    // Any direction from points around and inside the wall.
    check_scene(
        **pipe,
        [](Rng& rng) {
          const double phi = uniform(rng, -std::numbers::pi, std::numbers::pi);
          const double r = uniform(rng, 85, 130);
          const Eigen::Vector3d o(uniform(rng, -30, 30), r * std::sin(phi), r * std::cos(phi));
          return Ray{o, random_unit(rng)};
        },
        5000, 0, 0);
  }
}

}  // namespace
}  // namespace seamtrack::world
