// The libgpiod backend's parts that need no chip: option checks, the kernel's event clock,
// lost-edge inference, and the message on a machine without GPIO. The backend against a real chip
// is in gpio_hardware_tests.
#include "seamtrack/io/gpiod_trigger.hpp"

#include <chrono>
#include <filesystem>

#include <gtest/gtest.h>

#include "edge_sequencer.hpp"

namespace seamtrack::io {
namespace {

bool machine_has_gpio() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec))
    if (entry.path().filename().string().starts_with("gpiochip")) return true;
  return std::filesystem::exists("/sys/bus/gpio", ec);
}

TEST(GpiodTriggerOptions, DefaultsNeedALine) {
  GpiodTriggerOptions o;
  EXPECT_FALSE(o.validate().ok());
  o.output_offset = 17;
  EXPECT_TRUE(o.validate().ok());
}

TEST(GpiodTriggerOptions, OneOffsetCannotBeBothOutputAndInput) {
  GpiodTriggerOptions o;
  o.output_offset = 4;
  o.input_offset = 4;
  const Status s = o.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("output_offset = input_offset = 4"), std::string::npos)
      << s.error().message;
}

TEST(GpiodTriggerOptions, AnEmptyChipIsRefused) {
  GpiodTriggerOptions o;
  o.chip = "";
  o.input_offset = 1;
  EXPECT_FALSE(o.validate().ok());
}

TEST(KernelEventClock, IsMonotonicFromLinux5Point7) {
  EXPECT_EQ(kernel_event_clock("6.1.0-18-amd64"), EventClock::monotonic);
  EXPECT_EQ(kernel_event_clock("5.7.0"), EventClock::monotonic);
  EXPECT_EQ(kernel_event_clock("5.10.110-rt63"), EventClock::monotonic);
  EXPECT_EQ(kernel_event_clock("5.6.19"), EventClock::realtime);
  EXPECT_EQ(kernel_event_clock("4.19.0-25-amd64"), EventClock::realtime);
}

TEST(RealtimeToMonotonic, MovesARealtimeStampOntoTheMonotonicClock) {
  using namespace std::chrono;
  const auto real_now = duration_cast<nanoseconds>(system_clock::now().time_since_epoch()).count();
  const Timestamp converted = detail::realtime_to_monotonic(real_now);
  EXPECT_LT(std::abs((converted - Timestamp::now()).count()), 50'000'000);
}

TEST(EdgeSequencer, AlternatingEdgesHaveConsecutiveSequenceNumbers) {
  detail::EdgeSequencer s(EdgeType::falling);
  const Edge a = s.next(EdgeType::rising, Timestamp::from_ns(1));
  const Edge b = s.next(EdgeType::falling, Timestamp::from_ns(2));
  EXPECT_EQ(a.sequence, 1u);
  EXPECT_EQ(b.sequence, 2u);
  EXPECT_EQ(a.lost_before + b.lost_before, 0u);
}

TEST(EdgeSequencer, TwoEdgesOfOneDirectionMeanOneWasLost) {
  detail::EdgeSequencer s(EdgeType::falling);
  (void)s.next(EdgeType::rising, Timestamp::from_ns(1));
  const Edge again = s.next(EdgeType::rising, Timestamp::from_ns(3));
  EXPECT_EQ(again.lost_before, 1u);
  EXPECT_EQ(again.sequence, 3u);
}

TEST(EdgeSequencer, AFirstFallingEdgeOnALowLineFollowsALostRisingOne) {
  detail::EdgeSequencer s(EdgeType::falling);
  EXPECT_EQ(s.next(EdgeType::falling, Timestamp::from_ns(1)).lost_before, 1u);
}

TEST(GpiodTriggerLine, AMachineWithoutGpioGetsAMessageThatSaysSo) {
  if (machine_has_gpio()) GTEST_SKIP() << "this machine has GPIO; gpio_hardware_tests covers it";
  GpiodTriggerOptions o;
  o.chip = "gpiochip0";
  o.output_offset = 0;
  auto line = GpiodTriggerLine::open(o);
  ASSERT_FALSE(line.ok());
  EXPECT_EQ(line.error().code, ErrorCode::unavailable);
  EXPECT_NE(
      line.error().message.find("no /dev/gpiochip0: this kernel has no GPIO (CONFIG_GPIOLIB)"),
      std::string::npos)
      << line.error().what();
}

TEST(GpiodTriggerLine, InvalidOptionsAreRefusedBeforeTheChipIsOpened) {
  GpiodTriggerOptions o;
  auto line = GpiodTriggerLine::open(o);
  ASSERT_FALSE(line.ok());
  EXPECT_EQ(line.error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace seamtrack::io
