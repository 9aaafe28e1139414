// `seamtrack scan` on the virtual cell, end to end: accuracy with the true sensor, same seed same
// bytes, a PLY that a third-party reader loads, every example cell, and bad world sections.
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testcli::has;
using testcli::run_in;
using testcli::slurp;
using testpaths::kSourceDir;

class Scan : public testcli::ScratchTest {
 protected:
  Scan() : ScratchTest("scan") {}

  // A virtual cell manifest for `scene` with the given world lines.
  fs::path manifest(const std::string& name, const std::string& world_lines,
                    const std::string& sensor_params = "{ mode: image }") {
    const fs::path file = dir_ / (name + ".yaml");
    std::ofstream(file) << "cell: " << name << "\nworld:\n"
                        << world_lines
                        << "robot:  { id: r1, plugin: simulated-robot }\n"
                           "sensor: { id: head, plugin: simulated-profilometer, params: "
                        << sensor_params << " }\n";
    return file;
  }

  json scan(const fs::path& cell, const std::string& out, const std::string& calibration) {
    const auto r = run_in(dir_, "scan '" + cell.string() + "' --out " + out + " --calibration " +
                                    calibration + " --json " + out + ".json");
    EXPECT_EQ(r.code, 0) << r.err;
    return json::parse(slurp(dir_ / (out + ".json")), nullptr, false);
  }
};

TEST_F(Scan, TrueSensorWithoutNoiseMeasuresTheSmallPlateWithinFiveMicrometres) {
  const auto cell = manifest("plate", "  scene: cone-plate-small\n  seed: 7\n  noise: none\n");
  const json r = scan(cell, "scan", "truth");
  std::printf("points %zu, surface error rms %.5f p99 %.5f max %.5f mm, %.1f s\n",
              r["points"].get<std::size_t>(), r["surface_error_mm"]["rms"].get<double>(),
              r["surface_error_mm"]["p99"].get<double>(),
              r["surface_error_mm"]["max"].get<double>(), r["seconds"].get<double>());
  EXPECT_GT(r["points"].get<std::size_t>(), 300000u);
  EXPECT_EQ(r["passes"][0]["unresolved_profiles"], 0);
  EXPECT_EQ(r["passes"][0]["refused_pose_samples"], 0);
  EXPECT_EQ(r["points_off_the_laser_plane"], 0);
  EXPECT_LE(r["surface_error_mm"]["rms"].get<double>(), 0.005);
  EXPECT_TRUE(fs::exists(dir_ / "scan" / "points.ply"));
  EXPECT_TRUE(fs::exists(dir_ / "scan" / "depth-pass-1.png"));
  // The truth is written for evaluation, and it is what --calibration FILE then measures with.
  const json again = scan(cell, "again", "scan/sensor-truth.json");
  EXPECT_EQ(again["surface_error_mm"]["rms"], r["surface_error_mm"]["rms"]);
}

TEST_F(Scan, NominalSensorIsWorseThanTheTruth) {
  // The datasheet differs from the true head by its tolerances: millimetres, not micrometres.
  const auto cell = manifest("plate", "  scene: cone-plate-small\n  noise: none\n");
  const json r = scan(cell, "scan", "nominal");
  EXPECT_GT(r["surface_error_mm"]["rms"].get<double>(), 0.05);
}

TEST_F(Scan, SameSeedGivesIdenticalPlyFilesAndAnotherSeedDoesNot) {
  const auto a = manifest("a", "  scene: cone-plate-small\n  seed: 3\n  noise: paper\n");
  scan(a, "one", "truth");
  scan(a, "two", "truth");
  const auto b = manifest("b", "  scene: cone-plate-small\n  seed: 4\n  noise: paper\n");
  scan(b, "three", "truth");
  const std::string one = slurp(dir_ / "one" / "points.ply");
  EXPECT_GT(one.size(), 1000000u);
  EXPECT_EQ(one, slurp(dir_ / "two" / "points.ply"));
  EXPECT_NE(one, slurp(dir_ / "three" / "points.ply"));
}

TEST_F(Scan, PlyLoadsInOpen3dWithEveryPoint) {
  const auto cell =
      manifest("plate", "  scene: cone-plate-small\n  noise: paper\n", "{ mode: profile }");
  const json r = scan(cell, "scan", "truth");
  const std::string script =
      "import open3d as o3d, sys; "
      "pc = o3d.io.read_point_cloud(sys.argv[1]); "
      "print(len(pc.points), len(pc.colors))";
  // Debian's interpreter, which python3-open3d installs into (a pyenv python3 may come first).
  const auto py =
      std::system(("/usr/bin/python3 -c '" + script + "' '" + (dir_ / "scan/points.ply").string() +
                   "' > '" + (dir_ / "open3d.txt").string() + "' 2>&1")
                      .c_str());
  ASSERT_EQ(py, 0) << slurp(dir_ / "open3d.txt")
                   << "\n(python3-open3d is installed by scripts/setup)";
  const std::size_t n = r["points"].get<std::size_t>();
  EXPECT_EQ(slurp(dir_ / "open3d.txt"), std::to_string(n) + " " + std::to_string(n) + "\n");
  // The body is exactly n records of 33 bytes (3 doubles, 3 colour bytes, a float, a ushort).
  const std::string ply = slurp(dir_ / "scan/points.ply");
  const auto body = ply.find("end_header\n") + 11;
  EXPECT_EQ(ply.size() - body, 33 * n);
  EXPECT_TRUE(has(ply.substr(0, body), "element vertex " + std::to_string(n) + "\n"));
}

TEST_F(Scan, EveryExampleCellScans) {
  for (const char* name : {"virtual-small-plate", "virtual-large-plate", "virtual-lap-joint",
                           "virtual-v-groove-pipe"}) {
    const json r =
        scan(kSourceDir / "examples/cells" / (std::string(name) + ".yaml"), name, "truth");
    std::printf("%s: %zu points, rms %.4f mm, %.1f s\n", name, r["points"].get<std::size_t>(),
                r["surface_error_mm"]["rms"].get<double>(), r["seconds"].get<double>());
    EXPECT_GT(r["points"].get<std::size_t>(), 10000u) << name;
    EXPECT_LT(r["surface_error_mm"]["rms"].get<double>(), 0.1) << name;
  }
}

TEST_F(Scan, BadWorldValuesAreInvalidInput) {
  const auto cell = manifest("bad", "  scene: cone-plate-tiny\n  noise: loud\n  seed: -1\n");
  for (const std::string command :
       {"check '" + cell.string() + "'", "scan '" + cell.string() + "' --out x"}) {
    const auto r = run_in(dir_, command);
    EXPECT_EQ(r.code, 2) << command;
    EXPECT_TRUE(has(r.err, "bad.yaml:4:10: world.noise: expected one of none | paper")) << r.err;
    EXPECT_TRUE(has(r.err, "world.seed")) << r.err;
  }
  // A scene that does not exist is named, with where it was looked for.
  const auto missing = manifest("missing", "  scene: cone-plate-tiny\n");
  const auto r = run_in(dir_, "check '" + missing.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "world.scene")) << r.err;
  EXPECT_TRUE(has(r.err, "cone-plate-tiny")) << r.err;
}

TEST_F(Scan, BadSceneFileIsInvalidInputWithItsLine) {
  // A user's copy of the shipped plate with one mistake.
  std::string text = slurp(kSourceDir / "data/scenes/cone-plate-small.yaml");
  const auto at = text.find("raster_mm: 4");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "raster_mm: -4");
  const fs::path scene = dir_ / "my-plate.yaml";
  std::ofstream(scene) << text;
  const auto cell = manifest("mine", "  scene: " + scene.string() + "\n");
  const auto r = run_in(dir_, "scan '" + cell.string() + "' --out x");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "my-plate.yaml:")) << r.err;
  EXPECT_TRUE(has(r.err, "raster_mm")) << r.err;
}

}  // namespace
