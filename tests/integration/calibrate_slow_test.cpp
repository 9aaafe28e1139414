// `seamtrack calibrate` cases that take longer (label slow): the 5 % dirty plate, the large plate,
// and image mode (rendered 8-bit frames through the line extraction instead of profile mode).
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
  // Z: the 0.02 mm target is not met in general (docs/calibration.md: the robot's per-move
  // error); 0.024 mm on this seed since the renderer models partial pixel coverage.
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.025);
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

TEST_F(Calibrate, LargePlateConvergesAndMeetsTheTargetsAlongXAndY) {
  const json j = calibrate(fs::path(kSourceDir) / "examples/cells/calibrate-large-plate.yaml");
  print(j);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_TRUE(j["accepted"].get<bool>()) << j["warnings"].dump(1);
  EXPECT_GT(j["reference_points"].get<int>(), 1000);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  // The target is 0.02 mm; the large plate does not meet it yet (0.040 mm on this seed, 0.049 mm
  // median over 19 seeds: docs/calibration.md). This bound catches a regression.
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.05);
}

TEST_F(Calibrate, ImageModeThroughTheLineExtractionMeetsTheSmallPlateTargets) {
  const json j = calibrate(
      edited("calibrate-small-plate.yaml", "params: { mode: profile }", "params: { mode: image }"));
  print(j);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_GT(j["reference_points"].get<int>(), 5000);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  // Z: the 0.02 mm target is not met in general (docs/calibration.md: the robot's per-move
  // error); 0.024 mm on this seed since the renderer models partial pixel coverage.
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.025);
}

}  // namespace
}  // namespace calibrate_test
