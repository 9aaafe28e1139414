// Rays per second through each shipped scene, cast like the simulated profilometer's laser: from
// 150 mm above points along the scene's default passes, fanned +-20 degrees across the pass.
#include <cmath>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Geometry>

#include "seamtrack/world/scene.hpp"

namespace {
using namespace seamtrack::world;

std::vector<Ray> laser_rays(const Scene& scene, int count) {
  std::vector<Ray> rays;
  const auto& passes = scene.scan_passes();
  for (int i = 0; i < count; ++i) {
    const ScanPass& pass = passes[static_cast<std::size_t>(i) % passes.size()];
    const double s = std::fmod(i * 0.6180339887, 1.0);
    const double fan = (std::fmod(i * 0.7548776662, 1.0) - 0.5) * 40 * std::numbers::pi / 180;
    const Eigen::Vector3d at = pass.from + s * (pass.to - pass.from);
    const Eigen::Vector3d along = (pass.to - pass.from).normalized();
    const Eigen::Vector3d d = Eigen::AngleAxisd(fan, along) * -pass.up;
    rays.push_back(Ray{at + 150 * pass.up, d.normalized()});
  }
  return rays;
}

void intersect_scene(benchmark::State& state, const char* name) {
  auto scene = load_scene(name);
  if (!scene) {
    state.SkipWithError(scene.error().what().c_str());
    return;
  }
  const std::vector<Ray> rays = laser_rays(**scene, 1 << 16);
  std::size_t i = 0, hits = 0;
  for (auto _ : state) {
    const auto hit = (*scene)->intersect(rays[i++ & (rays.size() - 1)], 1.0, 2000.0);
    hits += hit.has_value();
    benchmark::DoNotOptimize(hit);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["hit_fraction"] =
      static_cast<double>(hits) / static_cast<double>(state.iterations());
}

// The camera's occlusion test: from each lit point toward a camera 55 mm along the pass from the
// laser, as the renderer casts it (t from 1e-3 to just short of the camera).
void shadow_scene(benchmark::State& state, const char* name) {
  auto scene = load_scene(name);
  if (!scene) {
    state.SkipWithError(scene.error().what().c_str());
    return;
  }
  struct Shadow {
    Ray ray;
    double t_max;
  };
  std::vector<Shadow> shadows;
  const auto& passes = (*scene)->scan_passes();
  for (const Ray& ray : laser_rays(**scene, 1 << 14)) {
    const auto hit = (*scene)->intersect(ray, 1.0, 2000.0);
    if (!hit) continue;
    const ScanPass& pass = passes[shadows.size() % passes.size()];
    const Eigen::Vector3d camera = ray.origin + 55 * (pass.to - pass.from).normalized();
    const Eigen::Vector3d view = camera - hit->point;
    shadows.push_back({Ray{hit->point, view.normalized()}, view.norm() - 1e-3});
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const Shadow& s = shadows[i++ % shadows.size()];
    benchmark::DoNotOptimize((*scene)->intersect(s.ray, 1e-3, s.t_max));
  }
  state.SetItemsProcessed(state.iterations());
}

void distance_scene(benchmark::State& state, const char* name) {
  auto scene = load_scene(name);
  if (!scene) {
    state.SkipWithError(scene.error().what().c_str());
    return;
  }
  std::vector<Eigen::Vector3d> points;
  for (const Ray& ray : laser_rays(**scene, 1 << 12))
    if (auto hit = (*scene)->intersect(ray, 1.0, 2000.0)) points.push_back(hit->point);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize((*scene)->distance(points[i++ % points.size()]));
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(intersect_scene, cone_plate_small, "cone-plate-small");
BENCHMARK_CAPTURE(intersect_scene, cone_plate_small_dirty, "cone-plate-small-dirty");
BENCHMARK_CAPTURE(intersect_scene, cone_plate_large, "cone-plate-large");
BENCHMARK_CAPTURE(intersect_scene, lap_joint, "lap-joint");
BENCHMARK_CAPTURE(intersect_scene, v_groove_pipe, "v-groove-pipe");
BENCHMARK_CAPTURE(shadow_scene, cone_plate_small, "cone-plate-small");
BENCHMARK_CAPTURE(shadow_scene, cone_plate_small_dirty, "cone-plate-small-dirty");
BENCHMARK_CAPTURE(shadow_scene, lap_joint, "lap-joint");
BENCHMARK_CAPTURE(shadow_scene, v_groove_pipe, "v-groove-pipe");
BENCHMARK_CAPTURE(distance_scene, cone_plate_small, "cone-plate-small");
BENCHMARK_CAPTURE(distance_scene, cone_plate_small_dirty, "cone-plate-small-dirty");
BENCHMARK_CAPTURE(distance_scene, lap_joint, "lap-joint");
BENCHMARK_CAPTURE(distance_scene, v_groove_pipe, "v-groove-pipe");

}  // namespace

BENCHMARK_MAIN();
