// The fixture of the `seamtrack calibrate` tests: a folder per test and the example manifests
// with their `calibration:` section replaced.
#pragma once

#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_cli.hpp"

namespace calibrate_test {

namespace fs = std::filesystem;
using nlohmann::json;
using testcli::run_in;
using testcli::slurp;
using testpaths::kSourceDir;

class Calibrate : public testcli::ScratchTest {
 protected:
  Calibrate() : ScratchTest("calibrate") {}
  // The example manifest with `calibration:` lines replaced.
  fs::path manifest(const std::string& example, const std::string& calibration_lines) {
    std::ifstream in(fs::path(kSourceDir) / "examples/cells" / example);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text = text.substr(0, text.find("calibration:"));
    const fs::path file = dir_ / example;
    std::ofstream(file) << text << "calibration:\n" << calibration_lines;
    return file;
  }
  // The example manifest as it is, with `from` replaced by `to` (once).
  fs::path edited(const std::string& example, const std::string& from, const std::string& to) {
    std::ifstream in(fs::path(kSourceDir) / "examples/cells" / example);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    const fs::path file = dir_ / ("edited-" + example);
    std::ofstream(file) << text;
    return file;
  }
  // Runs calibrate into `cal/` and returns its JSON.
  json calibrate(const fs::path& cell) {
    const auto r = run_in(dir_, "calibrate '" + cell.string() + "' --out cal --json cal.json");
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    return json::parse(slurp(dir_ / "cal.json"), nullptr, false);
  }
  static void print(const json& j) {
    std::printf(
        "DEV %.4f mm, sigma %.4f / %.4f / %.4f mm, hold-out RMS %.4f / %.4f / %.4f mm, %zu points, "
        "processing %.2f s\n",
        j["dev_mm"].get<double>(), j["residuals_mm"]["x"]["std"].get<double>(),
        j["residuals_mm"]["y"]["std"].get<double>(), j["residuals_mm"]["z"]["std"].get<double>(),
        j["truth"]["holdout_rms_mm"]["x"].get<double>(),
        j["truth"]["holdout_rms_mm"]["y"].get<double>(),
        j["truth"]["holdout_rms_mm"]["z"].get<double>(), j["reference_points"].get<std::size_t>(),
        j["processing_s"].get<double>());
  }
};

}  // namespace calibrate_test
