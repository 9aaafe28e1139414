// The renderer against the measurement model: two independent code paths (ray casting plus the
// Newton inverse, against undistortion plus triangulation) must agree on the true sensor.
#include "seamtrack/virtual/renderer.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "line_extraction.hpp"
#include "seamtrack/world/weld_metal.hpp"

namespace seamtrack::virtual_cell {
namespace {

struct View {
  std::shared_ptr<World> world;
  Pose sensor_in_scene;
};

View view_of(const std::string& scene, const NoiseModel& noise, double along = 0.5) {
  WorldConfig config;
  config.scene = scene;
  config.noise = noise;
  config.seed = 11;
  auto world = World::create(config);
  if (!world.ok()) throw std::runtime_error(world.error().what());  // gtest reports it
  const auto& pass = (*world)->scene().scan_passes().front();
  return {*world, sensor_pose_on_pass(pass, along)};
}

// Distance of the points measured from `points` to the scene, through the true model.
std::vector<double> surface_distances(const View& s, const std::vector<ProfilePoint>& points) {
  std::vector<double> d;
  for (const ProfilePoint& p : points) {
    const Eigen::Vector3d sensor = model::sensor_point(s.world->true_sensor().data(), p.u, p.v);
    d.push_back(s.world->scene().distance(s.sensor_in_scene * sensor));
  }
  return d;
}

double rms(const std::vector<double>& d) {
  double sum = 0;
  for (double x : d) sum += x * x;
  return d.empty() ? 0 : std::sqrt(sum / double(d.size()));
}

constexpr const char* kScenes[] = {"cone-plate-small", "cone-plate-large", "lap-joint",
                                   "v-groove-pipe"};

// A renderer for `s`'s world, and the stripe it traces from `s`'s sensor pose.
struct Traced {
  explicit Traced(const View& s)
      : renderer(s.world->shared_scene(), s.world->true_sensor(), {}, s.world->noise(), 1) {
    renderer.trace(s.sensor_in_scene, columns);
  }
  LaserRenderer renderer;
  std::vector<StripeColumn> columns;
};

// The columns that a piece of surface covers only in part (where it ends) hold the stripe of
// that part, not of the column's centre; they are checked on their own below.
TEST(LaserRenderer, TracedStripeLiesOnTheSurfaceThroughTheMeasurementModel) {
  for (const char* scene : kScenes) {
    const View s = view_of(scene, NoiseModel::none());
    const Traced t(s);
    std::vector<ProfilePoint> points;
    t.renderer.profile(t.columns, 0, points);
    ASSERT_GT(points.size(), 600u) << scene;
    std::vector<ProfilePoint> whole;
    for (const ProfilePoint& p : points)
      if (t.columns[std::size_t(p.u)].coverage == 1) whole.push_back(p);
    const auto d = surface_distances(s, whole);
    std::printf("%s: %zu columns lit (%zu in part), trace rms %.2e mm, max %.2e mm\n", scene,
                points.size(), points.size() - whole.size(), rms(d),
                *std::max_element(d.begin(), d.end()));
    EXPECT_LT(rms(d), 1e-5) << scene;  // 10 nm: float storage of the centre, not geometry
    EXPECT_LT(points.size() - whole.size(), 12u) << scene;  // the ends of broken pieces only
  }
}

// Off the holes' centres the laser line cuts the cone walls in curves whose normal turns fast near
// the deepest point: no kink, and no edge. The stripe runs on unbroken along them, every column lit
// and on the surface.
TEST(LaserRenderer, OffTheHoleCentresTheStripeRunsUnbrokenAlongTheWalls) {
  for (double along : {0.37, 0.43, 0.61}) {
    const View s = view_of("cone-plate-small", NoiseModel::none(), along);
    const Traced t(s);
    std::vector<ProfilePoint> points;
    t.renderer.profile(t.columns, 0, points);
    std::vector<ProfilePoint> whole;
    for (const ProfilePoint& p : points)
      if (t.columns[std::size_t(p.u)].coverage == 1) whole.push_back(p);
    const auto d = surface_distances(s, whole);
    int dark = 0;  // unlit columns between the first and the last lit one
    const auto lit = [&](int u) { return t.columns[std::size_t(u)].lit(); };
    int first = 0, last = 1279;
    while (first < 1280 && !lit(first)) ++first;
    while (last > first && !lit(last)) --last;
    for (int u = first; u <= last; ++u) dark += lit(u) ? 0 : 1;
    std::printf("along %.2f: %zu columns lit (%zu in part, %d dark inside), rms %.2e mm\n", along,
                points.size(), points.size() - whole.size(), dark, rms(d));
    // 0.1 µm: the stripe is interpolated between samples whose normals agree within 2°, along
    // curved walls.
    EXPECT_LT(rms(d), 1e-4) << along;
    EXPECT_LT(points.size() - whole.size(), 12u) << along;
    EXPECT_LT(dark, 12) << along;
  }
}

// Where the upper sheet of the lap joint ends, its last column is lit by the part of it the sheet
// covers, which moves with the sensor by the pixel: the edge's true image point, projected through
// the model, says how much.
TEST(LaserRenderer, APiecesEndLightsItsColumnByThePartItCovers) {
  const View s = view_of("lap-joint", NoiseModel::none());
  LaserRenderer renderer(s.world->shared_scene(), s.world->true_sensor(), {}, s.world->noise(), 1);
  std::vector<StripeColumn> columns;
  double worst = 0;
  int measured = 0;
  for (int step = 0; step < 10; ++step) {
    Pose pose = s.sensor_in_scene;
    pose.translation() += (0.009 * step) * pose.linear().col(1);  // a tenth of a column a step
    renderer.trace(pose, columns);
    // The laser plane (X_S = 0) crosses the edge (the X axis at the upper sheet's top, z = 2).
    const Pose to_sensor = pose.inverse();
    const Eigen::Vector3d q0 = to_sensor * Eigen::Vector3d(0, 0, 2.0);
    const Eigen::Vector3d d = to_sensor.linear() * Eigen::Vector3d::UnitX();
    const auto edge = model::image_point(s.world->true_sensor(), q0 - (q0.x() / d.x()) * d);
    ASSERT_TRUE(edge);
    if (std::getenv("RENDEBUG")) std::fprintf(stderr, "edge image %.4f\n", edge->x());
    const long u = std::lround(edge->x());
    const StripeColumn& c = columns[std::size_t(u)];
    // The upper sheet (y < 0 in the scene) lies on the side of the brighter neighbour's piece.
    const StripeColumn& left = columns[std::size_t(u - 1)];
    const StripeColumn& right = columns[std::size_t(u + 1)];
    const bool upper_left = left.v < right.v;  // nearer: smaller row on this head
    const double expected =
        upper_left ? edge->x() - (double(u) - 0.5) : (double(u) + 0.5) - edge->x();
    const StripeColumn& upper = upper_left ? left : right;
    if (c.piece != upper.piece) continue;  // the lower sheet's end is the brighter there
    ++measured;
    worst = std::max(worst, std::abs(c.coverage - expected));
    EXPECT_NEAR(c.intensity / upper.intensity, expected, 0.01) << step;
  }
  std::printf("%d of 10 sub-pixel positions: coverage within %.2e of the edge's image point\n",
              measured, worst);
  EXPECT_GE(measured, 3);
  EXPECT_LT(worst, 2e-3);
}

// One frame of `view` rendered and extracted: the surface distances of its points.
std::vector<double> rendered_frame_distances(const View& s, const char* label) {
  LaserRenderer renderer(s.world->shared_scene(), s.world->true_sensor(), {}, s.world->noise(), 1);
  std::vector<StripeColumn> columns;
  renderer.trace(s.sensor_in_scene, columns);
  std::vector<std::uint8_t> image;
  renderer.render(columns, 0, image);
  const auto points = sensors::LineExtractor().extract({image.data(), 1280, 1024, 1280});
  EXPECT_GT(points.size(), 600u) << label;
  const auto d = surface_distances(s, points);
  std::printf("image mode, %s: %zu points, rms %.4f mm\n", label, points.size(), rms(d));
  return d;
}

TEST(LaserRenderer, RenderedFramesMeasureTheSurfaceWithinFiveMicrometres) {
  const auto d =
      rendered_frame_distances(view_of("cone-plate-small", NoiseModel::none()), "noise none");
  EXPECT_LT(rms(d), 0.005);
}

TEST(LaserRenderer, SameSeedSameBytesAndFramesDiffer) {
  const View s = view_of("cone-plate-small", NoiseModel::paper());
  LaserRenderer a(s.world->shared_scene(), s.world->true_sensor(), {}, s.world->noise(), 5);
  LaserRenderer b(s.world->shared_scene(), s.world->true_sensor(), {}, s.world->noise(), 5);
  std::vector<StripeColumn> columns;
  a.trace(s.sensor_in_scene, columns);
  std::vector<std::uint8_t> first, second, third;
  a.render(columns, 3, first);
  b.render(columns, 3, second);
  a.render(columns, 4, third);
  EXPECT_EQ(first, second);
  EXPECT_NE(first, third);
}

TEST(LaserRenderer, PaperNoiseStaysNearTheSurface) {
  // About 0.05 px of speckle and the extraction noise, at 0.25 mm of depth per pixel.
  const auto d =
      rendered_frame_distances(view_of("cone-plate-small", NoiseModel::paper()), "noise paper");
  EXPECT_GT(rms(d), 0.003);
  EXPECT_LT(rms(d), 0.05);
}

TEST(LaserRenderer, EveryLitPointIsTheFirstThingTheCameraSeesAlongItsRay) {
  // Occlusion: a stripe drawn where the camera's view is blocked would lie on the surface but
  // behind something; the camera's ray through each lit point must hit that point first.
  for (const char* scene : kScenes) {
    const View s = view_of(scene, NoiseModel::none());
    const Traced t(s);
    const auto& columns = t.columns;
    const Eigen::Vector3d camera =
        s.sensor_in_scene * model::camera_centre_in_sensor(s.world->true_sensor());
    int lit = 0, hidden = 0;
    for (int u = 0; u < 1280; ++u) {
      if (!columns[u].lit() || columns[u].coverage < 1) continue;  // partial: the stripe's part
      ++lit;
      const Eigen::Vector3d point =
          s.sensor_in_scene *
          model::sensor_point(s.world->true_sensor().data(), double(u), double(columns[u].v));
      const Eigen::Vector3d towards = (point - camera).normalized();
      const auto hit = s.world->scene().intersect({camera, towards}, 1.0, 2000.0);
      if (!hit || (hit->point - point).norm() > 1e-3) ++hidden;
    }
    EXPECT_GT(lit, 600) << scene;
    EXPECT_EQ(hidden, 0) << scene;
  }
}

TEST(LaserRenderer, NothingInViewGivesABlankFrame) {
  View s = view_of("cone-plate-small", NoiseModel::none());
  s.sensor_in_scene.translation().z() += 5000;  // far above the plate: out of range
  LaserRenderer renderer(s.world->shared_scene(), s.world->true_sensor(), {}, s.world->noise(), 1);
  std::vector<StripeColumn> columns;
  renderer.trace(s.sensor_in_scene, columns);
  EXPECT_TRUE(std::none_of(columns.begin(), columns.end(), [](auto& c) { return c.lit(); }));
}

TEST(CameraSettings, DefaultsAreValidAndBadValuesNamed) {
  EXPECT_TRUE(CameraSettings{}.validate().ok());
  CameraSettings bad;
  bad.stripe_sigma_px = 5;
  const Status s = bad.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().what().find("stripe_sigma_px"), std::string::npos);
}

TEST(PerturbedSensor, StaysWithinTheTolerancesAndDependsOnTheSeed) {
  const model::Parameters nominal = virtual_head_datasheet();
  const model::Parameters a = perturbed_sensor(nominal, 1), b = perturbed_sensor(nominal, 2);
  EXPECT_NE(a, b);
  EXPECT_EQ(a, perturbed_sensor(nominal, 1));
  using namespace model;
  EXPECT_LE(std::abs(a[cu_px] - 640), 20);
  EXPECT_LE(std::abs(a[l_mm] / 55 - 1), 0.02);
  EXPECT_LE(std::abs(a[alpha_deg] - 20), 1);
  EXPECT_LE(std::abs(a[theta_deg]), 0.5);
  EXPECT_NE(a[theta_deg], 0);
  EXPECT_LE(std::abs(a[hand_eye_x_mm]), 2);
  EXPECT_LE(std::abs(a[hand_eye_rz_deg]), 1);
  EXPECT_EQ(a[du_mm], nominal[du_mm]);
}

}  // namespace
}  // namespace seamtrack::virtual_cell

namespace seamtrack::virtual_cell {
namespace {

// The virtual welding process changes the world's scene: the head shows the new one from its next
// frame on, and every point it sees lies on it (here the groove's bottom rises by the bead).
TEST(VirtualHead, FollowsTheWorldsSceneWhenItChanges) {
  View s = view_of("v-groove-pipe", NoiseModel::none());
  VirtualHead head(s.world, {});
  const auto measure = [&](double& deepest) {
    std::vector<ProfilePoint> points;
    head.profile(s.world->clock().now(), 0, points);
    const auto scene = s.world->shared_scene();
    const Pose sensor = head.sensor_in_scene(s.world->clock().now());
    deepest = 0;
    double worst = 0;
    for (const ProfilePoint& p : points) {
      const Eigen::Vector3d q =
          sensor * model::sensor_point(s.world->true_sensor().data(), p.u, p.v);
      deepest = std::max(deepest, 100 - std::hypot(q.y(), q.z()));  // below the outer radius
      worst = std::max(worst, scene->distance(q));
    }
    EXPECT_GT(points.size(), 800u);
    return worst;
  };
  double bare = 0, welded = 0;
  EXPECT_LT(measure(bare), 0.01);
  EXPECT_NEAR(bare, 10, 0.1);  // the backing ring at the bottom of the gap

  const auto pipe = world::pipe_of(s.world->shared_scene());
  ASSERT_TRUE(pipe);
  world::WeldMetal metal(*pipe);
  metal.deposit(*pipe, [](double) { return world::BeadAt{0, 40, 30, 0}; });
  const std::uint64_t generation = s.world->scene_generation();
  s.world->set_scene(std::make_shared<world::WeldedPipe>(pipe, metal));
  EXPECT_EQ(s.world->scene_generation(), generation + 1);
  EXPECT_EQ(s.world->scene().name(), "v-groove-pipe");  // the loaded scene's facts stay
  // Where the metal meets a bevel the grid's bilinear top rounds the corner by about 0.01 mm.
  EXPECT_LT(measure(welded), 0.02);
  // 40 of the 71.8 mm^2 below the outer surface (a 2.5 mm gap): 31.8 mm^2 are left, a layer
  // 2.8 mm deep under the 12.9 mm wide top (12.9 d - tan 30 d^2 = 31.8).
  EXPECT_NEAR(welded, 2.8, 0.15);
}

}  // namespace
}  // namespace seamtrack::virtual_cell
