// The real `laser-profilometer` plugin on the virtual cell
// (examples/cells/virtual-profilometer.yaml: Aravis against the fake GigE Vision camera, the
// simulated head over CAN on a socketpair, the simulated trigger line): `seamtrack scan` measures
// like `simulated-profilometer` in image mode, and `seamtrack calibrate` converges. Labelled slow
// (the frames go through the GigE Vision stream).
#include "calibrate_fixture.hpp"

namespace calibrate_test {
namespace {

using Profilometer = Calibrate;

TEST_F(Profilometer, ScanMeasuresTheSmallPlateLikeTheSimulatedProfilometer) {
  const fs::path examples = fs::path(kSourceDir) / "examples/cells";
  const fs::path real = examples / "virtual-profilometer.yaml";
  const fs::path simulated = examples / "virtual-small-plate.yaml";  // the same scene, seed, noise
  auto scan = [&](const fs::path& cell, const std::string& out) {
    const auto r = run_in(dir_, "scan '" + cell.string() + "' --out " + out +
                                    " --calibration truth --json " + out + ".json");
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    return json::parse(slurp(dir_ / (out + ".json")), nullptr, false);
  };
  const json a = scan(real, "real");
  const json b = scan(simulated, "simulated");
  ASSERT_TRUE(a.is_object() && b.is_object());
  const double rms_real = a["surface_error_mm"]["rms"].get<double>();
  const double rms_simulated = b["surface_error_mm"]["rms"].get<double>();
  std::printf(
      "laser-profilometer: %zu points, rms %.5f mm; simulated-profilometer: %zu points, "
      "rms %.5f mm\n",
      a["points"].get<std::size_t>(), rms_real, b["points"].get<std::size_t>(), rms_simulated);
  EXPECT_NEAR(rms_real, rms_simulated, 0.1 * rms_simulated);
  EXPECT_NEAR(double(a["points"].get<std::size_t>()), double(b["points"].get<std::size_t>()),
              0.01 * double(b["points"].get<std::size_t>()));
}

TEST_F(Profilometer, CalibrateConverges) {
  const json j = calibrate(fs::path(kSourceDir) / "examples/cells/virtual-profilometer.yaml");
  ASSERT_TRUE(j.is_object());
  print(j);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LT(j["dev_mm"].get<double>(), 0.1);
  EXPECT_LE(j["truth"]["holdout_rms_mm"]["y"].get<double>(), 0.03);
}

}  // namespace
}  // namespace calibrate_test
