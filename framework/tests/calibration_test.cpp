// The calibration file: round trip, atomic replacement, and refusals that name the field.
#include "seamtrack/calibration.hpp"

#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

namespace seamtrack {
namespace {

namespace fs = std::filesystem;
using namespace model;

Calibration example() {
  Calibration c;
  auto& p = c.parameters;
  p[cu_px] = 641.2;
  p[cv_px] = 509.8;
  p[k1_per_px2] = -2.1e-8;
  p[f_mm] = 8;
  p[du_mm] = 0.0048;
  p[dv_mm] = 0.0048;
  p[l_mm] = 55.3;
  p[alpha_deg] = 20.2;
  p[theta_deg] = 0.3;
  p[hand_eye_z_mm] = 210.5;
  p[user_x_mm] = 600;
  c.metadata.source = "test";
  c.metadata.plate = "cone-plate-small";
  c.metadata.dev_mm = 0.043;
  c.metadata.axes = std::array<AxisStatistics, 3>{
      {{0.001, 0.113, -0.3, 0.31}, {0, 0.072, -0.2, 0.2}, {0, 0.043, -0.1, 0.12}}};
  c.metadata.poses = 15;
  c.metadata.observations = 5210;
  return c;
}

class CalibrationFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("seamtrack-calibration-" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The JSON of example() with `from` replaced by `to`, parsed.
  static Result<Calibration> edited(const std::string& from, const std::string& to) {
    std::string text = *calibration_to_json(example());
    const auto at = text.find(from);
    if (at == std::string::npos) {
      ADD_FAILURE() << "not in the file: " << from;
      return make_error(ErrorCode::internal, "bad test edit");
    }
    text.replace(at, from.size(), to);
    return parse_calibration(text, "edited.json");
  }
  static std::string message(const std::string& from, const std::string& to) {
    auto c = edited(from, to);
    EXPECT_FALSE(c.ok());
    return c.ok() ? std::string() : c.error().what();
  }

  fs::path dir_;
};

TEST_F(CalibrationFile, RoundTripsEveryParameterAndTheMetadata) {
  const Calibration c = example();
  ASSERT_TRUE(save_calibration(c, dir_ / "cal.json"));
  auto loaded = load_calibration(dir_ / "cal.json");
  ASSERT_TRUE(loaded.ok()) << loaded.error().what();
  EXPECT_EQ(loaded->parameters, c.parameters);  // bit-exact: JSON doubles round-trip
  EXPECT_EQ(loaded->metadata.plate, "cone-plate-small");
  EXPECT_DOUBLE_EQ(*loaded->metadata.dev_mm, 0.043);
  EXPECT_DOUBLE_EQ((*loaded->metadata.axes)[0].stdev_mm, 0.113);
  EXPECT_EQ(loaded->metadata.observations, 5210);
  EXPECT_FALSE(loaded->metadata.created_utc.empty());
  // Nothing but the file itself is left in the directory.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(CalibrationFile, NamesEveryParameterWithItsUnit) {
  const std::string text = *calibration_to_json(example());
  for (std::string_view name : kParamNames)
    EXPECT_NE(text.find("\"" + std::string(name) + "\""), std::string::npos) << name;
  EXPECT_NE(text.find("\"version\": 1"), std::string::npos);
}

TEST_F(CalibrationFile, AFailedSaveLeavesTheLastGoodFile) {
  const fs::path file = dir_ / "cal.json";
  ASSERT_TRUE(save_calibration(example(), file));
  Calibration bad = example();
  bad.parameters[alpha_deg] = std::nan("");
  const Status s = save_calibration(bad, file);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().what().find("alpha_deg"), std::string::npos);
  EXPECT_TRUE(load_calibration(file).ok());
  // A directory where the file should go cannot be replaced; no temporary file is left behind.
  fs::create_directories(dir_ / "taken.json");
  EXPECT_FALSE(save_calibration(example(), dir_ / "taken.json").ok());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 2);
}

TEST_F(CalibrationFile, RefusesOtherVersionsAndFormats) {
  EXPECT_NE(message("\"version\": 1", "\"version\": 2").find("version: 2 is not supported"),
            std::string::npos);
  EXPECT_NE(message("seamtrack-calibration", "something-else").find("not a seamtrack calibration"),
            std::string::npos);
  EXPECT_FALSE(parse_calibration("{ not json", "x.json").ok());
}

TEST_F(CalibrationFile, RefusesNaNMissingUnknownAndOutOfRangeValuesByName) {
  EXPECT_NE(message("\"alpha_deg\": 20.2", "\"alpha_deg\": null").find("parameters.alpha_deg"),
            std::string::npos);
  EXPECT_NE(message("\"alpha_deg\": 20.2", "\"alpha_deg\": \"NaN\"").find("must be a number"),
            std::string::npos);
  // Radians where degrees belong: 0.35 rad is below the plausible 1-89 deg.
  const std::string range = message("\"alpha_deg\": 20.2", "\"alpha_deg\": 0.35");
  EXPECT_NE(range.find("parameters.alpha_deg: 0.35 is outside the plausible range [1, 89]"),
            std::string::npos)
      << range;
  EXPECT_NE(message("\"alpha_deg\": 20.2,", "").find("parameters.alpha_deg: missing"),
            std::string::npos);
  EXPECT_NE(message("\"alpha_deg\"", "\"alpha_dge\"").find("parameters.alpha_dge: unknown"),
            std::string::npos);
  EXPECT_NE(message("\"f_mm\": 8.0", "\"f_mm\": -8.0").find("parameters.f_mm"), std::string::npos);
  EXPECT_EQ(edited("\"f_mm\": 8.0", "\"f_mm\": 0").error().source, "edited.json");
}

TEST_F(CalibrationFile, MetadataThatJsonCannotHoldIsRefusedOnSave) {
  Calibration c = example();
  c.metadata.dev_mm = std::numeric_limits<double>::infinity();
  auto text = calibration_to_json(c);
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.error().what().find("metadata.dev_mm"), std::string::npos);
  c = example();
  c.metadata.plate = "plate-\xff\xfe";  // not UTF-8: replaced, never thrown
  EXPECT_TRUE(calibration_to_json(c).ok());
}

TEST_F(CalibrationFile, MissingFileIsNotFound) {
  auto c = load_calibration(dir_ / "nope.json");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code, ErrorCode::not_found);
}

}  // namespace
}  // namespace seamtrack
