// Real-time seam tracking. The laser line runs a look-ahead distance ahead of the torch, so what
// it measures now is needed later, when the torch gets there: the look-ahead buffer keeps the
// seam's deviation from the reference path indexed by travelled distance s, not by time. At each
// control cycle the tracker reads the buffer at the torch's s and turns it into a correction:
// the median over a short window (spatter and outliers), limited (±5 mm by default), rate-limited
// per millimetre travelled, and stamped with the age of its data. When no good data is left at the
// torch, the last good correction is held for a grace distance, then the tracker asks for a stop.
// Pure and single-threaded: the caller owns the clock and the threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/error.hpp"
#include "seamtrack/time.hpp"
#include "seamtrack/tracking/path.hpp"

namespace seamtrack::tracking {

// One profile's seam point, as a deviation from the reference path at its travelled distance.
struct SeamSample {
  double s_mm = 0;
  double lateral_mm = 0;
  double vertical_mm = 0;
  Timestamp time;         // the profile's trigger time: what the data's age counts from
  double confidence = 1;  // the detector's
};

// Samples ordered by s. Robot noise makes consecutive profiles' s go back a little now and then,
// so an insertion walks back from the end (a step or two). Bounded: when full, the samples
// furthest behind are dropped first (and counted).
class LookAheadBuffer {
 public:
  explicit LookAheadBuffer(std::size_t capacity = 8192) : capacity_(capacity) {}

  void push(const SeamSample& sample);
  // Drops the samples behind `s_mm`: the torch has passed them.
  void drop_before(double s_mm);
  // The samples with s in [from, to], oldest s first.
  [[nodiscard]] std::pair<std::deque<SeamSample>::const_iterator,
                          std::deque<SeamSample>::const_iterator>
  range(double from_mm, double to_mm) const;

  [[nodiscard]] std::size_t size() const { return samples_.size(); }
  [[nodiscard]] bool empty() const { return samples_.empty(); }
  [[nodiscard]] double front_s() const { return samples_.front().s_mm; }
  [[nodiscard]] double back_s() const { return samples_.back().s_mm; }
  [[nodiscard]] std::uint64_t overflowed() const { return overflowed_; }
  void clear() { samples_.clear(); }

 private:
  std::size_t capacity_;
  std::deque<SeamSample> samples_;
  std::uint64_t overflowed_ = 0;
};

struct TrackerOptions {
  double limit_mm = 5.0;  // largest correction, lateral and vertical each
  // The median is taken over samples within ±window/2 of the torch. 4 mm: the laser-welding
  // focus's worst sample 0.050 mm against 0.072 mm with 2 mm (docs/tracking.md, session 14).
  double window_mm = 4.0;
  double max_slope = 0.2;       // mm of correction change per mm travelled, at most
  double grace_mm = 5.0;        // seam loss: the last good correction is held this far
  double min_confidence = 0.5;  // weaker samples are buffered but not used
  std::size_t min_samples = 3;  // fewer good samples in the window count as no data
  std::size_t capacity = 8192;  // look-ahead buffer entries (1 kHz over 8 s at least)
  [[nodiscard]] Status validate() const;
};

enum class TrackState : std::uint8_t {
  tracking,  // a correction from fresh data at the torch
  holding,   // no good data at the torch: the last correction, within the grace distance
  lost,      // the grace distance is used up: stop the robot
};
std::string_view to_string(TrackState state);

struct Correction {
  TrackState state = TrackState::tracking;
  double s_mm = 0;        // the torch's travelled distance
  double lateral_mm = 0;  // the correction, in the path frame
  double vertical_mm = 0;
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();  // ... in the base frame
  Duration age{0};            // now minus the median trigger time of the samples behind it
  bool limited = false;       // the measured deviation was beyond limit_mm and was clamped
  bool rate_limited = false;  // the change was slowed to max_slope
  std::size_t samples = 0;    // good samples in the window
  std::string message;        // for holding and lost: what happened where
};

struct TrackerStats {
  std::uint64_t samples = 0;       // given to add()
  std::uint64_t weak_samples = 0;  // below min_confidence
  std::uint64_t updates = 0;
  std::uint64_t limited = 0;  // corrections clamped to the limit
  std::uint64_t rate_limited = 0;
  std::uint64_t holding = 0;  // updates without fresh data
  double max_held_mm = 0;     // longest stretch held
};

class Tracker {
 public:
  // `options` must validate.
  Tracker(SeamPath reference, const TrackerOptions& options);

  // A seam point measured in the base frame (the detector's edge through the calibration and the
  // flange pose at the trigger).
  void add(const Eigen::Vector3d& point_mm, Timestamp trigger_time, double confidence);
  void add(const SeamSample& sample);
  // The correction for the torch at travelled distance `s_mm` (on the reference path, without the
  // correction) at time `now`.
  Correction update(double torch_s_mm, Timestamp now);
  // The torch's travelled distance for a programmed (uncorrected) torch position.
  [[nodiscard]] double torch_s(const Eigen::Vector3d& programmed_torch_mm);

  [[nodiscard]] const SeamPath& reference() const { return reference_; }
  [[nodiscard]] const LookAheadBuffer& buffer() const { return buffer_; }
  [[nodiscard]] const TrackerStats& stats() const { return stats_; }

 private:
  SeamPath reference_;
  TrackerOptions options_;
  LookAheadBuffer buffer_;
  TrackerStats stats_;
  std::size_t sample_hint_ = 0, torch_hint_ = 0;
  bool has_last_ = false;
  double first_s_ = std::numeric_limits<double>::infinity();  // the first measured seam point
  Correction last_;                                           // the last correction sent
  double last_good_s_ = 0;                          // where the last fresh correction was made
  Timestamp fresh_time_;                            // ... when
  Duration fresh_age_{0};                           // ... and the age of its data then
  std::vector<double> lateral_, vertical_, times_;  // scratch for the medians
};

}  // namespace seamtrack::tracking
