#include "seamtrack/tracking/path.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace seamtrack::tracking {
namespace {

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

TEST(SeamPath, ProjectsAPointOntoAStraightSeamByHand) {
  auto path = SeamPath::straight({0, 0, 0}, {100, 0, 0}, kUp);
  ASSERT_TRUE(path) << path.error().what();
  // The frame: X along the seam, Z down into the material, Y = Z × X = −Y of the base.
  const Pose f = path->frame_at(30);
  EXPECT_TRUE(f.linear().col(1).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE(f.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1)));
  const PathProjection p = path->project({30, 2, 1});
  EXPECT_DOUBLE_EQ(p.s_mm, 30);
  EXPECT_DOUBLE_EQ(p.lateral_mm, -2);
  EXPECT_DOUBLE_EQ(p.vertical_mm, 1);
  EXPECT_TRUE(p.inside);
  EXPECT_TRUE(path->offset_at(30, -2, 1).isApprox(Eigen::Vector3d(0, 2, 1)));
  // Beyond the ends the seam extends straight on, flagged outside.
  const PathProjection before = path->project({-5, 0, 0});
  EXPECT_DOUBLE_EQ(before.s_mm, -5);
  EXPECT_FALSE(before.inside);
}

TEST(SeamPath, RefusesPointsThatDoNotAdvanceOrHaveNoFrame) {
  auto back =
      SeamPath::make({{0, {0, 0, 0}, {1, 0, 0}, kUp, 1}, {0, {1, 0, 0}, {1, 0, 0}, kUp, 1}});
  ASSERT_FALSE(back);
  EXPECT_NE(back.error().message.find("does not increase"), std::string::npos);
  auto parallel =
      SeamPath::make({{0, {0, 0, 0}, {0, 0, 1}, kUp, 1}, {1, {0, 0, 1}, {0, 0, 1}, kUp, 1}});
  ASSERT_FALSE(parallel);
  EXPECT_NE(parallel.error().message.find("parallel"), std::string::npos);
  EXPECT_FALSE(SeamPath::straight({1, 2, 3}, {1, 2, 3}, kUp));
}

// A quarter circle of radius 100 mm in the XY plane, as a polyline of 1° chords.
SeamPath arc() {
  std::vector<PathPoint> points;
  double s = 0;
  for (int i = 0; i <= 90; ++i) {
    const double a = i * std::numbers::pi / 180;
    const Eigen::Vector3d p(100 * std::sin(a), 100 - 100 * std::cos(a), 0);
    if (i > 0) s += (p - points.back().position).norm();
    points.push_back({s, p, {std::cos(a), std::sin(a), 0}, kUp, 1});
  }
  return *SeamPath::make(std::move(points));
}

TEST(SeamPath, ProjectionWithAHintFindsTheSameNearestPointAsAFullSearch) {
  const SeamPath path = arc();
  std::size_t hint = 0;
  for (int i = 0; i <= 60; ++i) {
    const double a = 1.5 * i * std::numbers::pi / 180;
    // 0.7 mm outside the circle (+Y of the path frame, −Y of the base at the start) and 0.2 mm up.
    const Eigen::Vector3d p(100.7 * std::sin(a), 100 - 100.7 * std::cos(a), 0.2);
    const PathProjection with_hint = path.project(p, hint);
    const PathProjection full = path.project(p);
    EXPECT_NEAR(with_hint.s_mm, full.s_mm, 1e-9);
    EXPECT_NEAR(with_hint.s_mm, 100 * a, 0.02);
    EXPECT_NEAR(with_hint.lateral_mm, 0.7, 0.005);  // 1° chords of R100 sag by 3.8 µm
    EXPECT_NEAR(with_hint.vertical_mm, 0.2, 1e-9);
  }
}

// Edge points along a straight seam from (0, 5, 2) in direction (1, 0.02, 0): Gaussian noise,
// every 20th point a spatter outlier 1.5 mm off, and a sheet normal tilted 2° about X.
std::vector<EdgeSample> noisy_seam(double sigma, double step, double length, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  const Eigen::Vector3d origin(0, 5, 2), direction = Eigen::Vector3d(1, 0.02, 0).normalized();
  const Eigen::Vector3d normal(0, -std::sin(0.035), std::cos(0.035));
  std::vector<EdgeSample> samples;
  for (int i = 0; i * step <= length + 1e-9; ++i) {
    Eigen::Vector3d p = origin + i * step * direction;
    p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i % 20 == 7) p.y() += 1.5;
    samples.push_back({p, normal, 0.9});
  }
  return samples;
}

double distance_to_line(const Eigen::Vector3d& p) {
  const Eigen::Vector3d origin(0, 5, 2), direction = Eigen::Vector3d(1, 0.02, 0).normalized();
  const Eigen::Vector3d d = p - origin;
  return (d - d.dot(direction) * direction).norm();
}

TEST(TeachPath, SmoothsNoisyEdgePointsAndLeavesSpatterOut) {
  const auto samples = noisy_seam(0.03, 0.1, 200, 1);
  auto taught = teach_path(samples, TeachOptions{});
  ASSERT_TRUE(taught) << taught.error().what();
  const SeamPath& path = taught->path;
  EXPECT_NEAR(path.length_mm(), 200, 1.5);
  EXPECT_NEAR(static_cast<double>(path.points().size()), 201, 1);  // 1 mm steps
  double worst = 0;
  for (const PathPoint& p : path.points()) {
    worst = std::max(worst, distance_to_line(p.position));
    EXPECT_GT(p.confidence, 0.6);
    EXPECT_NEAR(p.normal.dot(Eigen::Vector3d(0, -std::sin(0.035), std::cos(0.035))), 1, 1e-3);
    EXPECT_NEAR(p.tangent.dot(Eigen::Vector3d(1, 0.02, 0).normalized()), 1, 1e-3);
  }
  // 41 points per 4 mm window with σ 0.03 mm: the fit is good to about 0.01 mm.
  EXPECT_LT(worst, 0.03);
  // Every 20th point (1.5 mm off) is an outlier; the rest are used.
  const std::size_t spatter = (samples.size() + 12) / 20;
  EXPECT_EQ(taught->used, samples.size() - spatter);
  EXPECT_NEAR(taught->residual_rms_mm, 0.03 * std::sqrt(2.0), 0.01);
  EXPECT_EQ(taught->weak_points, 0u);
}

TEST(TeachPath, AStretchWithoutEdgePointsIsTaughtWithNoConfidence) {
  auto samples = noisy_seam(0.02, 0.1, 200, 2);
  std::erase_if(samples,
                [](const EdgeSample& e) { return e.point.x() > 100 && e.point.x() < 110; });
  auto taught = teach_path(samples, TeachOptions{});
  ASSERT_TRUE(taught) << taught.error().what();
  std::size_t zero_inside = 0;
  for (const PathPoint& p : taught->path.points()) {
    if (p.position.x() > 102 && p.position.x() < 108) {
      EXPECT_EQ(p.confidence, 0) << p.s_mm;
    }
    if (p.confidence == 0) ++zero_inside;
    if (p.position.x() < 95 || p.position.x() > 115) {
      EXPECT_GT(p.confidence, 0.6) << p.s_mm;
    }
  }
  EXPECT_GE(zero_inside, 2u);
  EXPECT_GE(taught->weak_points, 2u);
}

TEST(TeachPath, RefusesTooFewConfidentPointsAndSaysWhy) {
  auto samples = noisy_seam(0.02, 0.1, 50, 3);
  for (EdgeSample& e : samples) e.confidence = 0.2;
  auto taught = teach_path(samples, TeachOptions{});
  ASSERT_FALSE(taught);
  EXPECT_NE(taught.error().message.find("confidence of at least 0.5"), std::string::npos);
  TeachOptions bad;
  bad.step_mm = 0;
  EXPECT_FALSE(teach_path(noisy_seam(0.02, 0.1, 50, 3), bad));
}

TEST(TorchPose, AnglesTiltTheApproachAsDocumented) {
  auto path = SeamPath::straight({0, 0, 0}, {100, 0, 0}, kUp);
  ASSERT_TRUE(path);
  const Pose square = torch_pose(*path, 10, 0, 0);
  EXPECT_TRUE(square.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(square.translation().isApprox(Eigen::Vector3d(10, 0, 0)));
  // A 10° push angle points the torch forward, along the travel.
  const Eigen::Vector3d push = torch_pose(*path, 10, 0, 10).linear().col(2);
  EXPECT_NEAR(push.x(), std::sin(10 * std::numbers::pi / 180), 1e-12);
  // A 45° work angle about the travel tilts it across the seam.
  const Eigen::Vector3d work = torch_pose(*path, 10, 45, 0).linear().col(2);
  EXPECT_NEAR(std::abs(work.y()), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(work.x(), 0, 1e-12);
}

TEST(PathFiles, JsonRoundTripsAndAnUnknownVersionIsRefused) {
  auto taught = teach_path(noisy_seam(0.02, 0.1, 60, 4), TeachOptions{});
  ASSERT_TRUE(taught);
  const auto dir = std::filesystem::temp_directory_path() / "seamtrack-path-test";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(write_path_json(dir / "path.json", *taught, 0, 5));
  ASSERT_TRUE(write_path_csv(dir / "path.csv", *taught, 0, 5));
  auto back = read_path_json(dir / "path.json");
  ASSERT_TRUE(back) << back.error().what();
  ASSERT_EQ(back->points().size(), taught->path.points().size());
  for (std::size_t i = 0; i < back->points().size(); ++i) {
    EXPECT_NEAR(back->points()[i].s_mm, taught->path.points()[i].s_mm, 1e-12);
    EXPECT_TRUE(back->points()[i].position.isApprox(taught->path.points()[i].position, 1e-12));
  }
  std::ifstream csv(dir / "path.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "s_mm,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg,confidence");
  std::ofstream(dir / "v2.json") << R"({"format": "seamtrack-path", "version": 2, "points": []})";
  auto v2 = read_path_json(dir / "v2.json");
  ASSERT_FALSE(v2);
  EXPECT_NE(v2.error().message.find("version 2"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace seamtrack::tracking
