#include "trigger_contract.hpp"

#include <poll.h>

#include <chrono>

namespace seamtrack::io::contract {
namespace {

using namespace std::chrono_literals;

constexpr Duration kWidth = 2ms;
// A real line's edges come through an interrupt and a wire: allow this much before and after.
constexpr Duration kSlack = 5ms;

bool readable(int fd) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, 0) == 1 && (p.revents & POLLIN) != 0;
}

}  // namespace

void TriggerLineContract::SetUp() {
  auto made = GetParam().make();
  ASSERT_TRUE(made.ok()) << made.error().what();
  line = std::move(made).value();
}

TEST_P(TriggerLineContract, APulseComesBackAsARisingThenAFallingEdge) {
  const Timestamp before = clock().now();
  auto rising_time = line->pulse(kWidth);
  ASSERT_TRUE(rising_time.ok()) << rising_time.error().what();
  EXPECT_GE(*rising_time, before);

  auto rising = line->wait_edge(clock().now() + 1s);
  ASSERT_TRUE(rising.ok()) << rising.error().what();
  ASSERT_TRUE(rising->has_value()) << "no rising edge on " << line->describe();
  EXPECT_EQ((*rising)->type, EdgeType::rising);
  EXPECT_GE((*rising)->time, before - kSlack);
  EXPECT_LE((*rising)->time, *rising_time + kSlack);

  auto falling = line->wait_edge(clock().now() + 1s);
  ASSERT_TRUE(falling.ok()) << falling.error().what();
  ASSERT_TRUE(falling->has_value()) << "no falling edge on " << line->describe();
  EXPECT_EQ((*falling)->type, EdgeType::falling);
  EXPECT_GE((*falling)->time - (*rising)->time, kWidth - kSlack);
  EXPECT_EQ((*falling)->sequence, (*rising)->sequence + 1);
}

TEST_P(TriggerLineContract, SequenceNumbersCountEveryEdgeWithoutGaps) {
  constexpr int kPulses = 5;
  for (int i = 0; i < kPulses; ++i) ASSERT_TRUE(line->pulse(kWidth).ok());
  std::uint64_t previous = 0;
  for (int i = 0; i < 2 * kPulses; ++i) {
    auto edge = line->wait_edge(clock().now() + 1s);
    ASSERT_TRUE(edge.ok() && edge->has_value()) << "edge " << i << " missing";
    EXPECT_EQ((*edge)->type, i % 2 == 0 ? EdgeType::rising : EdgeType::falling) << "edge " << i;
    EXPECT_EQ((*edge)->lost_before, 0u);
    if (i > 0) {
      EXPECT_EQ((*edge)->sequence, previous + 1);
    }
    previous = (*edge)->sequence;
  }
  const TriggerCounters c = line->counters();
  EXPECT_EQ(c.pulses, static_cast<std::uint64_t>(kPulses));
  EXPECT_EQ(c.edges, 2u * kPulses);
  EXPECT_EQ(c.rising, static_cast<std::uint64_t>(kPulses));
  EXPECT_EQ(c.falling, static_cast<std::uint64_t>(kPulses));
  EXPECT_EQ(c.lost, 0u);
  EXPECT_EQ(c.timeouts, 0u);
}

TEST_P(TriggerLineContract, WaitingWithoutAnEdgeEndsAtTheDeadline) {
  const Timestamp deadline = clock().now() + 20ms;
  auto edge = line->wait_edge(deadline);
  ASSERT_TRUE(edge.ok()) << edge.error().what();
  EXPECT_FALSE(edge->has_value());
  EXPECT_GE(clock().now(), deadline);
  EXPECT_EQ(line->counters().timeouts, 1u);
}

TEST_P(TriggerLineContract, ADeadlineInThePastReturnsAWaitingEdgeAtOnce) {
  ASSERT_TRUE(line->pulse(kWidth).ok());
  // The edges may take an interrupt's time to arrive on a real line.
  ASSERT_TRUE(line->wait_edge(clock().now() + 1s).ok());
  auto falling = line->wait_edge(clock().now() + 1s);
  ASSERT_TRUE(falling.ok() && falling->has_value());
  ASSERT_TRUE(line->pulse(kWidth).ok());
  clock().sleep_for(kSlack);
  auto edge = line->wait_edge(clock().now() - 1s);
  ASSERT_TRUE(edge.ok());
  ASSERT_TRUE(edge->has_value());
  EXPECT_EQ((*edge)->type, EdgeType::rising);
}

TEST_P(TriggerLineContract, TheFdPollsReadableWhileAnEdgeWaits) {
  ASSERT_GE(line->fd(), 0);
  EXPECT_FALSE(readable(line->fd()));
  ASSERT_TRUE(line->pulse(kWidth).ok());
  pollfd p{line->fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 1000), 1) << "the fd of " << line->describe() << " never became readable";
  for (int i = 0; i < 2; ++i) {
    auto edge = line->wait_edge(clock().now() + 1s);
    ASSERT_TRUE(edge.ok() && edge->has_value());
  }
  EXPECT_FALSE(readable(line->fd()));
}

TEST_P(TriggerLineContract, ANonPositiveWidthIsRefused) {
  auto r = line->pulse(Duration(0));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(r.error().message.find("width"), std::string::npos) << r.error().message;
  EXPECT_EQ(line->counters().pulses, 0u);
}

TEST_P(TriggerLineContract, DescribeNamesTheLine) {
  EXPECT_FALSE(line->describe().empty());
}

}  // namespace seamtrack::io::contract
