// `seamtrack calibrate` end to end on the virtual cell (profile mode, noise: paper): the issue's
// targets on the hold-out poses, the acceptance interface of the JSON, the files, the history,
// and the refusals that must leave the last good calibration in place.
#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_cli.hpp"
#include "seamtrack/world/cone_plate.hpp"
#include "seamtrack/world/scene.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testcli::run_in;
using testcli::slurp;
using testpaths::kSourceDir;

class Calibrate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("seamtrack-calibrate-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // The example manifest with `calibration:` lines replaced.
  fs::path manifest(const std::string& example, const std::string& calibration_lines) {
    std::ifstream in(fs::path(kSourceDir) / "examples/cells" / example);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text = text.substr(0, text.find("calibration:"));
    const fs::path file = dir_ / example;
    std::ofstream(file) << text << "calibration:\n" << calibration_lines;
    return file;
  }
  fs::path dir_;
};

TEST_F(Calibrate, SmallPlateFromTheDatasheetMeetsTheHoldOutTargets) {
  const fs::path cell =
      manifest("calibrate-small-plate.yaml", "  plate_pose: [603, -2, 1, 0, 0, 0.5]\n");
  const auto r = run_in(dir_, "calibrate '" + cell.string() + "' --out cal --json cal.json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json j = json::parse(slurp(dir_ / "cal.json"));
  std::printf(
      "DEV %.4f mm, sigma %.4f / %.4f / %.4f mm, hold-out RMS %.4f / %.4f / %.4f mm, "
      "%zu points, processing %.2f s\n",
      j["dev_mm"].get<double>(), j["residuals_mm"]["x"]["std"].get<double>(),
      j["residuals_mm"]["y"]["std"].get<double>(), j["residuals_mm"]["z"]["std"].get<double>(),
      j["truth"]["holdout_rms_mm"]["x"].get<double>(),
      j["truth"]["holdout_rms_mm"]["y"].get<double>(),
      j["truth"]["holdout_rms_mm"]["z"].get<double>(), j["reference_points"].get<std::size_t>(),
      j["processing_s"].get<double>());
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"].dump(1);
  EXPECT_LT(j["dev_mm"].get<double>(), 0.1);
  EXPECT_EQ(j["poses"].get<int>(), 15);
  EXPECT_GT(j["reference_points"].get<int>(), 3000);
  for (const char* axis : {"x", "y", "z"})
    for (const char* stat : {"mean", "std", "min", "max"})
      EXPECT_TRUE(j["residuals_mm"][axis][stat].is_number()) << axis << " " << stat;
  // The targets: hold-out RMS <= 0.02 mm along Y and Z, <= 0.04 mm along X.
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.02);
  for (const char* file : {"cal/calibration.json", "cal/history.sqlite", "cal/report/report.html",
                           "cal/report/histogram-x.png", "cal/report/plate.ply"})
    EXPECT_TRUE(fs::exists(dir_ / file)) << file;
  const auto h = run_in(dir_, "history cal --json h.json");
  EXPECT_EQ(h.code, 0) << h.err;
  EXPECT_EQ(json::parse(slurp(dir_ / "h.json"))["entries"].size(), 1u);
}

TEST_F(Calibrate, FivePercentDirtyConesAreRejectedByNameAndTheTargetsStillHold) {
  // The world's plate has 22 corrupted regular holes (cone-plate-small-dirty.yaml: half plugged,
  // half with a 0.3 mm burr); the detector describes the clean plate, as a user's file would.
  std::ifstream in(fs::path(kSourceDir) / "examples/cells/calibrate-small-plate.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string scene = "  scene: cone-plate-small\n";
  text.replace(text.find(scene), scene.size(), "  scene: cone-plate-small-dirty\n");
  const fs::path cell = dir_ / "dirty.yaml";
  std::ofstream(cell) << text;
  const auto r = run_in(dir_, "calibrate '" + cell.string() + "' --out cal --json cal.json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json j = json::parse(slurp(dir_ / "cal.json"));
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["x"].get<double>(), 0.04);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.02);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["z"].get<double>(), 0.02);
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

}  // namespace
