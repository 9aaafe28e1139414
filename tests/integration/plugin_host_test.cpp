// Discovery and the version handshake, against real (deliberately broken) shared libraries.
#include <dlfcn.h>

#include <gtest/gtest.h>

#include "fixture_paths.hpp"
#include "seamtrack/host/plugin_registry.hpp"

namespace seamtrack::host {
namespace {

using testpaths::fixture;
using testpaths::kFixtureDir;

class FixtureRegistry : public ::testing::Test {
 protected:
  void SetUp() override { registry.scan({{kFixtureDir, "test"}}); }

  // The refusal for a file, or a failure.
  const Refusal& refusal(const char* name) {
    const auto file = fixture(name);
    for (const auto& r : registry.refusals())
      if (r.file == file) return r;
    ADD_FAILURE() << "no refusal for " << file;
    static Refusal none;
    return none;
  }

  PluginRegistry registry;
};

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_F(FixtureRegistry, TheHostGoesOnAndLoadsEveryGoodPlugin) {
  for (const char* name :
       {"fixture-robot", "fixture-sensor", "fixture-detector", "fixture-optimiser"})
    EXPECT_TRUE(registry.find(name).ok()) << name;
  // Nine broken descriptors or notes, the other-ABI link, the duplicate, the path name and the text
  // file are refused; the three whose create fails load (they are refused when instantiated).
  EXPECT_EQ(registry.refusals().size(), 13u);
}

TEST_F(FixtureRegistry, WrongAbiInTheDescriptorAloneIsRefusedToo) {
  EXPECT_EQ(refusal("broken-wrong-abi-no-note").error.message,
            "plugin ABI 2 (built against SDK 9.0.0) does not match host ABI 1 (SDK 0.1.0): rebuild "
            "the plugin against seamtrack SDK 0.1.0");
}

TEST_F(FixtureRegistry, WrongAbiNamesFileBothVersionsAndTheFix) {
  const Refusal& r = refusal("broken-wrong-abi");
  EXPECT_EQ(r.error.source, fixture("broken-wrong-abi").string());
  EXPECT_EQ(r.error.code, ErrorCode::incompatible);
  EXPECT_EQ(r.error.message,
            "plugin ABI 2 (built against SDK 9.0.0) does not match host ABI 1 (SDK 0.1.0): rebuild "
            "the plugin against seamtrack SDK 0.1.0");
}

TEST_F(FixtureRegistry, NewerApiIsRefusedWithBothApiVersions) {
  const Refusal& r = refusal("broken-newer-api");
  EXPECT_TRUE(contains(r.error.message, "plugin needs API 3 (built against SDK 0.99.0)"));
  EXPECT_TRUE(contains(r.error.message, "this host provides API 2 (SDK 0.1.0)"));
  EXPECT_EQ(r.name, "broken-newer-api");
}

TEST_F(FixtureRegistry, NewerApiIsRefusedFromItsNoteWithoutRunningAnyOfItsCode) {
  // The library calls a function this host lacks and aborts the process if it is ever loaded:
  // that this test runs at all shows the version note was read from the file instead.
  const Refusal& r = refusal("broken-needs-newer-host");
  EXPECT_EQ(
      r.error.message,
      "plugin needs API 3 (built against SDK 0.2.0) but this host provides API 2 (SDK 0.1.0): "
      "upgrade seamtrack, or rebuild the plugin against SDK 0.1.0");
  EXPECT_EQ(r.name, "broken-needs-newer-host");
}

TEST_F(FixtureRegistry, LinkedAgainstAnotherAbisLibraryIsRefusedBeforeLoading) {
  EXPECT_EQ(
      refusal("broken-other-abi-library").error.message,
      "plugin is linked against libseamtrack.so.99, but this host is libseamtrack.so.1 (ABI 1, "
      "SDK 0.1.0): rebuild the plugin against seamtrack SDK 0.1.0");
}

TEST_F(FixtureRegistry, MissingDescriptorSaysWhatToExport) {
  const Refusal& r = refusal("broken-no-descriptor");
  EXPECT_EQ(r.error.code, ErrorCode::not_found);
  EXPECT_TRUE(contains(r.error.message, "does not export `seamtrack_plugin_descriptor`"));
  EXPECT_EQ(r.name, "broken-no-descriptor");  // from its version note
}

TEST_F(FixtureRegistry, UnknownKindListsTheKnownOnes) {
  EXPECT_TRUE(contains(refusal("broken-unknown-kind").error.message,
                       "unknown kind 99 (this host knows sensor=1, robot-link=2, detector=3, "
                       "optimiser=4)"));
}

TEST_F(FixtureRegistry, ForeignStandardLibraryIsRefused) {
  const Refusal& r = refusal("broken-bad-stdlib");
  EXPECT_TRUE(contains(r.error.message, "`libc++/abi-1` (Clang 17.0.0)"));
  EXPECT_TRUE(contains(r.error.message, "the host uses `libstdc++/cxx11-abi`"));
}

TEST_F(FixtureRegistry, TruncatedDescriptorIsRefused) {
  EXPECT_TRUE(contains(refusal("broken-small-descriptor").error.message,
                       "descriptor is 16 bytes, smaller than the 32 every seamtrack ABI starts "
                       "with"));
}

TEST_F(FixtureRegistry, ABrokenSchemaIsRefusedNamingTheParameter) {
  EXPECT_EQ(refusal("broken-bad-schema").error.message,
            "parameter #0 `gain` in the schema: the default 12 is outside its range [0, 10]");
}

TEST_F(FixtureRegistry, DuplicateNameKeepsTheFirstAndNamesIt) {
  const Refusal& r = refusal("zz-duplicate-name");
  EXPECT_EQ(r.name, "fixture-robot");
  EXPECT_TRUE(
      contains(r.error.message, "duplicate plugin name `fixture-robot`: already provided by " +
                                    fixture("fixture-robot").string()));
  EXPECT_EQ((*registry.find("fixture-robot"))->info().file, fixture("fixture-robot"));
}

TEST_F(FixtureRegistry, NamesWithPathCharactersAreRefused) {
  EXPECT_TRUE(contains(refusal("broken-path-name").error.message,
                       "plugin name \"../../etc/evil\" is not allowed"));
}

TEST_F(FixtureRegistry, AFileThatIsNoLibraryIsRefused) {
  EXPECT_TRUE(contains(refusal("broken-not-elf").error.message, "cannot be loaded:"));
}

TEST_F(FixtureRegistry, UnknownNameListsPluginsFoundAndDirectoriesSearched) {
  const auto r = registry.find("fixture-robt");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_TRUE(
      contains(r.error().message, "unknown plugin `fixture-robt`; did you mean `fixture-robot`?"));
  EXPECT_TRUE(contains(r.error().message, "found: broken-constructor-throws, broken-create-null"));
  EXPECT_TRUE(contains(r.error().message, "searched: " + kFixtureDir.string() + " (test)"));
}

TEST_F(FixtureRegistry, ARefusedNameIsReportedAsFoundButRefused) {
  const auto r = registry.find("broken-newer-api");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.error().message, "plugin `broken-newer-api` was found in"));
  EXPECT_TRUE(contains(r.error().message, "but refused: plugin needs API 3"));
}

TEST(PluginRegistry, ScansInSortedOrderAndSkipsMissingDirectories) {
  PluginRegistry registry;
  registry.scan({{"/nonexistent/seamtrack", "test"}, {kFixtureDir, "test"}});
  ASSERT_EQ(registry.searched().size(), 2u);
  std::vector<std::string> files;
  for (const auto& p : registry.plugins()) files.push_back(p->info().file.filename().string());
  EXPECT_EQ(files, (std::vector<std::string>{"broken-constructor-throws.so",
                                             "broken-create-null.so", "broken-create-throws.so",
                                             "fixture-detector.so", "fixture-optimiser.so",
                                             "fixture-robot.so", "fixture-sensor.so"}));
}

TEST(PluginRegistry, ADirectoryReachedTwiceIsSearchedOnceAndNothingIsItsOwnDuplicate) {
  const auto dirs =
      standard_search_dirs({kFixtureDir, kFixtureDir / ".." / kFixtureDir.filename()});
  EXPECT_EQ(dirs[0].dir, kFixtureDir);
  EXPECT_NE(dirs[1].dir, kFixtureDir);
  PluginRegistry registry;
  registry.scan({{kFixtureDir, "a"}, {kFixtureDir / ".", "b"}});  // scanned twice on purpose
  EXPECT_EQ(registry.plugins().size(), 7u);
  EXPECT_EQ(registry.refusals().size(), 13u);
  for (const auto& r : registry.refusals())
    EXPECT_EQ(r.error.message.find("duplicate plugin name `fixture-robot`: already provided by " +
                                   fixture("fixture-robot").string() + ";"),
              r.file.filename() == "zz-duplicate-name.so" ? 0u : std::string::npos)
        << r.file << ": " << r.error.message;
}

TEST(PluginRegistry, SearchOrderPutsTheManifestThenTheEnvironmentFirst) {
  const char* saved = std::getenv("SEAMTRACK_PLUGIN_PATH");
  const std::string previous = saved != nullptr ? saved : "";
  ::setenv("SEAMTRACK_PLUGIN_PATH", "/opt/a:/opt/b", 1);
  const auto dirs = standard_search_dirs({"/cell/plugins"});
  if (saved != nullptr)
    ::setenv("SEAMTRACK_PLUGIN_PATH", previous.c_str(), 1);
  else
    ::unsetenv("SEAMTRACK_PLUGIN_PATH");
  ASSERT_GE(dirs.size(), 4u);
  EXPECT_EQ(dirs[0].dir, "/cell/plugins");
  EXPECT_EQ(dirs[0].origin, "manifest");
  EXPECT_EQ(dirs[1].dir, "/opt/a");
  EXPECT_EQ(dirs[2].dir, "/opt/b");
  EXPECT_EQ(dirs[2].origin, "SEAMTRACK_PLUGIN_PATH");
  EXPECT_EQ(dirs[3].origin, "build tree");  // these tests run uninstalled
  EXPECT_EQ(dirs[3].dir, testpaths::kPluginDir);
}

TEST(PluginLibrary, TheLibraryStaysLoadedWhileItIsShared) {
  const auto file = fixture("fixture-sensor");
  std::weak_ptr<PluginLibrary> weak;
  {
    auto lib = PluginLibrary::open(file);
    ASSERT_TRUE(lib.ok());
    weak = *lib;
    void* probe = dlopen(file.c_str(), RTLD_NOW | RTLD_NOLOAD);
    EXPECT_NE(probe, nullptr);
    if (probe != nullptr) dlclose(probe);  // balance the probe's reference
  }
  EXPECT_TRUE(weak.expired());
  EXPECT_EQ(dlopen(file.c_str(), RTLD_NOW | RTLD_NOLOAD), nullptr) << "still loaded";
}

TEST(PluginName, OnlyIdentitiesNotPaths) {
  EXPECT_TRUE(is_valid_plugin_name("yaskawa-hses"));
  EXPECT_TRUE(is_valid_plugin_name("v-groove_2.1"));
  for (const char* bad : {"", "../x", "a/b", "a\\b", ".hidden", "a..b", "a b", "x*"})
    EXPECT_FALSE(is_valid_plugin_name(bad)) << bad;
}

}  // namespace
}  // namespace seamtrack::host
