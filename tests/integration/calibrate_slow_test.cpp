// `seamtrack calibrate` cases that take longer (label slow): the 5 % dirty plate, the large plate,
// and image mode (rendered 8-bit frames through the line extraction instead of profile mode).
#include <cmath>

#include "calibrate_fixture.hpp"
#include "seamtrack/world/cone_plate.hpp"
#include "seamtrack/world/scene.hpp"

namespace calibrate_test {
namespace {

TEST_F(Calibrate, FivePercentDirtyConesAreRejectedByNameAndTheTargetsStillHold) {
  // The world's plate has 22 corrupted regular holes (cone-plate-small-dirty.yaml: half plugged,
  // half with a 0.3 mm burr); the detector describes the clean plate, as a user's file would.
  const json j = calibrate(edited("calibrate-small-plate.yaml", "  scene: cone-plate-small\n",
                                  "  scene: cone-plate-small-dirty\n"));
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  // 0.0075 mm (0.024 before the centres' height came from the ring around each hole).
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.012);
  // Every burr hole is named among the rejected points (in most of the scans that saw it).
  auto loaded = seamtrack::world::load_scene("cone-plate-small-dirty");
  ASSERT_TRUE(loaded) << loaded.error().message;
  const auto plate = std::dynamic_pointer_cast<const seamtrack::world::ConePlate>(*loaded);
  ASSERT_TRUE(plate);
  const std::string rejected = j["rejected_points"].dump();
  int burrs = 0;
  for (const auto& hole : plate->holes()) {
    if (hole.defect != seamtrack::world::ConePlate::Defect::burr) continue;
    ++burrs;
    EXPECT_NE(
        rejected.find("hole (" + std::to_string(hole.i) + ", " + std::to_string(hole.j) + ")"),
        std::string::npos)
        << "burr hole (" << hole.i << ", " << hole.j << ") not rejected";
  }
  EXPECT_EQ(burrs, 11);
  std::printf("%zu rejected points, hold-out RMS %.4f / %.4f / %.4f mm\n",
              j["rejected_points"].size(), j["truth"]["holdout_rms_mm"]["x"].get<double>(),
              j["truth"]["holdout_rms_mm"]["y"].get<double>(),
              j["truth"]["holdout_rms_mm"]["z"].get<double>());
}

TEST_F(Calibrate, LargePlateConvergesAndMeetsTheTargets) {
  const json j = calibrate(fs::path(kSourceDir) / "examples/cells/calibrate-large-plate.yaml");
  print(j);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_TRUE(j["accepted"].get<bool>()) << j["warnings"].dump(1);
  EXPECT_GT(j["reference_points"].get<int>(), 1000);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  // 0.0076 mm on this seed (0.040 before the centres' height came from the ring around each hole).
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.02);
}

// Seed 9's head, 10 deg about X at the working distance: the top surface's first guess once took a
// plane through the plate's near half only (its inliers nearer the sensor along the sensor's
// axis), so the scan lost every cone and the calibration was not accepted. Levels are now
// compared along the best plane's normal.
TEST_F(Calibrate, LargePlateSeed9SeesEveryPose) {
  const json j = calibrate(edited("calibrate-large-plate.yaml", "seed: 7", "seed: 9"));
  print(j);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_TRUE(j["accepted"].get<bool>()) << j["warnings"].dump(1);
  EXPECT_EQ(j["warnings"].dump().find("no cone indexed"), std::string::npos)
      << j["warnings"].dump(1);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.02);
}

TEST_F(Calibrate, ImageModeThroughTheLineExtractionMeetsTheSmallPlateTargets) {
  const json j = calibrate(
      edited("calibrate-small-plate.yaml", "params: { mode: profile }", "params: { mode: image }"));
  print(j);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_GT(j["reference_points"].get<int>(), 5000);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  // 0.0074 mm, as in profile mode.
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.012);
}

// The plate's pose in the base (the user frame) is where the calibration's base-frame error shows:
// the hold-out in the plate frame does not see it, `truth.holdout_base_rms_mm` does. The paper's
// +-10 deg, always the same way round, fix the hand-eye against the user frame poorly; the
// welding plan (+-30 deg, half the passes turned about the plate's normal) fixes it along all
// three axes (docs/calibration.md, "Turning the sensor").
TEST_F(Calibrate, TheWeldingPlanFixesTheHandEyeInTheBaseFrameBetterThanThePapers) {
  const json paper = calibrate(fs::path(kSourceDir) / "examples/cells/calibrate-small-plate.yaml");
  const json wide =
      calibrate(fs::path(kSourceDir) / "examples/cells/calibrate-small-plate-wide.yaml");
  ASSERT_TRUE(paper.is_object() && wide.is_object());
  EXPECT_TRUE(wide["converged"].get<bool>());
  EXPECT_TRUE(wide["accepted"].get<bool>()) << wide["warnings"].dump(1);
  EXPECT_EQ(wide["poses"].get<int>(), 15);
  EXPECT_TRUE(wide["plan"]["turned"].get<bool>());
  EXPECT_FALSE(paper["plan"]["turned"].get<bool>());
  const json& base = wide["truth"]["holdout_base_rms_mm"];
  const json& paper_base = paper["truth"]["holdout_base_rms_mm"];
  std::printf(
      "hold-out in the base frame X / Y / Z: paper's plan %.4f / %.4f / %.4f mm, "
      "welding plan %.4f / %.4f / %.4f mm\n",
      paper_base["x"].get<double>(), paper_base["y"].get<double>(), paper_base["z"].get<double>(),
      base["x"].get<double>(), base["y"].get<double>(), base["z"].get<double>());
  // Measured (seed 7): paper 0.0072 / 0.0400 / 0.0539 mm, welding plan 0.0104 / 0.0128 / 0.0074.
  // Over seeds 1-20 the welding plan's worst were 0.020 / 0.025 / 0.042 mm.
  EXPECT_LE(base["x"].get<double>(), 0.02);
  EXPECT_LE(base["y"].get<double>(), 0.02);
  EXPECT_LE(base["z"].get<double>(), 0.02);
  EXPECT_LT(base["y"].get<double>(), 0.5 * paper_base["y"].get<double>());
  EXPECT_LT(base["z"].get<double>(), 0.5 * paper_base["z"].get<double>());
  EXPECT_LE(wide["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  EXPECT_LE(wide["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.02);
}

}  // namespace
}  // namespace calibrate_test
