// `seamtrack calibrate` end to end on the virtual cell, profile mode (the default suite): the
// issue's targets on the small plate's hold-out poses, the acceptance interface of the JSON, the
// files, the history, and the refusals that must leave the last good calibration in place.
#include "calibrate_fixture.hpp"

namespace calibrate_test {
namespace {

TEST_F(Calibrate, SmallPlateFromTheDatasheetMeetsTheHoldOutTargets) {
  const fs::path cell =
      manifest("calibrate-small-plate.yaml", "  plate_pose: [603, -2, 1, 0, 0, 0.5]\n");
  const json j = calibrate(cell);
  ASSERT_TRUE(j.is_object());
  print(j);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"].dump(1);
  EXPECT_LT(j["dev_mm"].get<double>(), 0.1);
  EXPECT_EQ(j["poses"].get<int>(), 15);
  EXPECT_GT(j["reference_points"].get<int>(), 3000);
  for (const char* axis : {"x", "y", "z"})
    for (const char* stat : {"mean", "std", "min", "max"})
      EXPECT_TRUE(j["residuals_mm"][axis][stat].is_number()) << axis << " " << stat;
  // The targets: hold-out RMS <= 0.02 mm along Y and Z, <= 0.04 mm along X. This seed:
  // 0.0066 / 0.0167 / 0.0075 mm; over seeds 1-20, 18 of 20 meet Y and 18 of 20 Z
  // (docs/calibration.md, "Each centre's height from the ring around its hole").
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  // Tighter than the target along Z: the centres' height from the whole scan's plane gave 0.018.
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.012);
  // The same observations in the robot's base frame, where the user frame's error does not
  // cancel (this seed with the paper's plan: 0.007 / 0.040 / 0.054 mm).
  for (const char* axis : {"x", "y", "z"}) {
    const double base = j["truth"]["holdout_base_rms_mm"][axis].get<double>();
    EXPECT_GT(base, 0) << axis;
    EXPECT_LT(base, 0.1) << axis;
  }
  for (const char* file : {"cal/calibration.json", "cal/history.sqlite", "cal/report/report.html",
                           "cal/report/histogram-x.png", "cal/report/plate.ply"})
    EXPECT_TRUE(fs::exists(dir_ / file)) << file;
  const auto h = run_in(dir_, "history cal --json h.json");
  EXPECT_EQ(h.code, 0) << h.err;
  EXPECT_EQ(json::parse(slurp(dir_ / "h.json"))["entries"].size(), 1u);
}

TEST_F(Calibrate, APlateOutOfViewIsRefusedAndTheLastGoodCalibrationStays) {
  fs::create_directories(dir_ / "cal");
  std::ofstream(dir_ / "cal/calibration.json") << "the last good one";
  // The approximate plate pose 300 mm off: the scans see the floor only.
  const fs::path cell =
      manifest("calibrate-small-plate.yaml", "  plate_pose: [600, 300, 0, 0, 0, 0]\n");
  const auto r = run_in(dir_, "calibrate '" + cell.string() + "' --out cal --json cal.json");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("too few cones detected"), std::string::npos) << r.out << r.err;
  EXPECT_EQ(slurp(dir_ / "cal/calibration.json"), "the last good one");
}

TEST_F(Calibrate, BadCalibrationSettingsAreRefusedWithTheirKey) {
  const fs::path cell = manifest("calibrate-small-plate.yaml", "  tilt_deg: 45\n  speeed: 3\n");
  const auto r = run_in(dir_, "calibrate '" + cell.string() + "' --out cal");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE((r.out + r.err).find("calibration.tilt_deg"), std::string::npos) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("calibration.speeed: unknown key"), std::string::npos);
}

// Issue 5: the same calibration through the real Yaskawa link, over UDP, against the emulated
// controller that drives the world's arm (on a port of its own, so that runs do not collide).
TEST_F(Calibrate, ThroughTheYaskawaLinkItConvergesLikeWithTheSimulatedRobot) {
  std::ifstream in(fs::path(kSourceDir) / "examples/cells/calibrate-small-plate-yaskawa.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string port = std::to_string(20000 + ::getpid() % 20000);
  for (auto at = text.find("10040"); at != std::string::npos; at = text.find("10040", at))
    text.replace(at, 5, port);
  const fs::path cell = dir_ / "yaskawa.yaml";
  std::ofstream(cell) << text;
  const json j = calibrate(cell);
  ASSERT_TRUE(j.is_object());
  print(j);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_TRUE(j["accepted"].get<bool>());
  EXPECT_LT(j["dev_mm"].get<double>(), 0.1);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  // 0.0073 mm, as with the simulated robot.
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.02);
}

}  // namespace
}  // namespace calibrate_test
