// The framework-owned lifecycle, exception conversion and instance ownership, through real plugins.
#include <dlfcn.h>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "fixture_paths.hpp"
#include "fixtures/plugins/fixture_problem.hpp"
#include "seamtrack/host/instance.hpp"
#include "seamtrack/host/logging.hpp"

namespace seamtrack::host {
namespace {

using testpaths::fixture;

std::shared_ptr<PluginLibrary> open(const char* name) {
  auto lib = PluginLibrary::open(fixture(name));
  EXPECT_TRUE(lib.ok()) << (lib ? "" : lib.error().what());
  return lib ? *lib : nullptr;
}

ParamSet robot_params(const std::string& mode = "normal") {
  ParamSet p;
  p.set("pose", std::vector<double>{100, 0, 200, 180, 0, 0});
  p.set("rate_hz", 250.0);
  p.set("retries", std::int64_t{3});
  p.set("verbose", false);
  p.set("mode", mode);
  p.set("address", std::string("127.0.0.1"));
  return p;
}

// A configured fixture sensor: `columns` points per profile on row `row_px`, `exposure_ms` each.
std::unique_ptr<SensorInstance> sensor(std::int64_t columns, double row_px, double exposure_ms) {
  auto s = instantiate<SensorInstance>(open("fixture-sensor"), "s1");
  EXPECT_TRUE(s.ok());
  if (!s) return nullptr;
  ParamSet p;
  p.set("columns", columns);
  p.set("row_px", row_px);
  p.set("exposure_ms", exposure_ms);
  EXPECT_TRUE((*s)->configure(p).ok());
  return std::move(s).value();
}

std::unique_ptr<RobotLinkInstance> robot(const std::string& id = "r1") {
  auto r = instantiate<RobotLinkInstance>(open("fixture-robot"), id);
  EXPECT_TRUE(r.ok());
  return r ? std::move(r).value() : nullptr;
}

TEST(Lifecycle, MotionIsRefusedUnlessActiveWithTheLibcameraStyleMessage) {
  auto r1 = robot();
  ASSERT_TRUE(r1->configure(robot_params()).ok());
  EXPECT_EQ(r1->state(), State::inactive);
  const Status s = r1->move_linear(Pose::Identity(), 10);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::invalid_state);
  EXPECT_EQ(s.error().source, "r1");
  EXPECT_EQ(s.error().message,
            "robot-link `r1` in inactive state trying move_linear() requiring active");
  EXPECT_TRUE(r1->read_pose().ok());  // reading is allowed when inactive
  ASSERT_TRUE(r1->activate().ok());
  EXPECT_TRUE(r1->move_linear(Pose::Identity(), 10).ok());
}

TEST(Lifecycle, EveryTransitionIsCheckedAgainstTheState) {
  auto r1 = robot();
  EXPECT_EQ(
      r1->read_pose().error().message,
      "robot-link `r1` in unconfigured state trying read_pose() requiring inactive or active");
  EXPECT_EQ(r1->activate().error().message,
            "robot-link `r1` in unconfigured state trying activate() requiring inactive");
  EXPECT_EQ(r1->deactivate().error().message,
            "robot-link `r1` in unconfigured state trying deactivate() requiring active");
  ASSERT_TRUE(r1->configure(robot_params()).ok());
  ASSERT_TRUE(r1->activate().ok());
  EXPECT_EQ(r1->cleanup().error().message,
            "robot-link `r1` in active state trying cleanup() requiring inactive");
  ASSERT_TRUE(r1->deactivate().ok());
  ASSERT_TRUE(r1->cleanup().ok());
  EXPECT_EQ(r1->state(), State::unconfigured);
  ASSERT_TRUE(r1->shutdown().ok());
  EXPECT_EQ(r1->state(), State::finalized);
  EXPECT_EQ(r1->configure(robot_params()).error().message,
            "robot-link `r1` in finalized state trying configure() requiring unconfigured");
  EXPECT_TRUE(r1->shutdown().ok());  // idempotent
}

TEST(Lifecycle, AFailedConfigureLeavesTheInstanceUnconfigured) {
  auto r1 = robot();
  const Status s = r1->configure(robot_params("fail-configure"));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::unavailable);
  EXPECT_EQ(s.error().source, "r1");
  EXPECT_EQ(r1->state(), State::unconfigured);
  EXPECT_TRUE(r1->configure(robot_params()).ok());  // and can be configured again
}

TEST(Lifecycle, AThrowingCallBecomesAnErrorNamingTheIdAndTheExceptionAndRecovers) {
  auto r1 = robot("cell-robot");
  const Status s = r1->configure(robot_params("throw-configure"));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::plugin_failure);
  EXPECT_EQ(s.error().source, "cell-robot");
  EXPECT_EQ(
      s.error().message,
      "plugin `fixture-robot` threw std::runtime_error(\"configure exploded\") in configure(); "
      "the instance is now in the error state (recover() or shutdown())");
  EXPECT_EQ(r1->state(), State::error);
  EXPECT_EQ(r1->read_pose().error().code, ErrorCode::invalid_state);
  ASSERT_TRUE(r1->recover().ok());
  EXPECT_EQ(r1->state(), State::unconfigured);
  EXPECT_TRUE(r1->configure(robot_params()).ok());
}

TEST(Lifecycle, ANonStandardExceptionIsCaughtToo) {
  auto r1 = robot();
  ASSERT_TRUE(r1->configure(robot_params("throw-move")).ok());
  ASSERT_TRUE(r1->activate().ok());
  const Status s = r1->move_linear(Pose::Identity(), 5);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "plugin `fixture-robot` threw int in move_linear(); the instance is now in the error "
            "state (recover() or shutdown())");
  EXPECT_EQ(r1->state(), State::error);
}

TEST(Instantiate, CreateThatThrowsIsRefusedWithItsOwnMessage) {
  auto r = instantiate<DetectorInstance>(open("broken-create-throws"), "d1");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::plugin_failure);
  EXPECT_EQ(r.error().source, "d1");
  EXPECT_EQ(r.error().message, "plugin `broken-create-throws` (" +
                                   fixture("broken-create-throws").string() +
                                   ") failed to create an instance: threw create() blew up");
}

TEST(Instantiate, CreateThatReturnsNullIsRefusedWithItsOwnMessage) {
  auto r = instantiate<DetectorInstance>(open("broken-create-null"), "d1");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(
      r.error().message.find("failed to create an instance: it returned null without a reason"),
      std::string::npos);
}

TEST(Instantiate, AThrowingConstructorIsCaughtInsideThePlugin) {
  auto r = instantiate<DetectorInstance>(open("broken-constructor-throws"), "d1");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("failed to create an instance: no licence dongle found"),
            std::string::npos);
}

TEST(Instantiate, TheKindMustMatchTheSlot) {
  auto r = instantiate<SensorInstance>(open("fixture-robot"), "s1");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            "plugin `fixture-robot` is a robot-link, but a sensor is needed here");
}

TEST(Instantiate, AnInstanceKeepsItsLibraryLoadedUntilItIsDestroyed) {
  const auto file = fixture("fixture-detector");
  auto lib = PluginLibrary::open(file);
  ASSERT_TRUE(lib.ok());
  std::weak_ptr<PluginLibrary> weak = *lib;
  auto d = instantiate<DetectorInstance>(std::move(lib).value(), "d1");
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(weak.expired());  // only the instance holds it now
  ParamSet p;
  p.set("threshold_dn", 10.0);
  ASSERT_TRUE((*d)->configure(p).ok());
  ASSERT_TRUE((*d)->activate().ok());
  Scan scan;
  scan.profiles.push_back(Profile{.points = {{1, 50, 200, 3}, {2, 40, 5, 3}, {3, 45, 100, 3}}});
  auto found = (*d)->detect(scan);
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->features.size(), 1u);
  EXPECT_EQ(found->features[0].point.x(), 3);  // v = 40 is below the threshold
  d->reset();  // shutdown, destroy (plugin code), then the library goes
  EXPECT_TRUE(weak.expired());
  EXPECT_EQ(dlopen(file.c_str(), RTLD_NOW | RTLD_NOLOAD), nullptr);
}

TEST(Instances, SensorAndOptimiserCallsGoThroughTheGuards) {
  auto s = sensor(8, 300.0, 0.0);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->next_profile(std::chrono::milliseconds(1)).error().code, ErrorCode::invalid_state);
  ASSERT_TRUE(s->activate().ok());
  auto profile = s->next_profile(std::chrono::milliseconds(1));
  ASSERT_TRUE(profile.ok());
  EXPECT_EQ(profile->points.size(), 8u);
  EXPECT_EQ(profile->points[3].v, 300.0);

  auto o = instantiate<OptimiserInstance>(open("fixture-optimiser"), "o1");
  ASSERT_TRUE(o.ok());
  ParamSet op;
  op.set("max_iterations", std::int64_t{200});
  op.set("step", 0.25);
  ASSERT_TRUE((*o)->configure(op).ok());
  ASSERT_TRUE((*o)->activate().ok());
  fixture::MeanProblem problem;
  problem.targets = {1.0, 2.0, 6.0};
  auto summary = (*o)->optimise(problem);
  ASSERT_TRUE(summary.ok());
  EXPECT_TRUE(summary->usable());
  EXPECT_NEAR(problem.x, 3.0, 1e-9);
  EXPECT_NEAR(summary->final_cost, 14.0, 1e-9);  // 4 + 1 + 9
  EXPECT_NE(summary->brief_report().find("converged after"), std::string::npos);

  struct OtherProblem final : Problem {
    std::string_view type() const override { return "something.else.v1"; }
  } other;
  auto refused = (*o)->optimise(other);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "optimiser `o1` (plugin `fixture-optimiser`) does not solve problems of type "
            "`something.else.v1`");
}

TEST(Instances, CallsIntoOneInstanceNeverOverlap) {
  auto s = sensor(4, 10.0, 0.2);
  ASSERT_NE(s, nullptr);
  ASSERT_TRUE(s->activate().ok());
  // One thread toggles the lifecycle while this one acquires: the plugin must never see both.
  std::thread toggler([&] {
    for (int i = 0; i < 150; ++i) {
      (void)s->deactivate();
      (void)s->activate();
    }
  });
  int profiles = 0;
  std::vector<std::string> unexpected;  // asserted after the join: the thread must not outlive us
  for (int i = 0; i < 300; ++i) {
    auto profile = s->next_profile(std::chrono::milliseconds(1));
    if (profile)
      ++profiles;
    else if (profile.error().code != ErrorCode::invalid_state)  // deactivated just then: fine
      unexpected.push_back(profile.error().what());
  }
  toggler.join();
  EXPECT_TRUE(unexpected.empty()) << unexpected.size() << " bad answers, e.g. " << unexpected[0];
  if (s->state() != State::active) {
    ASSERT_TRUE(s->activate().ok());
  }
  auto last = s->next_profile(std::chrono::milliseconds(1));
  EXPECT_TRUE(last.ok()) << last.error().what();
  EXPECT_GT(profiles, 0);
}

TEST(Logging, EveryPluginLineCarriesItsManifestId) {
  configure_logging(LogLevel::info);
  auto logger = spdlog::get("seamtrack");
  ASSERT_NE(logger, nullptr);
  std::ostringstream captured;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(captured);
  sink->set_pattern("%v");
  logger->sinks().push_back(sink);
  auto r1 = robot("left-arm");
  ASSERT_TRUE(r1->configure(robot_params()).ok());
  logger->sinks().pop_back();
  EXPECT_EQ(captured.str(), "[left-arm] configured in mode normal\n");
}

}  // namespace
}  // namespace seamtrack::host
