// Detecting many scans at once on copies of one detector (host/detector_pool.hpp).
#include <algorithm>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>

#include "fixture_paths.hpp"
#include "seamtrack/host/detector_pool.hpp"

namespace seamtrack::host {
namespace {

struct Detectors {
  ComponentEntry entry;
  std::unique_ptr<DetectorInstance> first;
};

// The fixture detector (the highest point of each profile) as the manifest would make it.
Detectors fixture_detectors() {
  Detectors d;
  d.entry.slot = "detectors[0]";
  d.entry.kind = Kind::detector;
  d.entry.id = "highest";
  auto library = PluginLibrary::open(testpaths::fixture("fixture-detector"));
  EXPECT_TRUE(library.ok()) << (library ? "" : library.error().what());
  d.entry.library = *library;
  d.entry.resolved.set("threshold_dn", 20.0);
  auto first = instantiate<DetectorInstance>(d.entry.library, d.entry.id);
  EXPECT_TRUE(first.ok());
  d.first = std::move(first).value();
  EXPECT_TRUE(d.first->configure(d.entry.resolved).ok());
  EXPECT_TRUE(d.first->activate().ok());
  return d;
}

// Scan k: one profile whose highest bright point is at v = k (a dimmer one above it).
std::vector<Scan> numbered_scans(int count) {
  std::vector<Scan> scans(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    Profile profile;
    profile.points = {{10, k - 0.5, 5, 2}, {11, double(k), 200, 2}, {12, k + 3.0, 200, 2}};
    scans[std::size_t(k)].profiles.push_back(profile);
  }
  return scans;
}

TEST(DetectorPool, GivesEachScanItsOwnResultInTheScansOrder) {
  Detectors d = fixture_detectors();
  auto pool = DetectorPool::create(*d.first, d.entry, 3);
  ASSERT_TRUE(pool.ok()) << pool.error().what();
  EXPECT_EQ(pool->workers(), 3);
  const std::vector<Scan> scans = numbered_scans(40);
  std::vector<const Scan*> inputs;
  for (const Scan& s : scans) inputs.push_back(&s);
  const auto results = pool->detect_all(inputs);
  ASSERT_EQ(results.size(), scans.size());
  for (std::size_t k = 0; k < results.size(); ++k) {
    ASSERT_TRUE(results[k].ok()) << results[k].error().what();
    ASSERT_EQ(results[k]->features.size(), 1u);
    EXPECT_EQ(results[k]->features[0].point.y(), double(k)) << "scan " << k;
  }
}

TEST(DetectorPool, AScanSeenBeforeGoesToTheWorkerThatDetectedIt) {
  Detectors d = fixture_detectors();
  auto pool = DetectorPool::create(*d.first, d.entry, 2);
  ASSERT_TRUE(pool.ok()) << pool.error().what();
  const std::vector<Scan> scans = numbered_scans(1000);  // fewer than the pool remembers
  std::vector<int> owners(scans.size(), -1);
  // Detects scans [0, end) and records each one's worker.
  auto detect_up_to = [&](std::size_t end) {
    std::vector<const Scan*> inputs;
    for (std::size_t k = 0; k < end; ++k) inputs.push_back(&scans[k]);
    const auto results = pool->detect_all(inputs);
    for (std::size_t k = 0; k < end; ++k) {
      EXPECT_TRUE(results[k].ok() && results[k]->features[0].point.y() == double(k)) << k;
      if (owners[k] >= 0) {
        EXPECT_EQ(pool->last_assignment()[k], owners[k]) << "scan " << k;
      }
      owners[k] = pool->last_assignment()[k];
    }
  };
  // The first call's scans may all go to the calling thread (the second worker starts late).
  // In each next call, the calling thread first works through the 800-odd scans it knows while
  // the second worker, once it runs, takes the one new scan: on a loaded machine it may take a
  // few calls before it does.
  detect_up_to(800);
  for (std::size_t end = 801; end <= 900; ++end) {
    detect_up_to(end);
    if (std::count(owners.begin(), owners.end(), 1) > 0 &&
        std::count(owners.begin(), owners.end(), 0) > 0)
      break;
  }
  ASSERT_GT(std::count(owners.begin(), owners.end(), 0), 0) << "the calling thread took no scan";
  if (std::count(owners.begin(), owners.end(), 1) == 0)
    GTEST_SKIP() << "the second worker never ran while the calling thread worked (a loaded "
                    "machine): the routing to it is not checked here";

  // Known scans in the opposite order, among new ones: each known one goes to its worker again.
  std::vector<const Scan*> mixed;
  std::vector<std::size_t> index;
  for (std::size_t k = 0; k < 100; ++k) {
    index.push_back(999 - k);  // new
    index.push_back(899 - k);  // known
  }
  for (std::size_t i : index) mixed.push_back(&scans[i]);
  const auto results = pool->detect_all(mixed);
  for (std::size_t n = 0; n < index.size(); ++n) {
    ASSERT_TRUE(results[n].ok());
    EXPECT_EQ(results[n]->features[0].point.y(), double(index[n]));
    if (owners[index[n]] >= 0) {
      EXPECT_EQ(pool->last_assignment()[n], owners[index[n]]);
    }
  }
  // One known scan alone (fewer scans than workers) still goes to its own worker.
  const auto second =
      static_cast<std::size_t>(std::find(owners.begin(), owners.end(), 1) - owners.begin());
  const auto alone = pool->detect_all({&scans[second]});
  ASSERT_EQ(pool->last_assignment().size(), 1u);
  EXPECT_EQ(pool->last_assignment()[0], 1);
  ASSERT_TRUE(alone[0].ok());
  EXPECT_EQ(alone[0]->features[0].point.y(), double(second));
}

TEST(DetectorPool, NoScansIsNoResultAndOneWorkerRunsOnTheCallingThread) {
  Detectors d = fixture_detectors();
  auto pool = DetectorPool::create(*d.first, d.entry, 1);
  ASSERT_TRUE(pool.ok());
  EXPECT_EQ(pool->workers(), 1);
  EXPECT_TRUE(pool->detect_all({}).empty());
  const std::vector<Scan> scans = numbered_scans(2);
  const auto results = pool->detect_all({&scans[1], &scans[0]});
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0]->features[0].point.y(), 1.0);
  EXPECT_EQ(results[1]->features[0].point.y(), 0.0);
}

TEST(DetectorPool, TheWorkersThreadsLiveFromCallToCall) {
  Detectors d = fixture_detectors();
  auto pool = DetectorPool::create(*d.first, d.entry, 3);
  ASSERT_TRUE(pool.ok());
  const std::vector<Scan> scans = numbered_scans(12);
  std::vector<const Scan*> inputs;
  for (const Scan& s : scans) inputs.push_back(&s);
  pool->detect_all(inputs);
  // Kernel thread ids: unlike std::thread::id, a new thread does not get the id of one that ended.
  const std::vector<long> first_call = pool->last_threads();
  const std::vector<int> first_assignment = pool->last_assignment();
  ASSERT_EQ(first_call.size(), 3u);
  EXPECT_EQ(first_call[0], static_cast<long>(gettid()));
  EXPECT_NE(first_call[1], first_call[0]);
  EXPECT_NE(first_call[1], first_call[2]);
  // A second call, and a third with fewer scans than workers: the same threads again, each scan
  // on the worker that detected it before, and every result right.
  const std::vector<std::vector<const Scan*>> calls = {inputs, {inputs[5]}};
  for (const std::vector<const Scan*>& call : calls) {
    const auto results = pool->detect_all(call);
    ASSERT_EQ(results.size(), call.size());
    for (std::size_t k = 0; k < results.size(); ++k)
      EXPECT_EQ(results[k]->features[0].point.y(), call[k]->profiles[0].points[1].v);
    for (std::size_t w = 0; w < 3; ++w) {
      if (pool->last_threads()[w] != 0) {
        EXPECT_EQ(pool->last_threads()[w], first_call[w]) << "worker " << w;
      }
    }
  }
  EXPECT_EQ(pool->last_assignment()[0], first_assignment[5]);
}

TEST(DetectorPool, ZeroWorkersMeansOnePerCore) {
  Detectors d = fixture_detectors();
  auto pool = DetectorPool::create(*d.first, d.entry, 0);
  ASSERT_TRUE(pool.ok());
  EXPECT_EQ(pool->workers(), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

TEST(DetectorPool, ACopyThatCannotBeConfiguredIsRefusedWithThePluginsMessage) {
  Detectors d = fixture_detectors();
  d.entry.resolved = ParamSet{};  // the required threshold is missing
  auto pool = DetectorPool::create(*d.first, d.entry, 2);
  ASSERT_FALSE(pool.ok());
  EXPECT_NE(pool.error().message.find("threshold_dn"), std::string::npos) << pool.error().what();
}

TEST(DetectorPool, AnUnresolvedEntryIsAnInternalError) {
  Detectors d = fixture_detectors();
  d.entry.library = nullptr;
  auto pool = DetectorPool::create(*d.first, d.entry, 2);
  ASSERT_FALSE(pool.ok());
  EXPECT_EQ(pool.error().code, ErrorCode::internal);
}

}  // namespace
}  // namespace seamtrack::host
