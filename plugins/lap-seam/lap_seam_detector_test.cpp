// The lap-seam detector on lap-joint profiles rendered by the virtual cell (image mode: rendered,
// then extracted), with the true edge known from the scene, and on bad input.
#include "lap_seam_detector.hpp"
#include "head_optics.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "line_extraction.hpp"
#include "seamtrack/model.hpp"
#include "seamtrack/virtual/renderer.hpp"
#include "seamtrack/virtual/world.hpp"
#include "seamtrack/world/scene.hpp"

namespace seamtrack::lap_seam {
namespace {

constexpr double kRadians = std::numbers::pi / 180.0;

std::shared_ptr<const world::Scene> lap_scene(double gap_mm = 0) {
  if (gap_mm == 0) {
    auto scene = world::load_scene("lap-joint");
    EXPECT_TRUE(scene.ok()) << scene.error().what();
    return *scene;
  }
  auto scene = world::parse_scene(
      "seamtrack_scene: 1\nkind: lap-joint\nname: gapped\nsheets: {size_mm: [300, 100], "
      "thickness_mm: 2, overlap_mm: 40, gap_mm: " +
          std::to_string(gap_mm) + "}\nfloor: true\n",
      "gapped");
  EXPECT_TRUE(scene.ok()) << scene.error().what();
  return *scene;
}

// A sensor pose of the paper's experiment: on the edge at x, tilted by rx about the weld
// direction (X_S) and ry about the line (Y_S), and dz farther away along its axis.
Pose pose_on_edge(const world::Scene& scene, double x_fraction, double dz, double rx_deg,
                  double ry_deg) {
  Pose p = virtual_cell::sensor_pose_on_pass(scene.scan_passes().front(), x_fraction);
  p.linear() = p.linear() * (Eigen::AngleAxisd(rx_deg * kRadians, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(ry_deg * kRadians, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  p.translation() -= dz * p.linear().col(2);
  return p;
}

// Where the laser plane (X_S = 0) crosses the upper sheet's edge, (y, z) in the sensor frame.
Point true_edge(const Pose& sensor_in_scene, double top_z) {
  const Pose to_sensor = sensor_in_scene.inverse();
  const Eigen::Vector3d q0 = to_sensor * Eigen::Vector3d(0, 0, top_z);
  const Eigen::Vector3d d = to_sensor.linear() * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d q = q0 - (q0.x() / d.x()) * d;
  return {q.y(), q.z()};
}

class RenderedLapJoint {
 public:
  explicit RenderedLapJoint(std::shared_ptr<const world::Scene> scene,
                            virtual_cell::NoiseModel noise = virtual_cell::NoiseModel::paper(),
                            model::Parameters truth = virtual_cell::virtual_head_datasheet())
      : scene_(std::move(scene)), truth_(truth), renderer_(scene_, truth_, camera_, noise, 11) {}

  // The profile seen from `pose`, through the image and the line extraction, in the sensor frame.
  std::vector<Point> profile(const Pose& pose) {
    renderer_.trace(pose, columns_);
    renderer_.render(columns_, frame_++, image_);
    const std::vector<ProfilePoint> found =
        extractor_.extract({image_.data(), camera_.width, camera_.height, camera_.width});
    std::vector<Point> points;
    intensity_.clear();
    for (const ProfilePoint& p : found) {
      const Eigen::Vector3d s = model::sensor_point(truth_.data(), p.u, p.v);
      points.emplace_back(s.y(), s.z());
      intensity_.push_back(p.intensity);
    }
    return points;
  }
  // The stripe peaks of the last profile, one per point.
  const std::vector<float>& intensity() const { return intensity_; }
  const world::Scene& scene() const { return *scene_; }

 private:
  std::shared_ptr<const world::Scene> scene_;
  model::Parameters truth_;
  virtual_cell::CameraSettings camera_;
  virtual_cell::LaserRenderer renderer_;
  sensors::LineExtractor extractor_;
  std::vector<virtual_cell::StripeColumn> columns_;
  std::vector<std::uint8_t> image_;
  std::vector<float> intensity_;
  std::uint64_t frame_ = 0;
};

struct PoseCase {
  const char* name;
  double dz, rx, ry;
};

// The seven poses of the paper's validation, twenty profiles each along the edge: the mean error
// of the edge point (the detection's bias) and its scatter, per pose, with a real path's lateral
// wander (here ±0.15 mm, about three columns).
TEST(LapSeamDetector, FindsTheEdgeOfRenderedLapJointsFromTheSevenPoses) {
  RenderedLapJoint cell(lap_scene());
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> wander(-0.15, 0.15);
  const PoseCase cases[] = {{"REF", 0, 0, 0},  {"+DZ", 10, 0, 0},  {"-DZ", -10, 0, 0},
                            {"+RX", 0, 10, 0}, {"-RX", 0, -10, 0}, {"+RY", 0, 0, 10},
                            {"-RY", 0, 0, -10}};
  for (const PoseCase& c : cases) {
    double sum_y = 0, sum_z = 0, sq_y = 0, sq_z = 0;
    int n = 0;
    for (int k = 0; k < 20; ++k) {
      Pose pose = pose_on_edge(cell.scene(), 0.3 + 0.02 * k, c.dz, c.rx, c.ry);
      pose.translation() += wander(rng) * pose.linear().col(1);
      const std::vector<Point> pts = cell.profile(pose);
      const Result r = detect_lap_edge(pts, Options{}, cell.intensity());
      ASSERT_TRUE(r.edge.has_value()) << c.name << " " << k << ": " << r.message;
      const Point truth = true_edge(pose, 2.0);
      const Point err = r.edge->edge - truth;
      sum_y += err.x(), sum_z += err.y(), sq_y += err.x() * err.x(), sq_z += err.y() * err.y();
      ++n;
      EXPECT_LT(std::abs(err.x()), 0.07) << c.name << " " << k;  // half a column, and noise
      EXPECT_LT(std::abs(err.y()), 0.05) << c.name << " " << k;
      EXPECT_NEAR(r.edge->step_height_mm, 2.0, 0.1) << c.name << " " << k;
      EXPECT_GT(r.edge->confidence, 0.7) << c.name << " " << k << ": " << r.message;
      EXPECT_EQ(r.message, "lap edge") << c.name << " " << k;
    }
    const double mean_y = sum_y / n, mean_z = sum_z / n;
    const double rms_y = std::sqrt(sq_y / n), rms_z = std::sqrt(sq_z / n);
    std::printf("%-4s edge error mean %+.4f / %+.4f mm, rms %.4f / %.4f mm (y / z)\n", c.name,
                mean_y, mean_z, rms_y, rms_z);
    EXPECT_LT(std::abs(mean_y), 0.02) << c.name;
    EXPECT_LT(std::abs(mean_z), 0.02) << c.name;
    EXPECT_LT(rms_y, 0.04) << c.name;
    EXPECT_LT(rms_z, 0.03) << c.name;
  }
}

// Without wander the edge stays at one place within a column, as in a straight scan. The camera
// samples whole columns (about 0.09 mm here), so the points alone only place the edge within one
// (the middle of it: up to 0.045 mm off); the brightness of the upper sheet's last column, lit in
// proportion to the part the sheet covers, places it within the column.
TEST(LapSeamDetector, TheLastColumnsBrightnessPlacesTheEdgeWithinTheColumn) {
  RenderedLapJoint cell(lap_scene());
  const double column_mm = 0.09;
  struct View {
    const char* name;
    double rx;
    bool turned;  // looking from the other side: the upper sheet comes last in the profile
  };
  for (const View& c :
       {View{"REF", 0, false}, View{"+RX", 10, false}, View{"REF turned", 0, true}}) {
    double worst_points = 0, worst_intensity = 0;
    for (int step = 0; step < 5; ++step) {
      double sum_points = 0, sum_intensity = 0;
      const int n = 24;
      for (int k = 0; k < n; ++k) {
        Pose pose = pose_on_edge(cell.scene(), 0.2 + 0.025 * k, 0, c.rx, 0);
        if (c.turned)
          pose.linear() =
              pose.linear() * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ());
        pose.translation() += (0.2 * step * column_mm) * pose.linear().col(1);
        const std::vector<Point> pts = cell.profile(pose);
        const Result by_points = detect_lap_edge(pts, Options{});
        const Result by_intensity = detect_lap_edge(pts, Options{}, cell.intensity());
        ASSERT_TRUE(by_points.edge && by_intensity.edge) << c.name << " " << step << " " << k;
        EXPECT_GE(by_intensity.edge->edge_coverage, 0.0);
        EXPECT_EQ(by_points.edge->edge_coverage, -1.0);
        const Point truth = true_edge(pose, 2.0);
        sum_points += by_points.edge->edge.x() - truth.x();
        sum_intensity += by_intensity.edge->edge.x() - truth.x();
      }
      worst_points = std::max(worst_points, std::abs(sum_points / n));
      worst_intensity = std::max(worst_intensity, std::abs(sum_intensity / n));
    }
    std::printf(
        "%-10s worst mean edge error over the column: %.4f mm from the points, %.4f mm "
        "with the last column's brightness\n",
        c.name, worst_points, worst_intensity);
    EXPECT_GT(worst_points, 0.02) << c.name;  // the quantisation is there to remove
    EXPECT_LT(worst_intensity, 0.012) << c.name;
  }
}

// Seeded true heads, each tilted by its true hand-eye's rotation off the datasheet (as on a cell,
// where the flange is square to the sheets and the head is not), the edge at ten places within a
// column, no noise: the tracker holds the edge at one place along the line, so the bias at each
// place is what it gets. Tilted, the lower sheet's dark part ends up to a quarter of a column past
// the edge's own column place (the parallax the optics model), the upper sheet's face can be lit
// and seen nearly edge-on, and the edge can fall on one of the renderer's fan rays: before session
// 15 the worst places were 0.016-0.044 mm off on these heads.
TEST(LapSeamDetector, TheEdgeHoldsAtEveryPlaceInTheColumnOnTiltedHeads) {
  const double column_mm = 0.09;
  const model::Parameters datasheet = virtual_cell::virtual_head_datasheet();
  double worst_all = 0, worst_without = 0;
  for (const std::uint64_t seed : {4, 7, 8, 13, 15, 19}) {
    const model::Parameters truth = virtual_cell::perturbed_sensor(datasheet, seed);
    const Eigen::Matrix3d tilt =
        model::hand_eye_pose(datasheet).linear().transpose() * model::hand_eye_pose(truth).linear();
    RenderedLapJoint cell(lap_scene(), virtual_cell::NoiseModel::none(), truth);
    const Optics optics = optics_of(truth);
    double worst = 0, without = 0;
    for (int step = 0; step < 10; ++step) {
      double sum = 0, sum_without = 0;
      const int n = 2;
      for (int k = 0; k < n; ++k) {
        Pose pose = pose_on_edge(cell.scene(), 0.3 + 0.2 * k, 0, 0, 0);
        pose.linear() = pose.linear() * tilt;
        pose.translation() += (0.1 * step * column_mm) * pose.linear().col(1);
        const std::vector<Point> pts = cell.profile(pose);
        const Result r = detect_lap_edge(pts, Options{}, cell.intensity(), &optics);
        const Result r0 = detect_lap_edge(pts, Options{}, cell.intensity());
        ASSERT_TRUE(r.edge && r0.edge) << seed << " " << step;
        const double truth_y = true_edge(pose, 2.0).x();
        sum += r.edge->edge.x() - truth_y;
        sum_without += r0.edge->edge.x() - truth_y;
      }
      worst = std::max(worst, std::abs(sum / n));
      without = std::max(without, std::abs(sum_without / n));
    }
    std::printf(
        "seed %2d head: worst edge error over the column %.4f mm (%.4f mm without the "
        "optics)\n",
        int(seed), worst, without);
    worst_all = std::max(worst_all, worst);
    worst_without = std::max(worst_without, without);
  }
  EXPECT_LT(worst_all, 0.004);
  EXPECT_GT(worst_without, 0.015);  // the parallax is there to model
}

TEST(LapSeamDetector, InclinationFollowsTheTiltAboutTheWeldDirection) {
  RenderedLapJoint cell(lap_scene());
  const Result level = detect_lap_edge(cell.profile(pose_on_edge(cell.scene(), 0.5, 0, 0, 0)), {});
  const Result tilted =
      detect_lap_edge(cell.profile(pose_on_edge(cell.scene(), 0.5, 0, 10, 0)), {});
  ASSERT_TRUE(level.edge && tilted.edge);
  EXPECT_NEAR(level.edge->inclination_deg, 0.0, 0.3);
  EXPECT_NEAR(std::abs(tilted.edge->inclination_deg), 10.0, 0.3);
}

TEST(LapSeamDetector, AGapBetweenTheSheetsIsTheStepBeyondTheThickness) {
  RenderedLapJoint cell(lap_scene(0.6));
  const Pose pose = pose_on_edge(cell.scene(), 0.5, 0, 0, 0);
  const Result r = detect_lap_edge(cell.profile(pose), {});
  ASSERT_TRUE(r.edge.has_value()) << r.message;
  EXPECT_NEAR(r.edge->step_height_mm, 2.6, 0.1);
  EXPECT_NEAR(r.edge->gap_mm, 0.6, 0.1);
  EXPECT_NEAR((r.edge->edge - true_edge(pose, 2.6)).norm(), 0.0, 0.08);
}

// Looking from the other side, the upper sheet lies on the other side of the edge.
TEST(LapSeamDetector, TheUpperSheetMayLieOnEitherSide) {
  RenderedLapJoint cell(lap_scene());
  Pose pose = pose_on_edge(cell.scene(), 0.5, 0, 0, 0);
  const Result one = detect_lap_edge(cell.profile(pose), {});
  pose.linear() = pose.linear() * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ());
  const Result other = detect_lap_edge(cell.profile(pose), {});
  ASSERT_TRUE(one.edge && other.edge) << one.message << " / " << other.message;
  EXPECT_NE(one.edge->upper_on_negative_y, other.edge->upper_on_negative_y);
  EXPECT_NEAR((other.edge->edge - true_edge(pose, 2.0)).norm(), 0.0, 0.08);
}

// Spatter (single points and short bursts far off the surface) and a stretch of missing data
// away from the edge do not move the edge.
TEST(LapSeamDetector, SpatterAndMissingDataDoNotMoveTheEdge) {
  RenderedLapJoint cell(lap_scene());
  const Pose pose = pose_on_edge(cell.scene(), 0.5, 0, 0, 0);
  std::vector<Point> points = cell.profile(pose);
  const Result clean = detect_lap_edge(points, {});
  ASSERT_TRUE(clean.edge.has_value());
  std::mt19937 rng(9);
  std::uniform_int_distribution<std::size_t> at(0, points.size() - 5);
  for (int k = 0; k < 25; ++k) {
    const std::size_t i = at(rng);
    if (std::abs(points[i].x() - clean.edge->edge.x()) < 1.0) continue;  // not on the edge itself
    for (std::size_t j = i; j < i + 1 + k % 3; ++j) points[j].y() -= 4.0 + k % 5;
  }
  // 2 mm of missing data 6 mm from the edge.
  std::erase_if(points, [&](const Point& p) {
    const double d = std::abs(p.x() - clean.edge->edge.x());
    return d > 6.0 && d < 8.0;
  });
  const Result dirty = detect_lap_edge(points, {});
  ASSERT_TRUE(dirty.edge.has_value()) << dirty.message;
  EXPECT_NEAR((dirty.edge->edge - clean.edge->edge).norm(), 0.0, 0.02);
  EXPECT_GT(dirty.edge->confidence, 0.7);
}

TEST(LapSeamDetector, AFlatSheetHasNoSeam) {
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0, 0.02);
  std::vector<Point> points;
  for (double y = -30; y < 30; y += 0.06) points.emplace_back(y, 0.02 * y + noise(rng));
  const Result r = detect_lap_edge(points, {});
  EXPECT_FALSE(r.edge.has_value());
  EXPECT_NE(r.message.find("no lap joint in view"), std::string::npos) << r.message;
}

TEST(LapSeamDetector, GarbageGivesNoConfidentEdge) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> z(-20, 20);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Point> points;
    for (int k = 0; k < 1000; ++k) points.emplace_back(-30 + k * 0.06, z(rng));
    const Result r = detect_lap_edge(points, {});
    if (r.edge) {
      EXPECT_LT(r.edge->confidence, 0.3) << trial << ": " << r.message;
    }
  }
  EXPECT_FALSE(detect_lap_edge(std::vector<Point>{}, {}).edge.has_value());
}

// Two steps in view (a second sheet edge, a fixture): reported, with a low confidence.
TEST(LapSeamDetector, TwoCandidateEdgesLowerTheConfidence) {
  std::vector<Point> points;
  std::mt19937 rng(12);
  std::normal_distribution<double> noise(0, 0.02);
  for (double y = -30; y < 30; y += 0.06) {
    const double z = y < -10 ? 0.0 : (y < 10 ? 2.0 : 4.0);
    points.emplace_back(y, z + noise(rng));
  }
  const Result r = detect_lap_edge(points, {});
  ASSERT_TRUE(r.edge.has_value()) << r.message;
  EXPECT_EQ(r.edge->candidates, 2u);
  EXPECT_LT(r.edge->confidence, 0.35);
  EXPECT_NE(r.message.find("2 candidate edges"), std::string::npos) << r.message;
}

// A step much thinner than the sheet (a scratch, a tape edge) is not confidently the lap edge.
TEST(LapSeamDetector, AStepThinnerThanTheSheetIsDoubted) {
  std::vector<Point> points;
  for (double y = -20; y < 20; y += 0.06) points.emplace_back(y, y < 0 ? 0.0 : 0.7);
  const Result r = detect_lap_edge(points, {});
  ASSERT_TRUE(r.edge.has_value());
  EXPECT_LT(r.edge->confidence, 0.35);
  EXPECT_NE(r.message.find("thinner than"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace seamtrack::lap_seam
