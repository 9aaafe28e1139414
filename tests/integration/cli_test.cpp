// The seamtrack program as a user runs it: exit codes, messages, --json.
#include <unistd.h>

#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using testpaths::kFixtureDir;
using testpaths::kSeamtrack;
using testpaths::kSourceDir;

using testcli::CliRun;
using testcli::has;
using testcli::slurp;

// Runs `seamtrack <args>` in a scratch directory that is removed afterwards.
CliRun seamtrack(const std::string& args, const std::string& env = "") {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / ("seamtrack-cli-" + std::to_string(::getpid()) +
                                                    "-" + std::to_string(counter++));
  CliRun r = testcli::run_in(dir, args, env);
  fs::remove_all(dir);
  return r;
}

TEST(Cli, VersionNamesTheAbi) {
  const CliRun r = seamtrack("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(has(r.out, "seamtrack 0.1.0 (plugin ABI 1, API 2; libstdc++/cxx11-abi;")) << r.out;
}

TEST(Cli, HelpShowsExamples) {
  const CliRun r = seamtrack("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(has(r.out, "Examples:"));
  EXPECT_TRUE(has(r.out, "seamtrack check examples/cells/virtual-cell.yaml"));
  EXPECT_TRUE(has(r.out, "Exit codes: 0 success, 2 invalid input"));
}

TEST(Cli, BadUsageExitsTwo) {
  EXPECT_EQ(seamtrack("").code, 2);
  EXPECT_EQ(seamtrack("frobnicate").code, 2);
  EXPECT_EQ(seamtrack("check").code, 2);  // MANIFEST missing
  const CliRun r = seamtrack("check cell.yaml --json - --frobnicate");
  EXPECT_EQ(r.code, 2);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["exit_code"], 2);
  EXPECT_TRUE(has(j["error"].get<std::string>(), "frobnicate")) << j.dump();
}

TEST(Cli, CheckReportsAllThreeMistakesWithLinesAndExitsTwo) {
  const std::string file = (kSourceDir / "tests/manifests/three-mistakes.yaml").string();
  const CliRun r = seamtrack("check '" + file + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(
      has(r.err, file + ":12:1: detectrs: unknown key `detectrs`; did you mean `detectors`?"))
      << r.err;
  EXPECT_TRUE(has(r.err, file + ":9:21: robot.params.max_speed_mm_s: 5000 is above the maximum "
                                "2000 mm/s"))
      << r.err;
  EXPECT_TRUE(has(r.err, file + ":10:11: robot.params.seed: expected an integer, got \"twelve\""))
      << r.err;
  EXPECT_TRUE(has(r.out, "3 errors; fix them and run `seamtrack check` again"));
}

TEST(Cli, CheckJsonListsTheErrors) {
  const std::string file = (kSourceDir / "tests/manifests/three-mistakes.yaml").string();
  const CliRun r = seamtrack("check '" + file + "' --json -");
  EXPECT_EQ(r.code, 2);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["valid"], false);
  EXPECT_EQ(j["exit_code"], 2);
  ASSERT_EQ(j["errors"].size(), 3u);
  EXPECT_EQ(j["errors"][0]["path"], "robot.params.max_speed_mm_s");  // in the order of the file
  EXPECT_EQ(j["errors"][0]["line"], 9);
  EXPECT_EQ(j["errors"][2]["line"], 12);
}

TEST(Cli, CheckAcceptsTheExampleCell) {
  const CliRun r =
      seamtrack("check '" + (kSourceDir / "examples/cells/virtual-cell.yaml").string() +
                "' --json result.json && cat result.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "cell `virtual-cell` is valid"));
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["valid"], true);
  EXPECT_EQ(j["components"][0]["plugin"], "simulated-robot");
  EXPECT_EQ(j["components"][0]["params"]["max_speed_mm_s"], "250");
  EXPECT_EQ(j["components"][1]["plugin"], "simulated-profilometer");
  EXPECT_EQ(j["components"][1]["params"]["mode"], "\"image\"");
}

// Writes `text` to a scratch manifest file and returns its path.
fs::path scratch_manifest(const std::string& name, const std::string& text) {
  const fs::path dir =
      fs::temp_directory_path() / ("seamtrack-manifests-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

TEST(Cli, AManifestsPluginPathsAreSearchedRelativeToIt) {
  // The fixture directory, named relative to where the manifest is.
  const fs::path manifest = scratch_manifest("relative.yaml", "");
  const fs::path relative = fs::relative(kFixtureDir, manifest.parent_path());
  std::ofstream(manifest) << "cell: c\nplugin_paths: [" << relative.string()
                          << "]\nrobot: {id: r1, plugin: fixture-robot}\n";
  const CliRun r = seamtrack("check '" + manifest.string() + "' --json -");
  EXPECT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["components"][0]["file"], (kFixtureDir / "fixture-robot.so").string());
}

TEST(Cli, CheckCreatesEachComponentAndReportsAFailingCreateAtItsLine) {
  const fs::path manifest =
      scratch_manifest("create.yaml", "cell: c\nplugin_paths: [" + kFixtureDir.string() +
                                          "]\nrobot: {id: r1, plugin: fixture-robot}\ndetectors:\n"
                                          "  - {id: d1, plugin: broken-constructor-throws}\n");
  const CliRun r = seamtrack("check '" + manifest.string() + "'");
  EXPECT_EQ(r.code, 2);  // a plugin that cannot create an instance is refused
  EXPECT_TRUE(has(r.err, manifest.string() + ":5:22: detectors[0].plugin: plugin "
                                             "`broken-constructor-throws` ("))
      << r.err;
  EXPECT_TRUE(has(r.err, "failed to create an instance: no licence dongle found")) << r.err;
}

TEST(Cli, InvalidUtf8InAManifestStillGivesValidJson) {
  const fs::path manifest = scratch_manifest("latin1.yaml",
                                             "cell: c\nrobot: {id: r1, plugin: "
                                             "simulated-robot}\nw\xe4rme: 1\n");
  const CliRun r = seamtrack("check '" + manifest.string() + "' --json -");
  EXPECT_EQ(r.code, 2);
  const auto j = nlohmann::json::parse(r.out);  // would throw on broken UTF-8
  ASSERT_EQ(j["errors"].size(), 1u);
  EXPECT_TRUE(has(j["errors"][0]["message"].get<std::string>(), "unknown key `w\xef\xbf\xbdrme`"));
}

TEST(Cli, DemoThatCannotWriteItsReportExitsOne) {
  const CliRun r = seamtrack(
      "demo --side 2 --speed 100 --out /proc/seamtrack-cannot-write --json result.json"
      " ; cat result.json");
  EXPECT_TRUE(has(r.out, "\"exit_code\": 1")) << r.out;
  EXPECT_TRUE(has(r.err, "choose a writable --out DIR"));
}

TEST(Cli, CheckOfAMissingFileExitsTwo) {
  const CliRun r = seamtrack("check /nonexistent/cell.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "/nonexistent/cell.yaml: cannot read the manifest"));
}

TEST(Cli, PluginsListsFoundAndRefusedAndGoesOn) {
  const CliRun r = seamtrack("plugins --path '" + kFixtureDir.string() + "' --json -");
  EXPECT_EQ(r.code, 0);
  const auto j = nlohmann::json::parse(r.out);
  std::vector<std::string> names;
  for (const auto& p : j["plugins"]) names.push_back(p["name"]);
  EXPECT_NE(std::find(names.begin(), names.end(), "simulated-robot"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "fixture-robot"), names.end());
  EXPECT_EQ(j["refused"].size(), 13u);
  EXPECT_TRUE(has(r.err, "refused: " + (kFixtureDir / "broken-wrong-abi.so").string() +
                             ": plugin ABI 2 (built against SDK 9.0.0) does not match host ABI 1"));
  EXPECT_EQ(j["searched"][0]["origin"], "--path");
}

TEST(Cli, PluginsJsonToAFileAndNothingRefusedWhenTheBuiltInDirectoryIsNamedAgain) {
  const CliRun r = seamtrack("plugins --json plugins.json && cat plugins.json",
                             "SEAMTRACK_PLUGIN_PATH='" + testpaths::kPluginDir.string() + "/.'");
  EXPECT_EQ(r.code, 0);
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find("{")));
  EXPECT_EQ(j["refused"].size(), 0u) << j["refused"].dump();
  EXPECT_EQ(j["searched"].size(), 1u);  // the environment's spelling of the build-tree directory
  const auto robot = std::find_if(j["plugins"].begin(), j["plugins"].end(),
                                  [](const auto& p) { return p["name"] == "simulated-robot"; });
  ASSERT_NE(robot, j["plugins"].end());
  EXPECT_EQ((*robot)["params"][1]["name"], "max_speed_mm_s");
  EXPECT_EQ((*robot)["params"][1]["unit"], "mm/s");
  EXPECT_EQ((*robot)["params"][1]["maximum"], 2000.0);
}

TEST(Cli, PluginsFromTheEnvironmentPath) {
  const CliRun r = seamtrack("plugins", "SEAMTRACK_PLUGIN_PATH='" + kFixtureDir.string() + "'");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(has(r.out, "fixture-optimiser"));
  EXPECT_TRUE(has(r.out, "(SEAMTRACK_PLUGIN_PATH)"));
}

TEST(Cli, ConformanceKitFailsABrokenPluginWithExitTwo) {
  const CliRun r =
      seamtrack("plugins --check '" + (kFixtureDir / "broken-create-null.so").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.out, "FAIL create/destroy: one instance"));
  EXPECT_TRUE(has(r.out, "DOES NOT CONFORM"));
}

TEST(Cli, ConformanceKitNeedsRequiredParameters) {
  const std::string lib = (kFixtureDir / "fixture-detector.so").string();
  const CliRun without = seamtrack("plugins --check '" + lib + "'");
  EXPECT_EQ(without.code, 2);
  EXPECT_TRUE(has(without.out, "missing required parameter `threshold_dn`"));
  const CliRun with = seamtrack("plugins --check '" + lib + "' --params params.yaml",
                                "echo 'threshold_dn: 20' > params.yaml &&");
  EXPECT_EQ(with.code, 0) << with.out;
  EXPECT_TRUE(has(with.out, "conforms"));
}

// The demo's first steps on one cell (--manifest); the whole story is in weld_tests (slow).
TEST(Cli, DemoRunsTheVirtualCellAndWritesAReport) {
  const CliRun r = seamtrack(
      "demo --manifest '" + (kSourceDir / "examples/cells/virtual-cell.yaml").string() +
      "' --side 10 --speed 100 --json - && cat seamtrack-demo/summary.json >&2 && "
      "grep -o '<circle' seamtrack-demo/path.svg | wc -l >&2 && head -1 seamtrack-demo/poses.csv "
      ">&2");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["manifest"]["valid"], true);
  const auto& run = j["robot_run"];
  EXPECT_GT(run["samples"].get<int>(), 20);                    // 0.4 s at ~100 Hz
  EXPECT_LT(run["max_path_deviation_mm"].get<double>(), 0.2);  // sigma 0.02 mm per axis
  EXPECT_LT(run["final_error_mm"].get<double>(), 0.2);
  EXPECT_TRUE(has(r.err, "\"robot_run\""));  // the summary file exists
  EXPECT_TRUE(has(r.err, "[5/5]"));
  EXPECT_GT(j["scan"]["points"].get<int>(), 100000);  // the plate, scanned with the datasheet
  EXPECT_TRUE(
      has(r.err, "\n" + std::to_string(run["samples"].get<int>()) + "\n"));  // one dot a pose
  EXPECT_TRUE(has(r.err, "t_s,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg,leg,deviation_mm"));
}

}  // namespace

namespace {

// Issue 5: the acceptance fields of `seamtrack bench hses` (no timing is asserted here).
TEST(Cli, BenchHsesReportsRoundTripsAndTheClientsOverhead) {
  const CliRun r = seamtrack("bench hses --seconds 0.1 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* field :
       {"round_trips_per_s", "client_overhead_us", "floor_round_trips_per_s", "floor_ratio"}) {
    ASSERT_TRUE(j[field].is_number()) << field << ": " << r.out;
    EXPECT_GT(j[field].get<double>(), 0) << field;
  }
  EXPECT_GT(j["round_trips_per_s"].get<double>(), 100);  // loopback, no reply delay
}

TEST(Cli, BadWorldControllerSettingsAreReportedAtTheirKey) {
  const fs::path dir =
      fs::temp_directory_path() / ("seamtrack-controller-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "bad-controller.yaml";
  std::ofstream(file) << "cell: c\nworld: {scene: cone-plate-small, controller: {protocol: kuka, "
                         "port: 70000, packet_loss: 1.5, colour: red}}\nrobot: {id: r1, plugin: "
                         "yaskawa-hses, params: {host: 127.0.0.1}}\n";
  const CliRun r = seamtrack("check '" + file.string() + "'");
  EXPECT_EQ(r.code, 2);
  for (const char* key : {"world.controller.protocol", "world.controller.port",
                          "world.controller.packet_loss", "world.controller.colour"})
    EXPECT_TRUE(has(r.out + r.err, key)) << key << "\n" << r.out << r.err;
  fs::remove_all(dir);
}

}  // namespace

namespace {

// Issue 7: the acceptance fields of `seamtrack validate lap-seam`, on a short run (the full
// experiment's numbers are in docs/seam.md).
TEST(Cli, ValidateLapSeamReportsAccuracyAndRepeatabilityPerPose) {
  const fs::path out = fs::temp_directory_path() / ("seamtrack-lap-" + std::to_string(::getpid()));
  const CliRun r = seamtrack(
      "validate lap-seam '" + (kSourceDir / "examples/cells/validate-lap-seam.yaml").string() +
      "' --calibration truth --repeats 2 --length 20 --out '" + out.string() + "' --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["poses"].size(), 7u) << r.out;
  const char* names[] = {"REF", "+DZ", "-DZ", "+RX", "-RX", "+RY", "-RY"};
  for (std::size_t k = 0; k < 7; ++k) {
    const auto& p = j["poses"][k];
    EXPECT_EQ(p["name"], names[k]);
    for (const char* field :
         {"accuracy_y_mm", "accuracy_z_mm", "accuracy_y_se_mm", "accuracy_z_se_mm",
          "repeatability_y_mm", "repeatability_z_mm", "truth_error_y_mm", "truth_error_z_mm"})
      ASSERT_TRUE(p[field].is_number()) << field;
    // The standard error of the accuracy: each pass has its own robot positioning error (0.04 mm
    // per axis in the paper noise), so two passes a pose leave hundredths of a millimetre.
    if (k > 0) {
      EXPECT_GT(p["accuracy_y_se_mm"].get<double>(), 0.002) << names[k];
      EXPECT_LT(p["accuracy_y_se_mm"].get<double>(), 0.08) << names[k];
    }
    // With the true calibration the edge is where it is: well within the paper's 0.06 / 0.2 mm.
    EXPECT_LT(std::abs(p["truth_error_y_mm"].get<double>()), 0.06) << names[k];
    EXPECT_LT(std::abs(p["truth_error_z_mm"].get<double>()), 0.2) << names[k];
    EXPECT_GT(p["edges"].get<int>(), 0.9 * p["profiles"].get<int>()) << names[k];
  }
  EXPECT_EQ(j["poses"][0]["accuracy_y_mm"].get<double>(), 0.0);  // REF against itself
  EXPECT_EQ(j["poses"][0]["accuracy_y_se_mm"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(out / "lap-seam-validation.png"));
  EXPECT_TRUE(fs::exists(out / "lap-seam-edges.csv"));
  fs::remove_all(out);
}

TEST(Cli, ValidateLapSeamRefusesASceneWithoutALapJoint) {
  const CliRun r = seamtrack("validate lap-seam '" +
                             (kSourceDir / "examples/cells/virtual-small-plate.yaml").string() +
                             "' --calibration truth --repeats 2");
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has(r.err, "needs a lap-joint scene")) << r.err;
}

// A job file next to the temporary folder, for the cell of examples/cells/track-lap-seam.yaml.
fs::path write_track_job(const fs::path& dir, const std::string& seam_to,
                         const std::string& extra) {
  fs::create_directories(dir);
  const fs::path job = dir / "job.yaml";
  std::ofstream(job) << "job: test\ncell: '"
                     << (kSourceDir / "examples/cells/track-lap-seam.yaml").string()
                     << "'\ncalibration: truth\nseam: {from: [610, 0, 2], to: " << seam_to
                     << ", normal: [0, 0, 1]}\n"
                     << extra;
  return job;
}

TEST(Cli, TrackTeachesThePathAndTracksTheDisplacedSeamWithTheFocusOnTheEdge) {
  const fs::path dir =
      fs::temp_directory_path() / ("seamtrack-track-" + std::to_string(::getpid()));
  const fs::path job = write_track_job(dir, "[730, 0, 2]", "speed_mm_s: 30\n");
  const CliRun r =
      seamtrack("track '" + job.string() + "' --out '" + (dir / "out").string() + "' --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["taught"]["points"].get<int>(), 110) << r.out;
  EXPECT_EQ(j["taught"]["weak_points"].get<int>(), 0);
  // The edge is 1.5 mm to the side, 0.8 mm higher and turns away: the corrections follow it, and
  // the focus stays on the true edge within the laser-welding target.
  const auto& tracking = j["tracking"];
  EXPECT_FALSE(tracking["stopped"].get<bool>());
  EXPECT_GT(tracking["max_correction_mm"].get<double>(), 2.0);
  EXPECT_LT(tracking["max_correction_mm"].get<double>(), 5.0);
  EXPECT_GT(tracking["data_age_ms"]["median"].get<double>(), 900);  // 30 mm at 30 mm/s: 1 s
  EXPECT_LT(tracking["data_age_ms"]["median"].get<double>(), 1100);
  const auto& tracked = j["tracked_pass"]["positioning_error_mm"];
  EXPECT_LT(std::abs(tracked["lateral"]["mean"].get<double>()), 0.03);
  EXPECT_LT(tracked["lateral"]["rms"].get<double>(), 0.06);
  EXPECT_LT(tracked["vertical"]["rms"].get<double>(), 0.06);
  const auto& taught = j["taught_pass"]["positioning_error_mm"];
  EXPECT_LT(taught["lateral"]["rms"].get<double>(), 0.1);
  for (const char* file : {"taught-path.json", "taught-path.csv", "tracking.csv", "tracking.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / file)) << file;
  fs::remove_all(dir);
}

TEST(Cli, TheExampleTrackingJobKeepsTheFocusWithinTheLaserWeldingTargetOnEverySample) {
  // examples/jobs/track-lap-seam.yaml with the true sensor: the tracker's median over 4 mm keeps
  // every sample of the tracked pass within 0.06 mm (measured: 0.033 / 0.031 mm lateral /
  // vertical; 0.050 / 0.049 mm with a median over 2 mm).
  const fs::path dir =
      fs::temp_directory_path() / ("seamtrack-track-job-" + std::to_string(::getpid()));
  const CliRun r =
      seamtrack("track '" + (kSourceDir / "examples/jobs/track-lap-seam.yaml").string() +
                "' --calibration truth --out '" + dir.string() + "' --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto tracked = nlohmann::json::parse(r.out)["tracked_pass"]["positioning_error_mm"];
  EXPECT_GT(tracked["samples"].get<int>(), 2000);
  EXPECT_LT(tracked["lateral"]["max"].get<double>(), 0.045) << tracked;
  EXPECT_LT(tracked["vertical"]["max"].get<double>(), 0.045) << tracked;
  fs::remove_all(dir);
}

TEST(Cli, TrackStopsTheRobotWhenTheSeamEndsBeforeTheDrawnOne) {
  // The drawn seam runs 60 mm past the sheets' end (x = 900 in the base frame).
  const fs::path dir = fs::temp_directory_path() / ("seamtrack-lost-" + std::to_string(::getpid()));
  const fs::path job =
      write_track_job(dir, "[960, 0, 2]", "speed_mm_s: 40\ntracker: {grace_mm: 4}\n");
  const CliRun r =
      seamtrack("track '" + job.string() + "' --out '" + (dir / "out").string() + "' --json -");
  EXPECT_EQ(r.code, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["tracking"]["stopped"].get<bool>()) << r.out;
  const std::string message = j["tracking"]["message"].get<std::string>();
  EXPECT_TRUE(has(message, "stopped: no seam at s = ")) << message;
  EXPECT_TRUE(has(message, "of 4 mm")) << message;
  fs::remove_all(dir);
}

TEST(Cli, TrackRefusesAJobWithAnUnknownKey) {
  const fs::path dir =
      fs::temp_directory_path() / ("seamtrack-badjob-" + std::to_string(::getpid()));
  const fs::path job = write_track_job(dir, "[730, 0, 2]", "trackr: {limit_mm: 5}\n");
  const CliRun r = seamtrack("track '" + job.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "trackr: unknown key")) << r.err;
  fs::remove_all(dir);
}

}  // namespace
