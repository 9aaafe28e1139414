// The trigger line on a GPIO character device through libgpiod 1.6 (C++ bindings, GPIO uAPI v1):
// the output line requested as an output driven low, the input line requested for both edges.
// Edge timestamps are the kernel's: CLOCK_MONOTONIC since Linux 5.7, CLOCK_REALTIME before (they
// are converted). The v1 uAPI has no sequence numbers and drops events silently when its 16-event
// queue is full, so a lost edge is inferred from two edges of the same direction in a row.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "seamtrack/io/trigger.hpp"

namespace seamtrack::io {

struct GpiodTriggerOptions {
  // A path (/dev/gpiochip0), a name (gpiochip0), a number (0) or a label (pinctrl-bcm2711).
  std::string chip = "gpiochip0";
  std::optional<unsigned> output_offset;       // the line pulse() drives; absent: no output
  std::optional<unsigned> input_offset;        // the line wait_edge() listens on; absent: no input
  bool active_low = false;                     // both lines: logical high is the low level
  std::string consumer = "seamtrack-trigger";  // shown by gpioinfo

  // Names the field, its value and the rule it breaks.
  [[nodiscard]] Status validate() const;
};

// Which clock the kernel stamps v1 line events on, from the kernel release ("6.1.0-18-amd64").
enum class EventClock { monotonic, realtime };
EventClock kernel_event_clock(std::string_view kernel_release);

class GpiodTriggerLine final : public TriggerLine {
 public:
  // Opens the chip and requests the lines. Errors name the chip and offset: a kernel without GPIO
  // ("no /dev/gpiochip0: this kernel has no GPIO (CONFIG_GPIOLIB)"), an unknown chip (with the
  // chips that exist), an offset past the chip's lines, a line another consumer holds.
  static Result<std::unique_ptr<GpiodTriggerLine>> open(const GpiodTriggerOptions& options);
  ~GpiodTriggerLine() override;

  // Sleeps on CLOCK_MONOTONIC for the width (the system clock: a real line runs in real time).
  Result<Timestamp> pulse(Duration width) override;
  // `deadline` on CLOCK_MONOTONIC.
  Result<std::optional<Edge>> wait_edge(Timestamp deadline) override;
  [[nodiscard]] int fd() const override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] TriggerCounters counters() const override;

  struct State;  // libgpiod objects, kept out of this header

 private:
  explicit GpiodTriggerLine(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace seamtrack::io
