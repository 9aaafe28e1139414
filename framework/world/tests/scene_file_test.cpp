// Scene files: the shipped ones load; bad ones are refused with file:line:column, the key and why.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "seamtrack/world/cone_plate.hpp"
#include "seamtrack/world/lap_joint.hpp"
#include "seamtrack/world/scene.hpp"
#include "seamtrack/world/v_groove_pipe.hpp"

namespace seamtrack::world {
namespace {
namespace fs = std::filesystem;

const char* const kSmallPlate = R"(seamtrack_scene: 1
kind: cone-plate
name: test
plate:
  size_mm: [100, 80]
  thickness_mm: 15
  raster_mm: 4
  hole_count: [23, 19]
  cone_angle_deg: 120
  hole_diameter_mm: 2.5
  large_hole_diameter_mm: 4
)";

// kSmallPlate with one line replaced (1-based) or appended (line 0).
std::string edited(int line, const std::string& text) {
  std::string out;
  std::istringstream in(kSmallPlate);
  int n = 0;
  for (std::string l; std::getline(in, l);) out += (++n == line ? text : l) + "\n";
  if (line == 0) out += text + "\n";
  return out;
}

std::string error_of(const std::string& yaml) {
  auto scene = parse_scene(yaml, "test.yaml");
  if (scene.ok()) return "(no error)";
  EXPECT_EQ(scene.error().code, ErrorCode::invalid_argument);
  return scene.error().message;
}

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

TEST(SceneFile, EveryShippedSceneLoadsByName) {
  for (const char* name : {"cone-plate-small", "cone-plate-small-dirty", "cone-plate-large",
                           "lap-joint", "v-groove-pipe"}) {
    auto scene = load_scene(name);
    ASSERT_TRUE(scene.ok()) << scene.error().what();
    EXPECT_EQ((*scene)->name(), name);
    EXPECT_FALSE((*scene)->scan_passes().empty());
  }
}

TEST(SceneFile, ShippedScenesHaveThePapersNumbers) {
  auto small = load_scene(SEAMTRACK_SCENE_DIR "/cone-plate-small.yaml");  // by path
  ASSERT_TRUE(small.ok()) << small.error().what();
  ASSERT_EQ((*small)->kind(), "cone-plate");
  const auto& plate = dynamic_cast<const ConePlate&>(**small);
  EXPECT_EQ(plate.holes().size(), 437u);
  EXPECT_DOUBLE_EQ(plate.large_hole_diameter_mm(), 4);
  EXPECT_NEAR(plate.beta_rad(), std::numbers::pi / 3, 1e-15);
  EXPECT_EQ(plate.scan_passes()[0].from, Eigen::Vector3d(-55, 0, 0));

  auto large = load_scene("cone-plate-large");
  ASSERT_TRUE(large.ok());
  const auto& big = dynamic_cast<const ConePlate&>(**large);
  EXPECT_EQ(big.holes().size(), 143u);
  EXPECT_DOUBLE_EQ(big.thickness_mm(), 20);
  EXPECT_NEAR(big.beta_rad(), std::numbers::pi / 4, 1e-15);
  EXPECT_EQ(big.large_holes()[1], (ConePlate::GridIndex{9, 5}));

  auto lap = load_scene("lap-joint");
  ASSERT_TRUE(lap.ok());
  const auto& joint = dynamic_cast<const LapJoint&>(**lap);
  EXPECT_EQ(joint.edge_top(0), Eigen::Vector3d(0, 0, 2));
  EXPECT_DOUBLE_EQ(joint.overlap_mm(), 40);

  auto pipe_scene = load_scene("v-groove-pipe");
  ASSERT_TRUE(pipe_scene.ok());
  const auto& pipe = dynamic_cast<const VGroovePipe&>(**pipe_scene);
  EXPECT_NEAR(pipe.gap_at(0), 2.5, 1e-15);
  EXPECT_NEAR(pipe.included_angle_rad(), std::numbers::pi / 3, 1e-15);
  EXPECT_EQ(pipe.scan_passes().size(), 8u);
}

TEST(SceneFile, DirtyPlateHasFivePercentOfItsRegularHolesCorrupted) {
  auto scene = load_scene("cone-plate-small-dirty");
  ASSERT_TRUE(scene.ok()) << scene.error().what();
  const auto& plate = dynamic_cast<const ConePlate&>(**scene);
  const auto& g = plate.geometry();
  ASSERT_TRUE(g.defects.random);
  EXPECT_EQ(g.defects.random->seed, 3u);
  EXPECT_DOUBLE_EQ(g.defects.random->fraction, 0.05);
  EXPECT_DOUBLE_EQ(g.defects.random->burr_offset_mm, 0.3);
  int plugged = 0, burr = 0;
  for (const auto& h : plate.holes()) {
    plugged += h.defect == ConePlate::Defect::plugged;
    burr += h.defect == ConePlate::Defect::burr;
    if (h.defect != ConePlate::Defect::none) {
      EXPECT_FALSE(h.large);
    }
  }
  EXPECT_EQ(plugged, 11);  // round(0.05 * 434) = 22
  EXPECT_EQ(burr, 11);
  // What seed 3 draws, row by row (a change here changes every result made with this file).
  const auto drawn = g.resolved_defects();
  ASSERT_EQ(drawn.size(), 22u);
  EXPECT_EQ(drawn.front().hole, (ConePlate::GridIndex{13, 0}));
  EXPECT_EQ(drawn.front().kind, ConePlate::Defect::plugged);
  EXPECT_EQ(drawn[2].hole, (ConePlate::GridIndex{18, 1}));
  EXPECT_EQ(drawn[2].kind, ConePlate::Defect::burr);
  EXPECT_NEAR((drawn[2].offset_mm - Eigen::Vector2d(0.294056, 0.059423)).norm(), 0, 1e-6);
  EXPECT_EQ(drawn.back().hole, (ConePlate::GridIndex{16, 18}));
  // Otherwise the small plate.
  EXPECT_EQ(plate.holes().size(), 437u);
  EXPECT_EQ(plate.scan_passes()[0].from, Eigen::Vector3d(-55, 0, 0));
}

TEST(SceneFile, ExplicitDefectsAreRead) {
  auto scene = parse_scene(edited(0, R"(defects:
  holes:
    - {hole: [3, 4], kind: plugged}
    - {hole: [5, 6], kind: burr, offset_mm: [0.3, -0.1]}
  random: {fraction: 0.1})"),
                           "test.yaml");
  ASSERT_TRUE(scene.ok()) << scene.error().what();
  const auto& plate = dynamic_cast<const ConePlate&>(**scene);
  EXPECT_EQ(plate.hole(3, 4).defect, ConePlate::Defect::plugged);
  EXPECT_EQ(plate.hole(5, 6).defect, ConePlate::Defect::burr);
  EXPECT_EQ(plate.hole(5, 6).centre, Eigen::Vector3d(-24, -12, 0));
  EXPECT_NEAR((plate.hole(5, 6).actual_centre - Eigen::Vector3d(-23.7, -12.1, 0)).norm(), 0, 1e-15);
  // Defaults: seed 1, 0.3 mm burrs; round(0.1 * 434) = 43 besides the explicit two.
  EXPECT_EQ(plate.geometry().defects.random->seed, 1u);
  EXPECT_DOUBLE_EQ(plate.geometry().defects.random->burr_offset_mm, 0.3);
  EXPECT_EQ(plate.geometry().resolved_defects().size(), 45u);
  auto empty = parse_scene(edited(0, "defects: {holes: []}"), "test.yaml");
  ASSERT_TRUE(empty.ok()) << empty.error().what();
  EXPECT_TRUE(dynamic_cast<const ConePlate&>(**empty).geometry().resolved_defects().empty());
}

TEST(SceneFile, BadDefectsAreRefusedAtTheirKey) {
  // `defects:` is line 12; its entries start on line 13 (random) or 14 (holes). A missing key
  // is reported at its parent's key.
  auto defects = [](const std::string& body) { return error_of(edited(0, "defects:\n" + body)); };
  EXPECT_EQ(defects("  holes:\n    - {hole: [3, 4], kind: plugd}"),
            "test.yaml:14:28: defects.holes[0].kind: unknown kind `plugd`; did you mean "
            "`plugged`? (kinds: plugged, burr)");
  EXPECT_EQ(defects("  holes:\n    - {hole: [3, 4], kind: burr}"),
            "test.yaml:14:7: defects.holes[0].offset_mm: missing required key `offset_mm`");
  EXPECT_EQ(defects("  holes:\n    - {hole: [3, 4], kind: plugged, offset_mm: [0.1, 0]}"),
            "test.yaml:14:48: defects.holes[0].offset_mm: only a burr has an offset; this hole "
            "is plugged");
  EXPECT_EQ(defects("  holes:\n    - {hole: [3, 4], kind: plugged}\n"
                    "    - {hole: [30, 4], kind: plugged}"),
            "test.yaml:15:14: defects.holes[1].hole: (30, 4) is outside the 23 x 19 grid (i in "
            "0..22, j in 0..18)");
  EXPECT_CONTAINS(defects("  holes:\n    - {hole: [11, 9], kind: plugged}"),
                  "test.yaml:14:14: defects.holes[0].hole: (11, 9) is the origin hole: the three "
                  "large holes fix the plate's frame");
  EXPECT_EQ(defects("  holes:\n    - {hole: [5, 6], kind: burr, offset_mm: [0.8, 0]}"),
            "test.yaml:14:45: defects.holes[0].offset_mm: must be shorter than 0.75 mm ((raster "
            "- hole diameter) / 2) so that neighbouring cavities never overlap, got 0.8 mm");
  EXPECT_EQ(defects("  holes:\n    - {hole: [5, 6], kind: burr, offset_mm: [0.1]}"),
            "test.yaml:14:45: defects.holes[0].offset_mm: expected a list of 2 numbers, got 1 "
            "element");
  EXPECT_EQ(defects("  holes: {hole: [5, 6]}"),
            "test.yaml:13:10: defects.holes: expected a list of defects ({hole: [i, j], kind: "
            "plugged} or {hole: [i, j], kind: burr, offset_mm: [x, y]})");
  EXPECT_EQ(defects("  random: {fraction: 0.6, seed: 3}"),
            "test.yaml:13:22: defects.random.fraction: must be in [0, 0.5], got 0.6");
  EXPECT_EQ(defects("  random: {fraction: 0.05, seed: -3}"),
            "test.yaml:13:34: defects.random.seed: must be >= 0, got -3");
  EXPECT_EQ(defects("  random: {fraction: 0.05, burr_offset_mm: 1}"),
            "test.yaml:13:44: defects.random.burr_offset_mm: must be shorter than 0.75 mm "
            "((raster - hole diameter) / 2) so that neighbouring cavities never overlap, got 1 mm");
  EXPECT_EQ(defects("  random: {seed: 3}"),
            "test.yaml:13:3: defects.random.fraction: missing required key `fraction`");
  EXPECT_EQ(defects("  random: {fraction: 0.05, sed: 3}"),
            "test.yaml:13:28: defects.random.sed: unknown key `sed`; did you mean `seed`?");
  EXPECT_EQ(defects("  hole: []"),
            "test.yaml:13:3: defects.hole: unknown key `hole`; did you mean `holes`?");
}

TEST(SceneFile, MinimalFileTakesTheDefaults) {
  auto scene = parse_scene(kSmallPlate, "test.yaml");
  ASSERT_TRUE(scene.ok()) << scene.error().what();
  const auto& plate = dynamic_cast<const ConePlate&>(**scene);
  EXPECT_EQ(plate.large_holes()[0], (ConePlate::GridIndex{11, 9}));
  EXPECT_TRUE(plate.has_floor());
  EXPECT_EQ(plate.scan_passes()[0].speed_mm_s, 30);
  auto pipe = parse_scene(
      "seamtrack_scene: 1\nkind: v-groove-pipe\nname: p\npipe: {outer_diameter_mm: 200, "
      "wall_mm: 10}\n",
      "p.yaml");
  ASSERT_TRUE(pipe.ok()) << pipe.error().what();
  EXPECT_NEAR(dynamic_cast<const VGroovePipe&>(**pipe).gap_at(std::numbers::pi), 1.5, 1e-15);
}

TEST(SceneFile, ScanSectionGivesPassesAndSpeed) {
  auto scene = parse_scene(edited(0, R"(scan:
  speed_mm_s: 20
  passes:
    - {from: [-55, 0, 0], to: [55, 0, 0]}
    - {from: [-55, 8, 0], to: [55, 8, 0], up: [0, 0, 2], speed_mm_s: 10})"),
                           "test.yaml");
  ASSERT_TRUE(scene.ok()) << scene.error().what();
  const auto& passes = (*scene)->scan_passes();
  ASSERT_EQ(passes.size(), 2u);
  EXPECT_EQ(passes[0].speed_mm_s, 20);
  EXPECT_EQ(passes[1].speed_mm_s, 10);
  EXPECT_EQ(passes[1].up, Eigen::Vector3d::UnitZ());  // normalised
  EXPECT_EQ(passes[1].from, Eigen::Vector3d(-55, 8, 0));
  auto speed_only = parse_scene(edited(0, "scan: {speed_mm_s: 12}"), "test.yaml");
  ASSERT_TRUE(speed_only.ok());
  EXPECT_EQ((*speed_only)->scan_passes()[0].speed_mm_s, 12);
}

TEST(SceneFile, NegativeRasterNamesTheKeyAndItsPosition) {
  EXPECT_EQ(error_of(edited(7, "  raster_mm: -4")),
            "test.yaml:7:14: plate.raster_mm: must be > 0, got -4");
}

TEST(SceneFile, UnknownKeyGetsADidYouMean) {
  const std::string e = error_of(edited(7, "  rastr_mm: 4"));
  EXPECT_CONTAINS(e, "test.yaml:4:1: plate.raster_mm: missing required key `raster_mm`");
  EXPECT_CONTAINS(e,
                  "test.yaml:7:3: plate.rastr_mm: unknown key `rastr_mm`; did you mean "
                  "`raster_mm`?");
  EXPECT_CONTAINS(error_of(edited(0, "flor: false")),
                  "test.yaml:12:1: flor: unknown key `flor`; did you mean `floor`?");
}

TEST(SceneFile, OverlappingHolesAreRefused) {
  EXPECT_EQ(error_of(edited(10, "  hole_diameter_mm: 4.5")),
            "test.yaml:10:21: plate.hole_diameter_mm: neighbouring holes overlap: a 4.5 mm hole "
            "on a 4 mm raster\n"
            "test.yaml:11:27: plate.large_hole_diameter_mm: the large hole (11, 9) overlaps the "
            "hole (11, 8): their centres are 4 mm apart, their radii add up to 4.25 mm");
}

TEST(SceneFile, ImpossibleGeometryIsRefusedAtItsKey) {
  EXPECT_CONTAINS(error_of(edited(0, "  x_offset: 12")),
                  "test.yaml:12:13: plate.x_offset: the second large hole (23, 9) is outside the "
                  "23 x 19 grid");
  EXPECT_CONTAINS(error_of(edited(5, "  size_mm: [90, 80]")),
                  "test.yaml:5:12: plate.size_mm: the holes do not fit on the plate");
  EXPECT_CONTAINS(error_of(edited(6, "  thickness_mm: 1")),
                  "test.yaml:11:27: plate.large_hole_diameter_mm: the cone of a 4 mm hole (120 "
                  "deg) reaches 1.1547 mm deep, through the 1 mm plate");
  EXPECT_CONTAINS(error_of(edited(0, "  origin_hole: [30, 9]")),
                  "test.yaml:12:16: plate.origin_hole: (30, 9) is outside the 23 x 19 grid");
  // A default that no longer fits is reported at its section.
  EXPECT_CONTAINS(error_of(edited(8, "  hole_count: [5, 5]")),
                  "test.yaml:4:1: plate.x_offset: the second large hole (5, 2) is outside");
}

TEST(SceneFile, WrongVersionIsRefusedBeforeAnythingElse) {
  std::string yaml = kSmallPlate;
  yaml.replace(0, 18, "seamtrack_scene: 2");
  EXPECT_EQ(error_of(yaml + "bogus: 1\n"),
            "test.yaml:1:18: seamtrack_scene: format version 2 is not supported; this seamtrack "
            "reads version 1");
  EXPECT_EQ(error_of("kind: cone-plate\nname: x\n"),
            "test.yaml:1:1: seamtrack_scene: missing: a scene file starts with "
            "`seamtrack_scene: 1`, the version of its format");
}

TEST(SceneFile, UnknownKindIsRefusedWithTheKinds) {
  EXPECT_EQ(error_of(edited(2, "kind: cone-plat")),
            "test.yaml:2:7: kind: unknown kind `cone-plat`; did you mean `cone-plate`? (kinds: "
            "cone-plate, lap-joint, v-groove-pipe)");
}

TEST(SceneFile, WrongTypesAreNamed) {
  EXPECT_EQ(error_of(edited(7, "  raster_mm: \"4\"")),
            "test.yaml:7:14: plate.raster_mm: expected a number, got the text \"4\"; remove the "
            "quotes");
  EXPECT_EQ(error_of(edited(8, "  hole_count: [23]")),
            "test.yaml:8:15: plate.hole_count: expected a list of 2 integers, got 1 element");
  EXPECT_EQ(error_of(edited(8, "  hole_count: [23, 19.5]")),
            "test.yaml:8:20: plate.hole_count[1]: expected an integer, got \"19.5\"");
  EXPECT_EQ(error_of(edited(0, "floor: maybe")),
            "test.yaml:12:8: floor: expected true or false, got \"maybe\"");
  EXPECT_EQ(error_of("seamtrack_scene: 1\nkind: cone-plate\nname: test\nplate: 7\n"),
            "test.yaml:4:8: plate: expected a map, got \"7\"");
  EXPECT_CONTAINS(error_of(edited(0, "scan: {passes: [{from: [0, 0, 0]}]}")),
                  "test.yaml:12:17: scan.passes[0].to: missing required key `to`");
  EXPECT_CONTAINS(error_of(edited(0, "scan: {passes: [{from: [0, 0, 0], to: [0, 0, 0]}]}")),
                  "test.yaml:12:39: scan.passes[0].to: must differ from `from`");
}

TEST(SceneFile, EveryProblemIsReportedInFileOrder) {
  std::string yaml = edited(0, "flor: true");
  yaml.replace(yaml.find("raster_mm: 4"), 12, "raster_mm: x");
  const std::string e = error_of(yaml);
  EXPECT_LT(e.find("7:14: plate.raster_mm"), e.find("12:1: flor"));
}

TEST(SceneFile, SyntaxErrorsAndEmptyFiles) {
  EXPECT_CONTAINS(error_of("seamtrack_scene: 1\nkind: [cone-plate\n"),
                  "test.yaml:3:1: YAML syntax error");
  EXPECT_CONTAINS(error_of(""), "test.yaml:1:1: the file is empty");
  EXPECT_CONTAINS(error_of("- 1\n- 2\n"), "a scene file is a YAML map");
}

TEST(SceneFile, OtherKindsCheckTheirGeometry) {
  EXPECT_CONTAINS(error_of("seamtrack_scene: 1\nkind: lap-joint\nname: l\nsheets:\n  size_mm: "
                           "[300, 100]\n  thickness_mm: 2\n  overlap_mm: 140\n"),
                  "test.yaml:7:15: sheets.overlap_mm: must not exceed the sheets' width (100 mm), "
                  "got 140");
  EXPECT_CONTAINS(
      error_of("seamtrack_scene: 1\nkind: v-groove-pipe\nname: p\npipe: {outer_diameter_mm: 200, "
               "wall_mm: 10}\ngroove:\n  gap_mm: 0.2\n  harmonics: [{k: 1, amplitude_mm: 0.5}]\n"),
      "test.yaml:6:11: groove.gap_mm: the gap goes down to -0.3 mm at phi = 180.0 deg");
  EXPECT_CONTAINS(
      error_of("seamtrack_scene: 1\nkind: v-groove-pipe\nname: p\npipe: {outer_diameter_mm: 200, "
               "wall_mm: 10, length_mm: 10}\ngroove: {included_angle_deg: 120}\n"),
      "test.yaml:5:30: groove.included_angle_deg: the groove is");
  EXPECT_CONTAINS(
      error_of("seamtrack_scene: 1\nkind: v-groove-pipe\nname: p\npipe: {outer_diameter_mm: 200, "
               "wall_mm: 10}\ngroove: {harmonics: [{k: 1, amplitud_mm: 0.5}]}\n"),
      "groove.harmonics[0].amplitud_mm: unknown key `amplitud_mm`; did you mean `amplitude_mm`?");
  auto constant = parse_scene(
      "seamtrack_scene: 1\nkind: v-groove-pipe\nname: p\npipe: {outer_diameter_mm: 200, "
      "wall_mm: 10}\ngroove: {harmonics: []}\n",
      "p.yaml");
  ASSERT_TRUE(constant.ok());
  EXPECT_EQ(dynamic_cast<const VGroovePipe&>(**constant).gap_at(1.0), 2);
}

TEST(SceneFile, UnknownNamesListWhatThereIs) {
  auto scene = load_scene("cone-plate-smal");
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.error().code, ErrorCode::not_found);
  EXPECT_CONTAINS(scene.error().message,
                  "no scene named `cone-plate-smal`; did you mean "
                  "`cone-plate-small`?");
  EXPECT_CONTAINS(scene.error().message, SEAMTRACK_SCENE_DIR);
  EXPECT_CONTAINS(scene.error().message, "lap-joint");
  auto missing = load_scene("no/such/file.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_CONTAINS(missing.error().message, "no/such/file.yaml: no such scene file");
}

TEST(SceneFile, ScenePathIsSearchedFirst) {
  const fs::path dir =
      fs::temp_directory_path() / fs::path("seamtrack-world-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "lap-joint.yaml")
      << "seamtrack_scene: 1\nkind: lap-joint\nname: my-joint\nsheets: {size_mm: [200, 50], "
         "thickness_mm: 3}\n";
  ::setenv("SEAMTRACK_SCENE_PATH", ("/nonexistent:" + dir.string()).c_str(), 1);
  auto scene = load_scene("lap-joint");
  ::unsetenv("SEAMTRACK_SCENE_PATH");
  fs::remove_all(dir);
  ASSERT_TRUE(scene.ok()) << scene.error().what();
  EXPECT_EQ((*scene)->name(), "my-joint");
  EXPECT_EQ(scene_directories().front(), fs::path(SEAMTRACK_SCENE_DIR));
}

}  // namespace
}  // namespace seamtrack::world
