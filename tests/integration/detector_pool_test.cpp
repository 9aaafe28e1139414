// Detecting many scans at once on copies of one detector (host/detector_pool.hpp).
#include <algorithm>
#include <thread>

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
  const std::vector<Scan> scans = numbered_scans(20);
  std::vector<const Scan*> first_half, reversed, mixed;
  for (std::size_t k = 0; k < 10; ++k) first_half.push_back(&scans[k]);
  (void)pool->detect_all(first_half);
  const std::vector<int> first = pool->last_assignment();
  ASSERT_EQ(first.size(), 10u);
  for (int w : first) EXPECT_TRUE(w == 0 || w == 1) << w;

  // The same scans in the opposite order, then with ten new ones between them: each known scan
  // goes to its worker again, and every result is still its own scan's.
  reversed.assign(first_half.rbegin(), first_half.rend());
  const auto again = pool->detect_all(reversed);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(pool->last_assignment()[k], first[9 - k]) << "scan " << 9 - k;
    ASSERT_TRUE(again[k].ok());
    EXPECT_EQ(again[k]->features[0].point.y(), double(9 - k));
  }
  for (std::size_t k = 0; k < 10; ++k) mixed.push_back(&scans[10 + k]), mixed.push_back(&scans[k]);
  const auto both = pool->detect_all(mixed);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(pool->last_assignment()[2 * k + 1], first[k]) << "scan " << k;
    EXPECT_EQ(both[2 * k]->features[0].point.y(), double(10 + k));
    EXPECT_EQ(both[2 * k + 1]->features[0].point.y(), double(k));
  }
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
