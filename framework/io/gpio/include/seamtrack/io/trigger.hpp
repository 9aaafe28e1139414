// The trigger line: an output the host pulses to fire an exposure, and an input whose edges come
// back as events stamped on CLOCK_MONOTONIC (the clock robot poses are sampled on). Backends: the
// libgpiod 1.6 character device (gpiod_trigger.hpp) and a simulated line on an injected Clock
// (simulated_trigger.hpp). No edge is lost silently: a gap is reported with the next edge and
// counted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack::io {

enum class EdgeType { rising, falling };

std::string_view to_string(EdgeType type) noexcept;

struct Edge {
  EdgeType type = EdgeType::rising;
  Timestamp time;  // CLOCK_MONOTONIC (the simulated line: its clock)
  // Counts every edge the line saw, lost ones included: a delivered edge's sequence minus the
  // previous one's is 1 + `lost_before`.
  std::uint64_t sequence = 0;
  // Edges lost between the previous delivered edge and this one: a full event queue, or (libgpiod
  // 1.6, which has no kernel sequence numbers) inferred from two edges of the same direction.
  std::uint64_t lost_before = 0;
};

struct TriggerCounters {
  std::uint64_t pulses = 0;  // pulse() calls that drove the output
  std::uint64_t edges = 0;   // edges delivered by wait_edge()
  std::uint64_t rising = 0;
  std::uint64_t falling = 0;
  std::uint64_t lost = 0;      // edges known to be lost (overflow, or inferred); never silent
  std::uint64_t timeouts = 0;  // wait_edge() calls that reached their deadline without an edge
};

// One output and one input (either may be absent on a backend that is configured without it).
// One thread pulses and waits at a time; fd() may be polled from an event loop, counters() read
// from any thread.
class TriggerLine {
 public:
  virtual ~TriggerLine() = default;
  TriggerLine() = default;
  TriggerLine(const TriggerLine&) = delete;
  TriggerLine& operator=(const TriggerLine&) = delete;

  // Drives the output high for `width`, then low. Returns the time of the rising edge as the host
  // saw it (read right after the output was set), on the line's clock.
  virtual Result<Timestamp> pulse(Duration width) = 0;
  // The next input edge, nullopt when `deadline` (on the line's clock) passes first, or an error
  // when the line is broken or has no input.
  virtual Result<std::optional<Edge>> wait_edge(Timestamp deadline) = 0;
  // Polls readable while an input edge is waiting; -1 without an input.
  [[nodiscard]] virtual int fd() const = 0;
  // "gpiochip0 out 17 in 27", "simulated trigger line": for messages.
  [[nodiscard]] virtual std::string describe() const = 0;
  [[nodiscard]] virtual TriggerCounters counters() const = 0;
};

}  // namespace seamtrack::io
