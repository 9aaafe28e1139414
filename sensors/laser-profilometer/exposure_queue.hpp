// The exposures a profilometer has fired and whose frames are still due, matched to frames by
// index. Pure bookkeeping, no I/O and no clock of its own (the plugin passes the times in), so
// every rule is tested with made-up frames:
// - an exposure is due one period after the last one was due, or now if that has passed (a late
//   exposure is never followed by a burst that catches up);
// - at most `in_flight` exposures await their frames: with one, each exposure waits for its frame
//   (lockstep, for a clock that stands still while the host waits); with more, exposures keep
//   their schedule while earlier frames are on the wire;
// - a frame is paired with the exposure of the same index, and only with it; exposures older than
//   the frame lost theirs; an exposure whose frame has not come within the frame timeout is lost;
//   a frame nobody is waiting for (a late one, a stray one) is never paired.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include "seamtrack/time.hpp"

namespace seamtrack::laser_profilometer {

class ExposureQueue {
 public:
  struct Options {
    Duration period{};          // between exposures
    std::size_t in_flight = 1;  // exposures awaiting their frames, at most
    Duration frame_timeout{};   // after this (from the firing) a frame is lost
  };
  struct Exposure {
    std::uint64_t index = 0;  // the camera's frame index it exposes
    Timestamp edge;           // the trigger edge, on the cell's clock: the profile's time
    Timestamp fired;          // CLOCK_MONOTONIC when it was fired: its frame's timeout runs from it
  };
  // What a frame turned out to be.
  struct Match {
    std::optional<Exposure> exposure;  // the exposure it belongs to; none: never pair it
    std::uint64_t lost = 0;            // older exposures whose frames never came
  };

  explicit ExposureQueue(const Options& options) : options_(options) {}

  // Starts counting again: the next exposure exposes frame `next_index` and is due at `due`.
  void restart(Timestamp due, std::uint64_t next_index);

  [[nodiscard]] bool may_fire() const { return pending_.size() < options_.in_flight; }
  // When the next exposure is due, on the cell's clock.
  [[nodiscard]] Timestamp due(Timestamp now) const;
  // An exposure fired at `due`: its edge and its firing time. Returns its index.
  std::uint64_t fired(Timestamp due, Timestamp edge, Timestamp fired);

  [[nodiscard]] bool empty() const { return pending_.empty(); }
  [[nodiscard]] std::size_t size() const { return pending_.size(); }
  // When the oldest exposure's frame is lost (CLOCK_MONOTONIC); the queue must not be empty.
  [[nodiscard]] Timestamp expiry() const { return pending_.front().fired + options_.frame_timeout; }
  // The oldest exposure, if its frame is overdue at `now`: it is lost and leaves the queue.
  std::optional<Exposure> expire(Timestamp now);

  // The frame with camera index `frame_index` arrived.
  Match match(std::uint64_t frame_index);

  [[nodiscard]] const Options& options() const { return options_; }

 private:
  Options options_;
  std::deque<Exposure> pending_;
  std::uint64_t next_index_ = 0;
  std::optional<Timestamp> last_due_;
};

}  // namespace seamtrack::laser_profilometer
