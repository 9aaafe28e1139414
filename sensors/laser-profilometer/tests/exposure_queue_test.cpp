// The exposure bookkeeping on made-up frames: the schedule, the limit in flight, and the pairing
// rule (a frame goes with the exposure of its index or with none).
#include "exposure_queue.hpp"

#include <chrono>
#include <vector>

#include <gtest/gtest.h>

namespace seamtrack::laser_profilometer {
namespace {

using namespace std::chrono_literals;

Timestamp at(Duration d) {
  return Timestamp::from_ns(1'000'000'000) + d;
}

ExposureQueue queue(std::size_t in_flight) {
  return ExposureQueue({.period = 10ms, .in_flight = in_flight, .frame_timeout = 50ms});
}

// Fires the next exposure at its due time (edge 1 ms after), as the plugin does.
std::uint64_t fire(ExposureQueue& q, Timestamp now) {
  const Timestamp due = q.due(now);
  return q.fired(due, due + 1ms, due);
}

TEST(ExposureQueue, ExposuresAreDueOnePeriodApartAndALateOneIsNotCaughtUp) {
  ExposureQueue q = queue(4);
  q.restart(at(0ms), 0);
  EXPECT_EQ(q.due(at(0ms)), at(0ms));
  fire(q, at(0ms));
  EXPECT_EQ(q.due(at(3ms)), at(10ms));
  fire(q, at(10ms));
  // Fired 25 ms late: due now, and the next one a period after that, not right away.
  EXPECT_EQ(q.due(at(45ms)), at(45ms));
  fire(q, at(45ms));
  EXPECT_EQ(q.due(at(46ms)), at(55ms));
}

TEST(ExposureQueue, ARestartSetsTheNextIndexAndWhenItIsDue) {
  ExposureQueue q = queue(2);
  q.restart(at(0ms), 0);
  fire(q, at(0ms));
  q.restart(at(30ms), 7);
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.due(at(12ms)), at(30ms));
  EXPECT_EQ(fire(q, at(30ms)), 7u);
  EXPECT_EQ(fire(q, at(40ms)), 8u);
}

TEST(ExposureQueue, NoMoreThanTheLimitAwaitTheirFrames) {
  ExposureQueue lockstep = queue(1);
  lockstep.restart(at(0ms), 0);
  EXPECT_TRUE(lockstep.may_fire());
  fire(lockstep, at(0ms));
  EXPECT_FALSE(lockstep.may_fire());

  ExposureQueue q = queue(3);
  q.restart(at(0ms), 0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(q.may_fire()) << k;
    fire(q, at(k * 10ms));
  }
  EXPECT_FALSE(q.may_fire());
  EXPECT_EQ(q.size(), 3u);
  const auto m = q.match(0);
  ASSERT_TRUE(m.exposure.has_value());
  EXPECT_TRUE(q.may_fire());
}

TEST(ExposureQueue, AFrameGoesWithTheExposureOfItsIndexAndItsEdge) {
  ExposureQueue q = queue(4);
  q.restart(at(0ms), 0);
  for (int k = 0; k < 3; ++k) fire(q, at(k * 10ms));
  for (std::uint64_t k = 0; k < 3; ++k) {
    const auto m = q.match(k);
    ASSERT_TRUE(m.exposure.has_value());
    EXPECT_EQ(m.exposure->index, k);
    EXPECT_EQ(m.exposure->edge, at(static_cast<std::int64_t>(k) * 10ms + 1ms));
    EXPECT_EQ(m.lost, 0u);
  }
  EXPECT_TRUE(q.empty());
}

// Frame 1 never comes: frame 2 tells, and gets exposure 2's edge, not exposure 1's.
TEST(ExposureQueue, AMissingFrameLosesItsExposureAndItsEdgeGoesWithIt) {
  ExposureQueue q = queue(4);
  q.restart(at(0ms), 0);
  for (int k = 0; k < 4; ++k) fire(q, at(k * 10ms));
  ASSERT_TRUE(q.match(0).exposure.has_value());
  const auto m = q.match(2);
  EXPECT_EQ(m.lost, 1u);
  ASSERT_TRUE(m.exposure.has_value());
  EXPECT_EQ(m.exposure->index, 2u);
  EXPECT_EQ(m.exposure->edge, at(21ms));
  // Frame 1 turns up after all: nobody waits for it.
  const auto late = q.match(1);
  EXPECT_FALSE(late.exposure.has_value());
  EXPECT_EQ(late.lost, 0u);
  EXPECT_EQ(q.size(), 1u);  // exposure 3 still waits
}

TEST(ExposureQueue, AFrameOverdueAfterTheTimeoutIsLost) {
  ExposureQueue q = queue(1);
  q.restart(at(0ms), 0);
  fire(q, at(0ms));  // fired at 0 ms: its frame is due by 50 ms
  EXPECT_EQ(q.expiry(), at(50ms));
  EXPECT_FALSE(q.expire(at(49ms)).has_value());
  const auto lost = q.expire(at(50ms));
  ASSERT_TRUE(lost.has_value());
  EXPECT_EQ(lost->index, 0u);
  EXPECT_TRUE(q.empty());
  EXPECT_FALSE(q.expire(at(90ms)).has_value());  // nothing left to lose
  // Its frame, if it comes now, is paired with nobody; the next exposure's is.
  fire(q, at(60ms));
  EXPECT_FALSE(q.match(0).exposure.has_value());
  const auto next = q.match(1);
  ASSERT_TRUE(next.exposure.has_value());
  EXPECT_EQ(next.exposure->edge, at(61ms));
}

TEST(ExposureQueue, AFrameBeyondEveryExposureLosesThemAllAndIsNotPaired) {
  ExposureQueue q = queue(4);
  q.restart(at(0ms), 0);
  fire(q, at(0ms));
  fire(q, at(10ms));
  const auto m = q.match(5);  // noise on the trigger line exposed frames nobody fired
  EXPECT_EQ(m.lost, 2u);
  EXPECT_FALSE(m.exposure.has_value());
  EXPECT_TRUE(q.empty());
}

}  // namespace
}  // namespace seamtrack::laser_profilometer
