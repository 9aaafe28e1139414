// `seamtrack weld` end to end on the virtual cell (label slow): the multilayer pipe job against
// issue 8's targets, the refusal of a groove out of tolerance, and a job killed mid-layer that
// resumes from its journal to the same final geometry.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>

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

class Weld : public testcli::ScratchTest {
 protected:
  Weld() : ScratchTest("weld") {}
  static std::string job(const char* name) {
    return "'" + (kSourceDir / "examples" / "jobs" / name).string() + "'";
  }
  json read(const std::string& file) const { return json::parse(slurp(dir_ / file)); }
};

// The final cross-section of each section (lateral -> height above the plate line).
std::vector<std::map<long, double>> final_profiles(const json& result) {
  std::vector<std::map<long, double>> out;
  for (const json& s : result["sections"]) {
    std::map<long, double> profile;
    const auto lateral = s["profile"]["lateral_mm"].get<std::vector<double>>();
    const auto height = s["profile"]["height_mm"].get<std::vector<double>>();
    for (std::size_t k = 0; k < lateral.size(); ++k)
      profile[std::lround(lateral[k] * 10)] = height[k];
    out.push_back(profile);
  }
  return out;
}

// Issue 8's targets on the paper's pipe with the gap 1-3 mm around it.
TEST_F(Weld, ThePipeJobMeetsTheTargets) {
  const auto r = run_in(dir_, "weld " + job("weld-pipe.yaml") + " --out out --json weld.json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json w = read("weld.json");
  std::printf(
      "weld-pipe: %d layers, %d beads, fill error max %.2f %% (truth %.2f %%), deviation %.3f mm\n",
      w["layers"].get<int>(), w["beads"].get<int>(), w["fill_error_max_pct"].get<double>(),
      w["truth"]["fill_error_max_pct"].get<double>(), w["max_deviation_mm"].get<double>());
  EXPECT_EQ(w["scanned_by"], "positioner");  // the cell's pipe turns under the still head
  EXPECT_TRUE(has(r.out, "8 sections scanned in one turn of the positioner")) << r.out;
  EXPECT_EQ(w["layers"], 5);
  EXPECT_GE(w["beads"].get<int>(), 5);
  EXPECT_LE(w["fill_error_max_pct"].get<double>(), 3.0);
  EXPECT_LE(w["truth"]["fill_error_max_pct"].get<double>(), 3.0);  // the metal really laid
  EXPECT_LE(w["max_deviation_mm"].get<double>(), 0.5);
  EXPECT_EQ(w["inspection"]["level"], "B");
  EXPECT_TRUE(w["inspection"]["passed"].get<bool>());
  EXPECT_EQ(w["inspection"]["findings"].size(), 8u * 5u);  // four ISO 5817 items + the tolerance
  // The gap the scanner found follows the scene's 1-3 mm; the root layer runs faster where it is
  // narrow (less to fill), and each layer starts one section later.
  const json& sections = w["sections"];
  ASSERT_EQ(sections.size(), 8u);
  EXPECT_NEAR(sections[0]["root_gap_mm"].get<double>(), 3.0, 0.15);
  EXPECT_NEAR(sections[4]["root_gap_mm"].get<double>(), 1.0, 0.15);
  const json& root = w["layer_plan"][0];
  EXPECT_GT(root["speed_mm_s"][4].get<double>(), 1.5 * root["speed_mm_s"][0].get<double>());
  for (int layer = 0; layer < 5; ++layer)
    EXPECT_DOUBLE_EQ(w["layer_plan"][layer]["start_deg"].get<double>(), 45.0 * layer);
  // The journal says done; the report and its figures are there.
  EXPECT_EQ(read("out/job-state.json")["stage"], "done");
  for (const char* file :
       {"weld.html", "gap-speed.png", "fill.png", "profiles-1.png", "profiles-2.png"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / file)) << file;
  EXPECT_TRUE(has(slurp(dir_ / "out" / "weld.html"), "passed"));
}

// A gap of 0.5-7.5 mm cannot be filled at constant fill within the speed limits: refused after
// the scan, nothing welded, the section named.
TEST_F(Weld, AnOutOfToleranceGrooveIsRefusedBeforeWelding) {
  const auto r = run_in(
      dir_, "weld " + job("weld-pipe-out-of-tolerance.yaml") + " --out out --json weld.json");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  const json w = read("weld.json");
  EXPECT_TRUE(w["refused"].get<bool>());
  EXPECT_EQ(w["scanned_by"], "robot");  // this cell has no positioner: tangent passes
  EXPECT_TRUE(has(w["message"].get<std::string>(), "section 4 (180 deg)")) << w["message"];
  ASSERT_FALSE(w["findings"].empty());
  for (const json& f : w["findings"]) EXPECT_EQ(f["section"], 4) << f;
  EXPECT_TRUE(has(r.out, "refused before welding")) << r.out;
  const json journal = read("out/job-state.json");
  EXPECT_EQ(journal["stage"], "refused");
  EXPECT_TRUE(journal["layers"].empty());  // not one bead
  // And it is not resumed.
  const auto again =
      run_in(dir_, "weld " + job("weld-pipe-out-of-tolerance.yaml") + " --out out --resume");
  EXPECT_NE(again.code, 0);
  EXPECT_TRUE(has(again.err, "refused before welding: nothing to resume")) << again.err;
}

// The groove's widest and narrowest sections where the scene has them, by either way of scanning:
// the out-of-tolerance groove turned by 90 deg (0.5 mm at phi = 270 deg, 7.5 mm at 90 deg) is
// refused for section 6 alone. A section assignment mirrored or turned the wrong way would name
// section 2 (the scene's own groove is symmetric about phi = 0, which cannot tell).
TEST_F(Weld, TheSectionsAreWhereTheGrooveIs) {
  std::string scene = slurp(kSourceDir / "data" / "scenes" / "v-groove-pipe-out-of-tolerance.yaml");
  const auto replace = [](std::string& text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace(scene, "amplitude_mm: 3.5, phase_deg: 0}", "amplitude_mm: 3.5, phase_deg: 90}");
  std::ofstream(dir_ / "turned.yaml") << scene;
  const std::string cell_text =
      slurp(kSourceDir / "examples" / "cells" / "weld-pipe-out-of-tolerance.yaml");
  const std::string job_text =
      slurp(kSourceDir / "examples" / "jobs" / "weld-pipe-out-of-tolerance.yaml");
  for (const bool positioner : {false, true}) {
    const std::string name = positioner ? "positioner" : "robot";
    std::string cell = cell_text, job = job_text;
    replace(cell, "scene: v-groove-pipe-out-of-tolerance",
            "scene: " + (dir_ / "turned.yaml").string());
    if (positioner)
      replace(cell, "plugin: simulated-robot }",
              "plugin: simulated-robot, params: { positioner: true } }");
    std::ofstream(dir_ / (name + "-cell.yaml")) << cell;
    replace(job, "cell: ../cells/weld-pipe-out-of-tolerance.yaml", "cell: " + name + "-cell.yaml");
    std::ofstream(dir_ / (name + "-job.yaml")) << job;
    const auto r =
        run_in(dir_, "weld " + name + "-job.yaml --out " + name + " --json " + name + ".json");
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    const json w = read(name + ".json");
    EXPECT_EQ(w["scanned_by"], name);
    EXPECT_TRUE(has(w["message"].get<std::string>(), "section 6 (270 deg)")) << w["message"];
    ASSERT_FALSE(w["findings"].empty()) << name;
    for (const json& f : w["findings"]) EXPECT_EQ(f["section"], 6) << name << ": " << f;
  }
}

// Killed in the second layer (13 bead sections in: the first layer's 9 and 4 of the second's),
// the job resumes from the journal and ends with the same final geometry as a run that was never
// interrupted (within the scans' noise: the resumed process scans with fresh noise). This job
// leaves the positioner still and scans by the robot alone (`scan.positioner: false`), so that
// both ways of scanning weld the whole pipe to the targets.
TEST_F(Weld, AJobKilledMidLayerResumesToTheSameGeometry) {
  std::string text = slurp(kSourceDir / "examples" / "jobs" / "weld-pipe.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("cell: ../cells/weld-pipe.yaml",
          "cell: " + (kSourceDir / "examples" / "cells" / "weld-pipe.yaml").string());
  replace("positioner: true }", "positioner: false }");
  std::ofstream(dir_ / "robot-alone.yaml") << text;
  const std::string job = "robot-alone.yaml";
  const auto whole = run_in(dir_, "weld " + job + " --out whole --json whole.json");
  ASSERT_EQ(whole.code, 0) << whole.out << whole.err;
  EXPECT_EQ(read("whole.json")["scanned_by"], "robot");
  EXPECT_LE(read("whole.json")["fill_error_max_pct"].get<double>(), 3.0);
  const auto killed = run_in(dir_, "weld " + job + " --out cut --crash-after 13");
  EXPECT_EQ(killed.code, 128 + 9) << killed.out << killed.err;  // SIGKILL, as the shell reports it
  const json journal = read("cut/job-state.json");
  EXPECT_EQ(journal["stage"], "welding");
  ASSERT_EQ(journal["layers"].size(), 2u);
  EXPECT_EQ(journal["layers"][0]["sections_done"][0], 9);
  EXPECT_EQ(journal["layers"][1]["sections_done"][0], 4);
  // A new run over the unfinished journal is refused; --resume continues it.
  const auto fresh = run_in(dir_, "weld " + job + " --out cut");
  EXPECT_NE(fresh.code, 0);
  EXPECT_TRUE(has(fresh.err, "--resume")) << fresh.err;
  const auto resumed = run_in(dir_, "weld " + job + " --out cut --resume --json cut.json");
  ASSERT_EQ(resumed.code, 0) << resumed.out << resumed.err;
  EXPECT_TRUE(has(resumed.out, "13 bead sections from the journal")) << resumed.out;
  EXPECT_TRUE(has(resumed.out, "resumed after section 4")) << resumed.out;
  const json a = read("whole.json"), b = read("cut.json");
  EXPECT_EQ(b["layers"], 5);
  EXPECT_TRUE(b["inspection"]["passed"].get<bool>());
  EXPECT_LE(b["fill_error_max_pct"].get<double>(), 3.0);
  const auto pa = final_profiles(a), pb = final_profiles(b);
  ASSERT_EQ(pa.size(), pb.size());
  double worst = 0, squares = 0;
  int n = 0;
  for (std::size_t s = 0; s < pa.size(); ++s)
    for (const auto& [lateral, height] : pa[s])
      if (auto it = pb[s].find(lateral); it != pb[s].end()) {
        const double d = height - it->second;
        worst = std::max(worst, std::abs(d));
        squares += d * d;
        ++n;
      }
  ASSERT_GT(n, 1000);
  const double rms = std::sqrt(squares / n);
  std::printf(
      "resumed against uninterrupted: final profiles within %.3f mm (rms %.3f mm, %d points)\n",
      worst, rms, n);
  // Each point is a median over one section's profiles of one scan: two scans of the same surface
  // differ by about 0.025 mm rms here. The same geometry is the same to that, far inside the
  // 0.5 mm tolerance.
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(worst, 0.15);
}

// A typo in the job is refused with its key before the cell starts.
TEST_F(Weld, AJobsUnknownKeyIsNamed) {
  std::ofstream(dir_ / "bad.yaml")
      << "job: bad\ncell: " << (kSourceDir / "examples/cells/weld-pipe.yaml").string()
      << "\npipe: {pose: [600, 0, 0, 0, 0, 0]}\nlayer: 5\n"
         "inspection: {level: A}\n";
  const auto r = run_in(dir_, "weld bad.yaml");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_TRUE(has(r.err, "layer: unknown key")) << r.err;
}

}  // namespace

namespace {

// `seamtrack demo`, the README's main job: calibrate, validate the lap-seam edge, weld the pipe,
// all with the Yaskawa link against the emulated controller; one folder whose index links it all.
TEST_F(Weld, TheDemoTellsTheWholeStory) {
  const auto r = run_in(dir_, "demo --repeats 2 --out demo --json demo.json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json d = read("demo.json");
  EXPECT_TRUE(d["calibration"]["accepted"].get<bool>());
  EXPECT_LT(d["calibration"]["dev_mm"].get<double>(), 0.1);  // the paper's threshold
  EXPECT_EQ(d["lap_seam"]["poses"].size(), 7u);
  EXPECT_EQ(d["weld"]["layers"], 5);
  EXPECT_EQ(d["weld"]["scanned_by"], "positioner");  // the emulated controller's station S1
  EXPECT_LE(d["weld"]["fill_error_max_pct"].get<double>(), 3.0);
  EXPECT_LE(d["weld"]["max_deviation_mm"].get<double>(), 0.5);
  EXPECT_TRUE(d["weld"]["inspection"]["passed"].get<bool>());
  const std::string index = slurp(dir_ / "demo" / "index.html");
  for (const char* link : {"calibration/report/report.html", "lap-seam/lap-seam-validation.png",
                           "weld/weld.html", "weld/gap-speed.png", "summary.json"}) {
    EXPECT_TRUE(has(index, link)) << link;
    EXPECT_TRUE(fs::exists(dir_ / "demo" / link)) << link;
  }
  EXPECT_TRUE(has(r.out, "[4/4] writing the report")) << r.out;
  EXPECT_TRUE(has(r.out, "an HSES controller on 127.0.0.1")) << r.out;
}

}  // namespace
