// The cone detector on scans rendered by the virtual cell's renderer (profile mode): every indexed
// centre must be the right hole, and its observation (u, v, pose) must map back onto its
// reference point through the true parameters.
#include "cone_detector.hpp"
#include "huge_pages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include "seamtrack/virtual/renderer.hpp"
#include "seamtrack/virtual/world.hpp"
#include "seamtrack/world/scene.hpp"

namespace seamtrack::cone_plate {
namespace {

using virtual_cell::NoiseModel;

std::shared_ptr<const world::ConePlate> plate(const std::string& name) {
  auto scene = world::load_scene(name);
  EXPECT_TRUE(scene) << scene.error().message;
  return std::dynamic_pointer_cast<const world::ConePlate>(*scene);
}

// The true sensor with the user frame at the identity: the plate frame is the base frame.
model::Parameters truth() {
  model::Parameters p = virtual_cell::perturbed_sensor(virtual_cell::virtual_head_datasheet(), 3);
  model::set_user_frame_pose(p, Pose::Identity());
  return p;
}

// A level pass along +X at height `height_mm` above the working point, through y = `y_mm`,
// rendered with `noise`: one profile every `step_mm`.
Scan scan_pass(const std::shared_ptr<const world::ConePlate>& scene, const model::Parameters& t,
               double y_mm, double height_mm = 0, double step_mm = 0.2,
               const NoiseModel& noise = NoiseModel::none()) {
  const virtual_cell::LaserRenderer renderer(scene, t, virtual_cell::CameraSettings{}, noise, 5);
  const Pose flange_from_sensor = model::hand_eye_pose(t).inverse();
  const double half = scene->geometry().size_mm.x() / 2 + 4;
  Scan scan;
  std::vector<virtual_cell::StripeColumn> columns;
  std::uint64_t frame = 0;
  for (double x = -half; x <= half; x += step_mm, ++frame) {
    Pose sensor = Pose::Identity();
    sensor.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // X along travel, Z down
    sensor.translation() = Eigen::Vector3d(x, y_mm, height_mm);
    renderer.trace(sensor, columns);
    Profile profile;
    profile.frame_id = frame;
    renderer.profile(columns, frame, profile.points);
    scan.profiles.push_back(std::move(profile));
    scan.poses.push_back({Timestamp{}, sensor * flange_from_sensor});
  }
  return scan;
}

// A pass along +X over the small plate with the sensor turned 10 deg about X, `distance_mm`
// beyond the working point along its axis, through y = `y_mm`: one profile every `step_mm`.
Scan tilted_pass(const std::shared_ptr<const world::ConePlate>& scene, const model::Parameters& t,
                 const NoiseModel& noise, double distance_mm, double y_mm, double step_mm) {
  const virtual_cell::LaserRenderer renderer(scene, t, virtual_cell::CameraSettings{}, noise, 5);
  const Pose flange_from_sensor = model::hand_eye_pose(t).inverse();
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(10 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Scan scan;
  std::vector<virtual_cell::StripeColumn> columns;
  for (double x = -55; x <= 55; x += step_mm) {
    Pose sensor = Pose::Identity();
    sensor.linear() = tilt * Eigen::Vector3d(1, -1, -1).asDiagonal();
    sensor.translation() = Eigen::Vector3d(x, y_mm, 0) + tilt * Eigen::Vector3d(0, 0, distance_mm);
    renderer.trace(sensor, columns);
    Profile profile;
    renderer.profile(columns, scan.profiles.size(), profile.points);
    scan.profiles.push_back(std::move(profile));
    scan.poses.push_back({Timestamp{}, sensor * flange_from_sensor});
  }
  return scan;
}

// The distance of an observation's point, measured through the parameters `p`, from its
// reference.
double observation_error(const model::Parameters& p, const DetectedHole& h) {
  return (model::user_point(p.data(), h.flange_in_base, h.u_px, h.v_px) - h.reference_mm).norm();
}

TEST(ConeDetector, IndexesEverySmallPlateConeInViewAndItsObservationMapsOntoTheReference) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  const ScanDetection d = detect_cones(*small, scan_pass(small, t, 0.0), t);
  ASSERT_TRUE(d.indexed) << d.message;
  // The line (about 120 mm at the working distance) spans the plate: all 437 holes.
  EXPECT_EQ(d.count(Verdict::indexed), 437) << d.message;
  double worst = 0;
  for (const DetectedHole& h : d.holes) {
    if (h.verdict != Verdict::indexed) continue;
    // The right hole: its measured centre is on the true one.
    EXPECT_LT((h.centre_base - small->hole(h.i, h.j).centre).norm(), 0.02) << h.i << "," << h.j;
    worst = std::max(worst, observation_error(t, h));
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_LT(d.surface_sigma_mm, 0.001);
}

// The lowest y the laser line reaches in a scan (the plate frame is the base frame here).
double line_end_y(const Scan& scan, const model::Parameters& p) {
  const model::Triangulator model(p);
  const Pose hand_eye = model::hand_eye_pose(p);
  double end = 1e9;
  for (std::size_t k = 0; k < scan.profiles.size(); ++k)
    for (const ProfilePoint& point : scan.profiles[k].points) {
      const Eigen::Vector3d x =
          scan.poses[k].pose * (hand_eye * model.sensor_point(point.u, point.v));
      if (x.z() > -1) end = std::min(end, x.y());  // on the plate, not the floor
    }
  return end;
}

TEST(ConeDetector, RejectsTheHolesTheLineEndCuts) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  // Shift the pass so that the line ends on the centres of the row at y = -12 mm.
  const double y = 50.0 - (line_end_y(scan_pass(small, t, 50.0), t) + 12.0);
  const Scan scan = scan_pass(small, t, y);
  ASSERT_NEAR(line_end_y(scan, t), -12.0, 0.5);
  const ScanDetection d = detect_cones(*small, scan, t);
  ASSERT_TRUE(d.indexed) << d.message;
  EXPECT_GE(d.count(Verdict::partial), 20) << d.message;
  // What is indexed is whole: the rows from y = -8 mm up, 12 rows of 23.
  EXPECT_EQ(d.count(Verdict::indexed), 12 * 23) << d.message;
  for (const DetectedHole& h : d.holes)
    if (h.verdict == Verdict::indexed) {
      EXPECT_GT(h.centre_base.y(), -8.5) << h.j;
    }
}

TEST(ConeDetector, IndexesTheLargePlate) {
  const auto large = plate("cone-plate-large");
  const model::Parameters t = truth();
  const ScanDetection d = detect_cones(*large, scan_pass(large, t, 15.0, 0, 0.5), t);
  ASSERT_TRUE(d.indexed) << d.message;
  EXPECT_GE(d.count(Verdict::indexed), 30) << d.message;
  for (const DetectedHole& h : d.holes)
    if (h.verdict == Verdict::indexed) {
      EXPECT_LT(observation_error(t, h), 0.03) << h.i << "," << h.j;
    }
}

TEST(ConeDetector, IndexesCorrectlyWithTheDatasheetInsteadOfTheTruth) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  model::Parameters nominal = virtual_cell::virtual_head_datasheet();
  const ScanDetection d = detect_cones(*small, scan_pass(small, t, 0.0), nominal);
  ASSERT_TRUE(d.indexed) << d.message;
  EXPECT_EQ(d.count(Verdict::indexed), 437) << d.message;
  double worst = 0;
  for (const DetectedHole& h : d.holes)
    if (h.verdict == Verdict::indexed) worst = std::max(worst, observation_error(t, h));
  // The centre is found in a slightly distorted copy of the plate; through the truth the
  // observation still lands close to its hole, which the re-detection then tightens.
  EXPECT_LT(worst, 0.15);
}

// What makes the calibration's rounds converge: an observation made with wrong parameters
// should still map onto its hole through the true ones (the detection is then nearly invariant to
// the parameters, and the solver's derivatives are those of the observations). The datasheet
// bends the measured plate; the height of a plane fitted to the whole scan at a hole moves with
// the parameters unlike the hole's own surface, so the centre's height comes from the ring of
// surface around each hole.
TEST(ConeDetector, WithTheDatasheetTheRingKeepsTheObservationsOnTheirHolesThroughTheTruth) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  model::Parameters nominal = virtual_cell::virtual_head_datasheet();
  model::set_user_frame_pose(nominal, Pose::Identity());
  // Tilted 10 deg about X, 30 mm nearer than the working point.
  const Scan scan = tilted_pass(small, t, NoiseModel::none(), -30, 0, 0.2);
  // Through the truth: the rms error of the indexed observations, and of its height part.
  struct Errors {
    double rms = 0, height = 0;
  };
  auto errors = [&](const ScanDetection& d) {
    EXPECT_TRUE(d.indexed) << d.message;
    double sum = 0, sum_height = 0;
    int n = 0;
    for (const DetectedHole& h : d.holes) {
      if (h.verdict != Verdict::indexed) continue;
      const Eigen::Vector3d e =
          model::user_point(t.data(), h.flange_in_base, h.u_px, h.v_px) - h.reference_mm;
      sum += e.squaredNorm(), sum_height += e.z() * e.z(), ++n;
    }
    EXPECT_GE(n, 300) << d.message;
    return Errors{std::sqrt(sum / std::max(n, 1)), std::sqrt(sum_height / std::max(n, 1))};
  };
  DetectorOptions without;
  without.ring_height = false;
  const ScanDetection with_plane = detect_cones(*small, scan, nominal, without);
  const ScanDetection with_ring = detect_cones(*small, scan, nominal);
  EXPECT_EQ(with_ring.ring_fallbacks, 0) << with_ring.message;
  const auto [plane, plane_height] = errors(with_plane);
  const auto [ring, ring_height] = errors(with_ring);
  // The rounds' path: re-measured on an earlier segmentation (here the truth's) with the datasheet.
  Segmentation segmentation;
  detect_cones(*small, scan, t, {}, &segmentation);
  const ScanDetection again = redetect_cones(*small, scan, nominal, segmentation);
  EXPECT_EQ(again.ring_fallbacks, 0) << again.message;
  const auto [again_rms, again_height] = errors(again);
  std::printf(
      "through the truth, rms: scan's plane %.4f mm (height %.4f), ring %.4f mm (height %.4f), "
      "re-measured %.4f mm (height %.4f)\n",
      plane, plane_height, ring, ring_height, again_rms, again_height);
  EXPECT_LT(again_height, 0.002);
  // Measured: 0.0406 mm (height 0.0402) from the scan's plane, 0.0058 mm (height 0.0001) from
  // the ring. What is left is across the scan: a free cone angle or the ring's tilt do not move it.
  EXPECT_GT(plane_height, 0.02);
  EXPECT_LT(ring_height, 0.002);
  EXPECT_LT(ring, 0.25 * plane);
}

TEST(ConeDetector, NoiseMovesTheCentresByHundredthsOfAMillimetre) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  const ScanDetection d =
      detect_cones(*small, scan_pass(small, t, 0.0, 0, 0.2, NoiseModel::paper()), t);
  ASSERT_TRUE(d.indexed) << d.message;
  EXPECT_GE(d.count(Verdict::indexed), 240) << d.message;
  double sum = 0;
  int n = 0;
  for (const DetectedHole& h : d.holes)
    if (h.verdict == Verdict::indexed) sum += std::pow(observation_error(t, h), 2), ++n;
  EXPECT_LT(std::sqrt(sum / n), 0.02);
}

TEST(ConeDetector, FarAndTiltedWithPaperNoiseStillIndexesTheWholePlate) {
  // 60 mm beyond the working point, tilted 10 deg about X: the line is twice the plate's width
  // (the floor is most of the scan) and the far walls are partly hidden; each hole must still be
  // one region (closing), not fragments that index twice.
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  const Scan scan = tilted_pass(small, t, NoiseModel::paper(), 60, 2.67, 0.14);
  const ScanDetection d = detect_cones(*small, scan, t);
  EXPECT_EQ(d.count(Verdict::indexed), 437) << d.message;
  EXPECT_EQ(d.count(Verdict::ambiguous), 0) << d.message;
}

TEST(ConeDetector, RefusesToIndexWithoutTheThreeLargeHoles) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  const ScanDetection d = detect_cones(*small, scan_pass(small, t, -75.0), t);
  EXPECT_FALSE(d.indexed);
  EXPECT_EQ(d.count(Verdict::indexed), 0);
  EXPECT_NE(d.message.find("three large holes"), std::string::npos) << d.message;
}

TEST(ConeDetector, APlateFileThatDoesNotMatchTheScanIndexesNothingOrLittle) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  const Scan scan = scan_pass(small, t, 0.0);
  // The large plate's file on the small plate's scan: no hole has its sizes.
  const ScanDetection d = detect_cones(*plate("cone-plate-large"), scan, t);
  EXPECT_EQ(d.count(Verdict::indexed), 0) << d.message;
}

TEST(ConeDetector, AScanWithoutThePlateSaysSo) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  const ScanDetection d = detect_cones(*small, scan_pass(small, t, 300.0), t);
  EXPECT_FALSE(d.indexed);
  EXPECT_FALSE(d.message.empty());
}

}  // namespace
}  // namespace seamtrack::cone_plate

namespace seamtrack::cone_plate {
namespace {

// The re-detection of the calibration rounds: on the first detection's segmentation, with other
// parameters, it must find what a fresh detection with those parameters finds.
TEST(ConeDetector, ReMeasuringOnAnEarlierSegmentationMatchesAFreshDetection) {
  const auto small = plate("cone-plate-small");
  const model::Parameters t = truth();
  const Scan scan = scan_pass(small, t, 0.0, 0, 0.2, NoiseModel::paper());
  model::Parameters start = virtual_cell::virtual_head_datasheet();  // what round 1 starts from
  model::set_user_frame_pose(start, Pose::Identity());
  Segmentation segmentation;
  const ScanDetection first = detect_cones(*small, scan, start, {}, &segmentation);
  ASSERT_TRUE(first.indexed) << first.message;
  EXPECT_FALSE(segmentation.surface.empty());
  EXPECT_GT(segmentation.holes.size(), 400u);

  // Refined parameters (here the truth): re-measured on the old segmentation vs detected afresh.
  const ScanDetection again = redetect_cones(*small, scan, t, segmentation);
  const ScanDetection fresh = detect_cones(*small, scan, t);
  ASSERT_TRUE(again.indexed) << again.message;
  EXPECT_EQ(again.count(Verdict::indexed), fresh.count(Verdict::indexed));
  std::map<std::pair<int, int>, const DetectedHole*> by_index;
  for (const DetectedHole& h : fresh.holes)
    if (h.verdict == Verdict::indexed) by_index[{h.i, h.j}] = &h;
  double worst_px = 0, worst_mm = 0, sum_sq_mm = 0;
  int matched = 0;
  for (const DetectedHole& h : again.holes) {
    if (h.verdict != Verdict::indexed) continue;
    const auto it = by_index.find({h.i, h.j});
    if (it == by_index.end()) continue;
    ++matched;
    const double d = (h.centre_base - it->second->centre_base).norm();
    worst_mm = std::max(worst_mm, d);
    sum_sq_mm += d * d;
    worst_px = std::max(worst_px, std::hypot(h.u_px - it->second->u_px, h.v_px - it->second->v_px));
  }
  const double rms_mm = std::sqrt(sum_sq_mm / std::max(matched, 1));
  std::printf("re-measured %d cones: centre difference rms %.5f mm, worst %.5f mm (%.3f px)\n",
              matched, rms_mm, worst_mm, worst_px);
  EXPECT_GE(matched, fresh.count(Verdict::indexed) - 2);
  // Measured 0.0064 mm from the datasheet's segmentation: a tenth of the observations' own
  // scatter (0.08 mm), as rim points near the threshold fall on the other side.
  EXPECT_LT(rms_mm, 0.01);
  EXPECT_LT(worst_mm, 0.04);
  // And the re-measured observations are as good as the fresh ones.
  double sum = 0;
  for (const DetectedHole& h : again.holes)
    if (h.verdict == Verdict::indexed) sum += observation_error(t, h);
  EXPECT_LT(sum / again.count(Verdict::indexed), 0.02);
}

}  // namespace
}  // namespace seamtrack::cone_plate

namespace seamtrack::cone_plate {
namespace {

TEST(PointRuns, KeepEveryPointInOrderAndPackRunsOfEvenSteps) {
  // A hole's points (consecutive), a ring's (every other one), a gap, a merged piece out of order.
  const std::vector<PointRef> refs = {{3, 10}, {3, 11}, {3, 12}, {3, 13}, {3, 20}, {3, 22},
                                      {3, 24}, {4, 5},  {4, 6},  {4, 9},  {2, 1},  {4, 8}};
  std::vector<PointRun> runs;
  for (PointRef ref : refs) append_point(runs, ref);
  EXPECT_EQ(runs.size(), 6u);  // 10-13 | 20-24 by 2 | 5-6 | 9 | (2) 1 | (4) 8
  EXPECT_EQ(point_count(runs), refs.size());
  std::vector<PointRef> back;
  for_each_point(runs, [&](PointRef ref) { back.push_back(ref); });
  ASSERT_EQ(back.size(), refs.size());
  for (std::size_t k = 0; k < refs.size(); ++k) {
    EXPECT_EQ(back[k].row, refs[k].row) << k;
    EXPECT_EQ(back[k].index, refs[k].index) << k;
  }
}

TEST(HugePageAllocator, LargeBlocksAreAlignedTo2MBAndUsableSmallOnesAreOrdinary) {
  std::vector<double, HugePageAllocator<double>> large(3 << 20, 1.5);  // 24 MB
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large.data()) % HugePageAllocator<double>::kHugePage,
            0u);
  large.back() = 2.5;
  large.resize(large.size() + 1000, 3.5);  // grows into a new mapping, the old one given back
  EXPECT_EQ(large.front(), 1.5);
  EXPECT_EQ(large[(3 << 20) - 1], 2.5);
  EXPECT_EQ(large.back(), 3.5);
  std::vector<int, HugePageAllocator<int>> small(100, 7);
  EXPECT_EQ(small[99], 7);
}

}  // namespace
}  // namespace seamtrack::cone_plate
