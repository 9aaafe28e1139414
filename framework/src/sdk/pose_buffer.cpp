#include "seamtrack/pose_buffer.hpp"

#include <algorithm>
#include <mutex>
#include <optional>
#include <vector>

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

// A least-squares quadratic in time through rows [from, to) of (tau, y): the coefficients (rows:
// constant, linear, quadratic) and the residual sum of squares of each component (position in
// mm, rotation vector in rad).
struct QuadraticFit {
  Eigen::Matrix<double, 3, 6> coefficients;
  Eigen::Matrix<double, 1, 6> rss = Eigen::Matrix<double, 1, 6>::Zero();
};

std::optional<QuadraticFit> fit_quadratic(const std::vector<double>& tau,
                                          const std::vector<Eigen::Matrix<double, 1, 6>>& y,
                                          std::size_t from, std::size_t to) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 6> rhs = Eigen::Matrix<double, 3, 6>::Zero();
  for (std::size_t i = from; i < to; ++i) {
    const Eigen::Vector3d basis(1, tau[i], tau[i] * tau[i]);
    normal += basis * basis.transpose();
    rhs += basis * y[i];
  }
  QuadraticFit fit;
  fit.coefficients = normal.ldlt().solve(rhs);
  if (!fit.coefficients.allFinite()) return std::nullopt;
  for (std::size_t i = from; i < to; ++i) {
    const Eigen::Vector3d basis(1, tau[i], tau[i] * tau[i]);
    const Eigen::Matrix<double, 1, 6> e = y[i] - basis.transpose() * fit.coefficients;
    fit.rss += e.cwiseProduct(e);
  }
  return fit;
}

// Chow's test for a break at t, per component: does one quadratic through the whole window fit as
// well as one on each side? F = ((RSS_one - RSS_two) / 3) / (RSS_two / (n - 6)), against
// 10, beyond F(3, n - 6)'s 0.1 % point (about 6; jittered stamps have a heavier tail): a start, a
// stop or a corner of the path near t fails it by orders of magnitude, white noise passes (one
// near the window's edge may pass, and still bends the fit a little: see the header). Per
// component, since the noise differs between them (a stamp's jitter moves a sample along the travel
// only).
bool one_motion(double rss_one, double rss_two, std::size_t n) {
  constexpr double kCritical = 10.0;
  const double excess = rss_one - rss_two;
  if (excess <= 1e-18) return true;  // exact data: the one fit is exact too
  if (rss_two <= 0) return false;
  return (excess / 3) / (rss_two / static_cast<double>(n - 6)) < kCritical;
}

// The local quadratic fit about t (see the header) through the samples within `window` of it,
// without crossing a gap; `interpolated` (the pose at t between its neighbours) when either side
// has fewer than four samples, or when the samples do not follow one smooth motion (one_motion).
// `after` is the first sample later than t.
Pose smoothed(const std::deque<TimedPose>& samples, std::deque<TimedPose>::const_iterator after,
              Timestamp t, Duration window, Duration max_gap, const Pose& interpolated) {
  auto first = after - 1, last = after;
  while (first != samples.begin() && t - (first - 1)->time <= window &&
         first->time - (first - 1)->time <= max_gap)
    --first;
  while (last + 1 != samples.end() && (last + 1)->time - t <= window &&
         (last + 1)->time - last->time <= max_gap)
    ++last;
  const auto before_count = static_cast<std::size_t>(after - first);
  const auto after_count = static_cast<std::size_t>(last - after) + 1;
  if (before_count < 4 || after_count < 4) return interpolated;
  // Offsets from the interpolated pose: small, so rotation vectors add.
  const Eigen::Matrix3d r0 = interpolated.linear();
  const Eigen::Vector3d x0 = interpolated.translation();
  const double scale = static_cast<double>(window.count());
  const auto count = static_cast<std::size_t>(last - first) + 1;
  std::vector<double> tau;
  std::vector<Eigen::Matrix<double, 1, 6>> y;
  tau.reserve(count);
  y.reserve(count);
  for (auto it = first; it != last + 1; ++it) {
    const Eigen::AngleAxisd turn(r0.transpose() * it->pose.linear());
    Eigen::Matrix<double, 1, 6> row;
    row << (it->pose.translation() - x0).transpose(), (turn.angle() * turn.axis()).transpose();
    tau.push_back(static_cast<double>((it->time - t).count()) / scale);
    y.push_back(row);
  }
  const std::size_t n = tau.size();
  const auto whole = fit_quadratic(tau, y, 0, n);
  const auto left = fit_quadratic(tau, y, 0, before_count);
  const auto right = fit_quadratic(tau, y, before_count, n);
  if (!whole || !left || !right) return interpolated;
  for (int k = 0; k < 6; ++k)
    if (!one_motion(whole->rss[k], left->rss[k] + right->rss[k], n)) return interpolated;
  const Eigen::Vector3d position = whole->coefficients.row(0).head<3>().transpose();
  const Eigen::Vector3d rotation = whole->coefficients.row(0).tail<3>().transpose();
  Pose p = Pose::Identity();
  p.translation() = x0 + position;
  p.linear() = rotation.norm() > 0
                   ? Eigen::Matrix3d(r0 * Eigen::AngleAxisd(rotation.norm(), rotation.normalized()))
                   : r0;
  return p;
}

}  // namespace

Status PoseBufferOptions::validate() const {
  OptionChecker check("PoseBufferOptions");
  check.at_least("capacity", static_cast<double>(capacity), 2);
  check.positive("max_gap_ms", ms(max_gap));
  check.non_negative("max_extrapolation_ms", ms(max_extrapolation));
  check.non_negative("smoothing_ms", ms(smoothing));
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
  const Pose between =
      interpolate(a.pose, b.pose,
                  static_cast<double>((t - a.time).count()) / static_cast<double>(span.count()));
  if (options_.smoothing <= Duration::zero()) return between;
  return smoothed(samples_, after, t, options_.smoothing, options_.max_gap, between);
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
