#include "seamtrack/io/simulated_trigger.hpp"

#include <poll.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "trigger_contract.hpp"

namespace seamtrack::io {
namespace {

using namespace std::chrono_literals;

// Simulated time that moves only when someone sleeps, like the virtual cell's clock.
class ManualClock final : public Clock {
 public:
  [[nodiscard]] Timestamp now() const override { return Timestamp::from_ns(ns_.load()); }
  void sleep_for(Duration d) override { ns_ += std::max<std::int64_t>(0, d.count()); }

 private:
  std::atomic<std::int64_t> ns_{1'000'000'000};
};

ManualClock& manual_clock() {
  static ManualClock clock;
  return clock;
}

std::unique_ptr<SimulatedTriggerLine> make_line(Clock& clock,
                                                SimulatedTriggerOptions options = {}) {
  auto line = SimulatedTriggerLine::create(clock, std::move(options));
  EXPECT_TRUE(line.ok());
  return std::move(line).value();
}

}  // namespace

namespace contract {
INSTANTIATE_TEST_SUITE_P(
    Simulated, TriggerLineContract,
    ::testing::Values(
        TriggerBackend{
            "SystemClock", []() -> Clock& { return system_clock(); },
            [] { return Result<std::unique_ptr<TriggerLine>>(make_line(system_clock())); }},
        TriggerBackend{
            "SimulatedClock", []() -> Clock& { return manual_clock(); },
            [] { return Result<std::unique_ptr<TriggerLine>>(make_line(manual_clock())); }}),
    backend_name);
}  // namespace contract

namespace {

TEST(SimulatedTriggerLine, EdgesAreStampedOnTheInjectedClockAndThePulseAdvancesIt) {
  ManualClock clock;
  auto line = make_line(clock);
  const Timestamp start = clock.now();
  auto rising = line->pulse(250us);
  ASSERT_TRUE(rising.ok());
  EXPECT_EQ(*rising, start);
  EXPECT_EQ(clock.now(), start + 250us);
  auto a = line->wait_edge(clock.now());
  auto b = line->wait_edge(clock.now());
  ASSERT_TRUE(a.ok() && a->has_value() && b.ok() && b->has_value());
  EXPECT_EQ((*a)->time, start);
  EXPECT_EQ((*b)->time, start + 250us);
}

TEST(SimulatedTriggerLine, ATimeoutOnSimulatedTimeAdvancesTheClockToTheDeadline) {
  ManualClock clock;
  auto line = make_line(clock);
  const Timestamp deadline = clock.now() + 5ms;
  const auto real_start = std::chrono::steady_clock::now();
  auto edge = line->wait_edge(deadline);
  ASSERT_TRUE(edge.ok());
  EXPECT_FALSE(edge->has_value());
  EXPECT_EQ(clock.now(), deadline);
  EXPECT_LT(std::chrono::steady_clock::now() - real_start, 1s);
}

TEST(SimulatedTriggerLine, ListenersSeeEachEdgeOnThePulsingThreadBeforePulseReturns) {
  auto line = make_line(system_clock());
  std::vector<Edge> seen;
  const auto caller = std::this_thread::get_id();
  bool same_thread = true;
  line->add_listener([&](const Edge& e) {
    seen.push_back(e);
    same_thread = same_thread && std::this_thread::get_id() == caller;
  });
  auto rising = line->pulse(100us);
  ASSERT_TRUE(rising.ok());
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_TRUE(same_thread);
  EXPECT_EQ(seen[0].type, EdgeType::rising);
  EXPECT_EQ(seen[0].time, *rising);
  EXPECT_EQ(seen[1].type, EdgeType::falling);
  EXPECT_EQ(seen[1].sequence, seen[0].sequence + 1);
}

TEST(SimulatedTriggerLine, ARemovedListenerSeesNoMoreEdges) {
  auto line = make_line(system_clock());
  int a = 0;
  int b = 0;
  const auto id_a = line->add_listener([&](const Edge&) { ++a; });
  line->add_listener([&](const Edge&) { ++b; });
  ASSERT_TRUE(line->pulse(10us).ok());
  line->remove_listener(id_a);
  ASSERT_TRUE(line->pulse(10us).ok());
  EXPECT_EQ(a, 2);
  EXPECT_EQ(b, 4);
}

TEST(SimulatedTriggerLine, AMissedEdgeIsReportedWithTheNextOneAndCounted) {
  ManualClock clock;
  auto line = make_line(clock);
  int listener_edges = 0;
  line->add_listener([&](const Edge&) { ++listener_edges; });
  line->miss_next_edges(1);  // the first rising edge
  ASSERT_TRUE(line->pulse(1ms).ok());
  ASSERT_TRUE(line->pulse(1ms).ok());
  EXPECT_EQ(listener_edges, 4) << "the camera side still sees the missed edge";

  auto falling = line->wait_edge(clock.now());
  ASSERT_TRUE(falling.ok() && falling->has_value());
  EXPECT_EQ((*falling)->type, EdgeType::falling);
  EXPECT_EQ((*falling)->sequence, 2u);
  EXPECT_EQ((*falling)->lost_before, 1u);
  auto rising = line->wait_edge(clock.now());
  ASSERT_TRUE(rising.ok() && rising->has_value());
  EXPECT_EQ((*rising)->sequence, 3u);
  EXPECT_EQ((*rising)->lost_before, 0u);
  EXPECT_EQ(line->counters().lost, 1u);
  EXPECT_EQ(line->counters().edges, 2u);
}

TEST(SimulatedTriggerLine, AFullQueueLosesNewEdgesAndTheGapIsReported) {
  ManualClock clock;
  auto line = make_line(clock, {.queue_capacity = 4});
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(line->pulse(1ms).ok());  // 8 edges, 4 fit
  std::vector<Edge> got;
  while (true) {
    auto e = line->wait_edge(clock.now());
    ASSERT_TRUE(e.ok());
    if (!e->has_value()) break;
    got.push_back(**e);
  }
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got.back().sequence, 4u);
  ASSERT_TRUE(line->pulse(1ms).ok());
  auto next = line->wait_edge(clock.now());
  ASSERT_TRUE(next.ok() && next->has_value());
  EXPECT_EQ((*next)->sequence, 9u);
  EXPECT_EQ((*next)->lost_before, 4u);
  EXPECT_EQ(line->counters().lost, 4u);
}

TEST(SimulatedTriggerLine, AWaitWakesUpForAnEdgeFromAnotherThread) {
  auto line = make_line(system_clock());
  std::thread pulser([&] {
    std::this_thread::sleep_for(20ms);
    (void)line->pulse(100us);
  });
  const auto start = std::chrono::steady_clock::now();
  auto edge = line->wait_edge(Timestamp::now() + 5s);
  const auto waited = std::chrono::steady_clock::now() - start;
  pulser.join();
  ASSERT_TRUE(edge.ok() && edge->has_value());
  EXPECT_LT(waited, 2s);
}

TEST(SimulatedTriggerLine, AnInjectedEdgeArrivesWithoutAPulse) {
  auto line = make_line(system_clock());
  line->inject_edge(EdgeType::rising);
  auto edge = line->wait_edge(Timestamp::now());
  ASSERT_TRUE(edge.ok() && edge->has_value());
  EXPECT_EQ((*edge)->type, EdgeType::rising);
  EXPECT_EQ(line->counters().pulses, 0u);
}

TEST(SimulatedTriggerLine, AZeroQueueCapacityIsRefusedByName) {
  auto line = SimulatedTriggerLine::create(system_clock(), {.queue_capacity = 0});
  ASSERT_FALSE(line.ok());
  EXPECT_NE(line.error().message.find("queue_capacity"), std::string::npos);
}

}  // namespace
}  // namespace seamtrack::io
