// The time a cell runs on. A real cell runs on CLOCK_MONOTONIC; the virtual cell runs on simulated
// time that advances as frames are rendered and as the host waits, so that a scan takes as long as
// its computation and two runs with one seed see the same times.
#pragma once

#include "seamtrack/time.hpp"

namespace seamtrack {

class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual Timestamp now() const = 0;
  // Waits (a real clock sleeps, a simulated one advances).
  virtual void sleep_for(Duration duration) = 0;
};

// CLOCK_MONOTONIC.
Clock& system_clock();

}  // namespace seamtrack
