#include "seamtrack/pose_buffer.hpp"

#include <algorithm>
#include <mutex>

#include <fmt/format.h>

#include "seamtrack/options.hpp"

namespace seamtrack {
namespace {

double ms(Duration d) {
  return static_cast<double>(d.count()) * 1e-6;
}

bool is_finite(const Pose& pose) {
  return pose.matrix().allFinite();
}

// Continues the motion from a to b for s > 1 (s = 1 is b): position at the same velocity,
// orientation about the same axis at the same rate.
Pose extrapolate(const Pose& a, const Pose& b, double s) {
  const Eigen::AngleAxisd step(a.linear().transpose() * b.linear());
  Pose p = Pose::Identity();
  p.translation() = b.translation() + (s - 1) * (b.translation() - a.translation());
  p.linear() =
      b.linear() * Eigen::AngleAxisd((s - 1) * step.angle(), step.axis()).toRotationMatrix();
  return p;
}

}  // namespace

Status PoseBufferOptions::validate() const {
  OptionChecker check("PoseBufferOptions");
  check.at_least("capacity", static_cast<double>(capacity), 2);
  check.positive("max_gap_ms", ms(max_gap));
  check.non_negative("max_extrapolation_ms", ms(max_extrapolation));
  return check.status();
}

PoseBuffer::PoseBuffer(PoseBufferOptions options) : options_(options) {}

Status PoseBuffer::push(const TimedPose& sample) {
  if (!is_finite(sample.pose))
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("pose at t = {:.6f} s is not finite", sample.time.seconds()));
  const std::lock_guard lock(mutex_);
  if (!samples_.empty() && sample.time <= samples_.back().time)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("pose at t = {:.6f} s is not later than the newest one "
                                  "(t = {:.6f} s): samples must arrive in time order",
                                  sample.time.seconds(), samples_.back().time.seconds()));
  if (samples_.size() == options_.capacity) samples_.pop_front();
  samples_.push_back(sample);
  return {};
}

Result<Pose> PoseBuffer::pose_at(Timestamp trigger_time) const {
  const Timestamp t = trigger_time - options_.time_offset;  // on the robot's clock
  const std::lock_guard lock(mutex_);
  if (samples_.empty())
    return make_error(ErrorCode::unavailable, "no robot poses yet: is the pose stream running?");
  const TimedPose& oldest = samples_.front();
  const TimedPose& newest = samples_.back();
  if (t < oldest.time)
    return make_error(ErrorCode::not_found,
                      fmt::format("t = {:.6f} s is {:.1f} ms before the oldest pose kept ({} "
                                  "samples); process profiles sooner or keep more poses",
                                  t.seconds(), ms(oldest.time - t), samples_.size()));
  if (t >= newest.time) {
    const Duration ahead = t - newest.time;
    if (ahead == Duration::zero()) return newest.pose;
    if (ahead > options_.max_extrapolation || samples_.size() < 2)
      return make_error(ErrorCode::unavailable,
                        fmt::format("t = {:.6f} s is {:.1f} ms after the newest pose; at most "
                                    "{:.1f} ms may be extrapolated: the pose stream is late or "
                                    "stopped",
                                    t.seconds(), ms(ahead), ms(options_.max_extrapolation)));
    const TimedPose& before = samples_[samples_.size() - 2];
    const Duration step = newest.time - before.time;
    if (step > options_.max_gap)
      return make_error(ErrorCode::unavailable,
                        fmt::format("the last two poses are {:.1f} ms apart (more than {:.1f} ms): "
                                    "no velocity to extrapolate with",
                                    ms(step), ms(options_.max_gap)));
    return extrapolate(before.pose, newest.pose, 1.0 + ms(ahead) / ms(step));
  }
  // The first sample later than t; the one before it is at or before t.
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), t,
                                      [](Timestamp v, const TimedPose& s) { return v < s.time; });
  const TimedPose& a = *(after - 1);
  const TimedPose& b = *after;
  const Duration span = b.time - a.time;
  if (span > options_.max_gap)
    return make_error(
        ErrorCode::unavailable,
        fmt::format("t = {:.6f} s falls in a gap of {:.1f} ms in the pose stream (more "
                    "than {:.1f} ms): not interpolated",
                    t.seconds(), ms(span), ms(options_.max_gap)));
  return interpolate(a.pose, b.pose,
                     static_cast<double>((t - a.time).count()) / static_cast<double>(span.count()));
}

std::size_t PoseBuffer::size() const {
  const std::lock_guard lock(mutex_);
  return samples_.size();
}

Result<TimedPose> PoseBuffer::newest() const {
  const std::lock_guard lock(mutex_);
  if (samples_.empty()) return make_error(ErrorCode::unavailable, "no robot poses yet");
  return samples_.back();
}

}  // namespace seamtrack
