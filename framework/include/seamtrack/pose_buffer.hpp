// Timestamped robot poses, and the pose at any trigger time: the link between the robot link's
// pose stream and the sensor's profiles. One producer (the robot link's streaming thread) pushes
// samples in time order; any number of readers ask for the pose at a camera trigger time.
//
// Clocks: a sample is stamped on the robot link's clock (CLOCK_MONOTONIC at the midpoint of the
// round trip, for example). The camera trigger sees the same motion `time_offset` later, so
//   pose_at(t_trigger) = the robot's pose at (t_trigger - time_offset).
//
// Between two samples the pose is interpolated (position linearly, orientation by slerp), unless
// the two are more than `max_gap` apart (a hole in the stream: refused, never bridged). After the
// newest sample it is extrapolated at the last velocity for at most `max_extrapolation`; before the
// oldest sample still kept it is refused.
//
// With a `smoothing` window, a pose between samples is instead a local quadratic fit (position and
// rotation vector against time, Savitzky-Golay style) through every sample within the window on
// either side: white noise of the reported poses and of their time stamps averages out, while a
// motion whose acceleration changes slowly against the window passes unbiased. A start, a stop or
// a corner of the path near the trigger time fails Chow's test and is interpolated; one near the
// window's edge still bends the fit, by up to about 0.025 x speed x window, so a smoothed pass
// wants a run-up of speed x window at each end. For resolving a recorded pass after it ended (the
// window needs samples after the trigger); a real-time reader leaves it off.
#pragma once

#include <chrono>
#include <cstddef>
#include <deque>
#include <mutex>

#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack {

struct PoseBufferOptions {
  // Samples kept; the oldest go first. 4096 samples is 16 s of a 250 Hz stream.
  std::size_t capacity = 4096;
  // Largest interval between two samples that is interpolated across.
  Duration max_gap = std::chrono::milliseconds(50);
  // How far past the newest sample a pose may be extrapolated (0: never).
  Duration max_extrapolation = std::chrono::milliseconds(10);
  // Camera time minus robot time for the same instant (the constant latency between the clocks).
  Duration time_offset = Duration::zero();
  // Half-width of the local fit (0: plain interpolation). Where fewer than 4 samples lie on
  // either side within it (the ends of the stream, a gap), or where the samples within it do not
  // follow one smooth motion (a start, a stop or a corner: Chow's test of one quadratic against
  // one on each side of the trigger time), the pose is interpolated.
  Duration smoothing = Duration::zero();

  [[nodiscard]] Status validate() const;
};

class PoseBuffer {
 public:
  // `options` must validate.
  explicit PoseBuffer(PoseBufferOptions options = {});

  // Producer: appends a sample stamped on the robot's clock. Refused (invalid_argument) when it is
  // not later than the newest sample or its pose is not finite.
  Status push(const TimedPose& sample);

  // Readers: the robot pose at a trigger time on the camera's clock. Errors: unavailable (no
  // samples yet, a gap, beyond the extrapolation limit), not_found (older than the oldest sample
  // kept).
  [[nodiscard]] Result<Pose> pose_at(Timestamp trigger_time) const;

  [[nodiscard]] std::size_t size() const;
  // The newest sample, robot clock.
  [[nodiscard]] Result<TimedPose> newest() const;
  [[nodiscard]] const PoseBufferOptions& options() const { return options_; }

 private:
  PoseBufferOptions options_;
  // One plain mutex for the producer and the readers: each critical section is a binary search and
  // an interpolation, well under a microsecond (with `smoothing`, three small fits through the
  // window's samples: some tens of microseconds, for a pass resolved after it ended).
  // (std::shared_mutex was tried: glibc's reader-preferring rwlock let three busy readers starve
  // the producer, 20000 pushes taking 8 s instead of about 0.1 s.)
  mutable std::mutex mutex_;
  std::deque<TimedPose> samples_;
};

}  // namespace seamtrack
