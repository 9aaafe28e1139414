// Sequence numbers and lost-edge inference for a backend whose events carry neither (libgpiod 1.6,
// GPIO uAPI v1): both edges alternate on a line, so two in a row of one direction mean that at
// least one edge between them was lost. Two lost edges in a row (a whole pulse) cannot be seen.
#pragma once

#include <cstdint>
#include <optional>

#include "seamtrack/io/trigger.hpp"

namespace seamtrack::io::detail {

class EdgeSequencer {
 public:
  // `level_edge`: the edge that brought the line to its current level (falling for a line that is
  // low), so that a first edge of the same direction is known to follow a lost one.
  explicit EdgeSequencer(std::optional<EdgeType> level_edge = std::nullopt) : last_(level_edge) {}
  Edge next(EdgeType type, Timestamp time) {
    Edge edge;
    edge.type = type;
    edge.time = time;
    edge.lost_before = last_ && *last_ == type ? 1 : 0;
    sequence_ += 1 + edge.lost_before;
    edge.sequence = sequence_;
    last_ = type;
    return edge;
  }

 private:
  std::optional<EdgeType> last_;
  std::uint64_t sequence_ = 0;
};

// A CLOCK_REALTIME kernel stamp moved to CLOCK_MONOTONIC by the offset between the clocks now.
Timestamp realtime_to_monotonic(std::int64_t realtime_ns);

}  // namespace seamtrack::io::detail
