// The cell manifest: every mistake reported at once, with its YAML path and line:column.
#include <gtest/gtest.h>

#include "fixture_paths.hpp"
#include "seamtrack/host/manifest.hpp"

namespace seamtrack::host {
namespace {

using testpaths::kFixtureDir;

class ManifestTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    registry = new PluginRegistry();
    registry->scan({{kFixtureDir, "test"}});
  }
  static void TearDownTestSuite() { delete registry; }

  // Parses and resolves; returns the diagnostics as "line:col path: message".
  std::vector<std::string> check(const std::string& text) {
    result.emplace(parse_manifest_text(text, "cell.yaml"));
    resolve_plugins(*result, *registry);
    std::vector<std::string> out;
    for (const auto& d : result->diagnostics)
      out.push_back(std::to_string(d.mark.line) + ":" + std::to_string(d.mark.column) + " " +
                    d.path + ": " + d.message);
    return out;
  }

  static PluginRegistry* registry;
  std::optional<ManifestCheck> result;  // not assignable (YAML nodes): emplaced
};
PluginRegistry* ManifestTest::registry = nullptr;

const char* kGood = R"(cell: test-cell
robot:
  id: r1
  plugin: fixture-robot
  params: {rate_hz: 500, mode: throw-read, pose: [1, 2, 3, 4, 5, 6], verbose: true}
sensor: {id: s1, plugin: fixture-sensor}
detectors:
  - {id: d1, plugin: fixture-detector, params: {threshold_dn: 12}}
optimisers:
  - id: o1
    plugin: fixture-optimiser
world: {scene: none}
)";

TEST_F(ManifestTest, AValidManifestResolvesEveryComponentAndFillsDefaults) {
  EXPECT_TRUE(check(kGood).empty());
  const Manifest& m = result->manifest;
  EXPECT_EQ(m.cell, "test-cell");
  ASSERT_EQ(m.components().size(), 4u);
  ASSERT_TRUE(m.robot && m.robot->library);
  EXPECT_EQ(*m.robot->resolved.get_number("rate_hz"), 500.0);
  EXPECT_EQ(*m.robot->resolved.get_integer("retries"), 3);  // default
  EXPECT_EQ(*m.robot->resolved.get_string("mode"), "throw-read");
  EXPECT_EQ(*m.robot->resolved.get_bool("verbose"), true);
  EXPECT_EQ(*m.robot->resolved.get_number_list("pose"), (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(*m.detectors[0].resolved.get_number("threshold_dn"), 12.0);
  EXPECT_EQ(*m.optimisers[0].resolved.get_integer("max_iterations"), 100);
  EXPECT_TRUE(m.world.IsMap());
}

TEST_F(ManifestTest, ThreeDistinctMistakesAreAllReportedWithLineAndColumn) {
  const auto d = check(R"(cell: c
robot:
  id: r1
  plugin: fixture-robot
  params:
    rate_hz: 5000
    retries: 1.5
detectrs: []
)");
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0], "6:14 robot.params.rate_hz: 5000 is above the maximum 1000 Hz");
  EXPECT_EQ(d[1], "7:14 robot.params.retries: expected an integer, got \"1.5\"");
  EXPECT_EQ(d[2], "8:1 detectrs: unknown key `detectrs`; did you mean `detectors`?");
}

TEST_F(ManifestTest, UnknownParameterGetsADidYouMean) {
  const auto d = check("cell: c\nrobot: {id: r1, plugin: fixture-robot, params: {rate: 5}}\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0],
            "2:49 robot.params.rate: unknown parameter `rate` of plugin `fixture-robot`; did "
            "you mean `rate_hz`?");
}

TEST_F(ManifestTest, UnknownParameterWithoutANearNameListsTheParameters) {
  const auto d = check("cell: c\nrobot: {id: r1, plugin: fixture-robot, params: {colour: red}}\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].find("(it takes: pose, rate_hz, retries, verbose, mode, address)"),
            std::string::npos);
}

TEST_F(ManifestTest, WrongTypesAreReportedPerValue) {
  const auto d = check(R"(cell: c
robot:
  id: r1
  plugin: fixture-robot
  params:
    verbose: maybe
    rate_hz: fast
    pose: [1, 2, x, 4, 5]
    mode: trow-read
    address: [1, 2]
)");
  ASSERT_EQ(d.size(), 6u);
  EXPECT_EQ(d[0], "6:14 robot.params.verbose: expected true or false, got \"maybe\"");
  EXPECT_EQ(d[1], "7:14 robot.params.rate_hz: expected a number, got \"fast\"");
  EXPECT_EQ(d[2], "8:11 robot.params.pose: expected 6 numbers, got 5");
  EXPECT_EQ(d[3], "8:18 robot.params.pose[2]: expected a number, got \"x\"");
  EXPECT_EQ(d[4],
            "9:11 robot.params.mode: \"trow-read\" is not one of normal, fail-configure, "
            "throw-configure, throw-read, throw-move; did you mean `throw-read`?");
  EXPECT_EQ(d[5], "10:14 robot.params.address: expected a text value, got a list");
}

TEST_F(ManifestTest, QuotedNumbersAreTextNotNumbers) {
  const auto d = check(
      "cell: c\nrobot: {id: r1, plugin: fixture-robot, params: {rate_hz: '250', "
      "verbose: \"true\", address: 10}}\n");
  ASSERT_EQ(d.size(), 2u);  // an unquoted 10 is fine as text
  EXPECT_EQ(d[0],
            "2:58 robot.params.rate_hz: expected a number, got the text \"250\"; remove the "
            "quotes");
  EXPECT_EQ(d[1],
            "2:74 robot.params.verbose: expected true or false, got the text \"true\"; remove "
            "the quotes");
}

TEST_F(ManifestTest, ListElementsAreRangeChecked) {
  const auto d = check(
      "cell: c\nrobot: {id: r1, plugin: fixture-robot, params: {pose: [0, 0, 5000, 0, 0, 0]}}\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].find("robot.params.pose: element 2 = 5000 is above the maximum 1000 mm, deg"),
            std::string::npos);
}

TEST_F(ManifestTest, MissingRequiredParameterSaysWhatItIs) {
  const auto d = check(
      "cell: c\nrobot: {id: r1, plugin: fixture-robot}\n"
      "detectors:\n  - id: d1\n    plugin: fixture-detector\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0],
            "4:5 detectors[0].params.threshold_dn: missing required parameter `threshold_dn` "
            "(number DN: minimum intensity of a point to count)");
}

TEST_F(ManifestTest, UnknownPluginAndWrongKindAreErrorsAtThePluginValue) {
  const auto d = check(
      "cell: c\nrobot: {id: r1, plugin: fixture-detector}\n"
      "sensor: {id: s1, plugin: no-such-sensor}\n");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0],
            "2:25 robot.plugin: plugin `fixture-detector` is a detector, but `robot` needs a "
            "robot-link");
  EXPECT_NE(d[1].find("3:26 sensor.plugin: unknown plugin `no-such-sensor`; found: "),
            std::string::npos);
  EXPECT_NE(d[1].find("searched: " + kFixtureDir.string()), std::string::npos);
}

TEST_F(ManifestTest, IdsAreCheckedAndUnique) {
  const auto d = check(
      "cell: c\nrobot: {id: r1, plugin: fixture-robot}\n"
      "sensor: {id: r1, plugin: fixture-sensor}\n"
      "detectors: [{id: 'D 1', plugin: fixture-detector, params: {threshold_dn: 1}}]\n");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "3:14 sensor.id: id `r1` is used twice; every component needs its own id");
  EXPECT_EQ(d[1],
            "4:18 detectors[0].id: id \"D 1\" must match [a-z][a-z0-9_-]* (at most 64 "
            "characters)");
}

TEST_F(ManifestTest, MissingCellAndRobotAndBadShapes) {
  const auto d = check("sensor: [1, 2]\ndetectors: {id: d1}\n");
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d[0], "1:1 cell: missing required value");
  EXPECT_EQ(d[1], "1:1 robot: missing required key `robot` (the robot link of the cell)");
  EXPECT_EQ(d[2], "1:9 sensor: expected a map with id, plugin and params, got a list");
  EXPECT_EQ(d[3], "2:12 detectors: expected a list of entries, got a map");
}

TEST_F(ManifestTest, EntryKeysAreCheckedToo) {
  const auto d = check("cell: c\nrobot: {id: r1, plugin: fixture-robot, parameters: {}}\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "2:40 robot.parameters: unknown key `parameters`; did you mean `params`?");
}

TEST_F(ManifestTest, DuplicateKeysAreErrors) {
  const auto d = check("cell: a\ncell: b\nrobot: {id: r1, plugin: fixture-robot}\n");
  ASSERT_GE(d.size(), 1u);
  EXPECT_EQ(d[0], "2:1 cell: duplicate key `cell`");
}

TEST_F(ManifestTest, YamlSyntaxErrorsHaveALine) {
  const auto d = check("cell: c\nrobot: {id: r1, plugin: fixture-robot\nsensor: x\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].rfind("3:", 0), 0u) << d[0];
  EXPECT_NE(d[0].find("YAML syntax error"), std::string::npos);
}

TEST_F(ManifestTest, PluginPathsAreRelativeToTheManifest) {
  const ManifestCheck c =
      parse_manifest_text("cell: c\nplugin_paths: [plugins, /abs/dir]\nrobot: {id: r, plugin: p}\n",
                          "/cells/line-3/cell.yaml");
  ASSERT_EQ(c.manifest.plugin_paths.size(), 2u);
  EXPECT_EQ(c.manifest.plugin_paths[0], "/cells/line-3/plugins");
  EXPECT_EQ(c.manifest.plugin_paths[1], "/abs/dir");
}

TEST(ManifestFiles, AnUnreadableFileIsOneDiagnostic) {
  const ManifestCheck c = parse_manifest("/nonexistent/cell.yaml");
  ASSERT_EQ(c.diagnostics.size(), 1u);
  EXPECT_NE(c.diagnostics[0].message.find("cannot read the manifest"), std::string::npos);
}

TEST(ManifestFiles, EveryExampleCellIsValid) {
  std::size_t n = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(testpaths::kSourceDir / "examples/cells")) {
    if (entry.path().extension() != ".yaml") continue;
    PluginRegistry registry;
    const ManifestCheck c = load_manifest(entry.path(), registry);
    for (const auto& d : c.diagnostics) ADD_FAILURE() << format_diagnostic(d, entry.path());
    ++n;
  }
  EXPECT_GE(n, 1u);
}

}  // namespace
}  // namespace seamtrack::host
