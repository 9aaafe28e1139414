#include "seamtrack/tracking/tracker.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "seamtrack/options.hpp"

namespace seamtrack::tracking {
namespace {

// The median of v (reordered); v is not empty.
double median(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace

// ---- LookAheadBuffer ----

void LookAheadBuffer::push(const SeamSample& sample) {
  if (capacity_ == 0) return;
  if (samples_.size() >= capacity_) {
    samples_.pop_front();
    ++overflowed_;
  }
  auto it = samples_.end();
  while (it != samples_.begin() && std::prev(it)->s_mm > sample.s_mm) --it;
  samples_.insert(it, sample);
}

void LookAheadBuffer::drop_before(double s_mm) {
  while (!samples_.empty() && samples_.front().s_mm < s_mm) samples_.pop_front();
}

std::pair<std::deque<SeamSample>::const_iterator, std::deque<SeamSample>::const_iterator>
LookAheadBuffer::range(double from_mm, double to_mm) const {
  auto first = std::lower_bound(samples_.begin(), samples_.end(), from_mm,
                                [](const SeamSample& s, double v) { return s.s_mm < v; });
  auto last = std::upper_bound(first, samples_.end(), to_mm,
                               [](double v, const SeamSample& s) { return v < s.s_mm; });
  return {first, last};
}

// ---- Tracker ----

Status TrackerOptions::validate() const {
  OptionChecker check("tracker");
  check.positive("limit_mm", limit_mm);
  check.positive("window_mm", window_mm);
  check.positive("max_slope", max_slope);
  check.non_negative("grace_mm", grace_mm);
  check.require(min_confidence >= 0 && min_confidence <= 1, "min_confidence", min_confidence,
                "must be in [0, 1]");
  check.require(min_samples >= 1, "min_samples", static_cast<double>(min_samples),
                "must be at least 1");
  check.require(capacity >= 16, "capacity", static_cast<double>(capacity), "must be at least 16");
  return check.status();
}

std::string_view to_string(TrackState state) {
  switch (state) {
    case TrackState::tracking:
      return "tracking";
    case TrackState::holding:
      return "holding";
    case TrackState::lost:
      return "lost";
  }
  return "?";
}

Tracker::Tracker(SeamPath reference, const TrackerOptions& options)
    : reference_(std::move(reference)), options_(options), buffer_(options.capacity) {
  lateral_.reserve(1024);
  vertical_.reserve(1024);
  times_.reserve(1024);
}

void Tracker::add(const Eigen::Vector3d& point_mm, Timestamp trigger_time, double confidence) {
  const PathProjection p = reference_.project(point_mm, sample_hint_);
  add({p.s_mm, p.lateral_mm, p.vertical_mm, trigger_time, confidence});
}

void Tracker::add(const SeamSample& sample) {
  ++stats_.samples;
  if (sample.confidence < options_.min_confidence) ++stats_.weak_samples;
  first_s_ = std::min(first_s_, sample.s_mm);
  buffer_.push(sample);
}

double Tracker::torch_s(const Eigen::Vector3d& programmed_torch_mm) {
  return reference_.project(programmed_torch_mm, torch_hint_).s_mm;
}

Correction Tracker::update(double s, Timestamp now) {
  ++stats_.updates;
  if (!has_last_) {  // the robot starts on the programmed path
    last_ = Correction{};
    last_.s_mm = s;
    last_good_s_ = s;
    fresh_time_ = now;
    has_last_ = true;
  }
  const double half = options_.window_mm / 2;
  double from = s - half, to = s + half;
  // The run-in, before the torch reaches the first measured stretch: the correction of that
  // stretch, so the torch is on the seam when it gets there.
  if (from < first_s_) {
    from = first_s_;
    to = std::max(to, from + options_.window_mm);
  }
  lateral_.clear(), vertical_.clear(), times_.clear();
  const auto [first, last] = buffer_.range(from, to);
  for (auto it = first; it != last; ++it) {
    if (it->confidence < options_.min_confidence) continue;
    lateral_.push_back(it->lateral_mm);
    vertical_.push_back(it->vertical_mm);
    times_.push_back(static_cast<double>(it->time.ns()));
  }
  Correction c;
  c.s_mm = s;
  c.samples = lateral_.size();
  if (c.samples >= options_.min_samples) {
    double lateral = median(lateral_), vertical = median(vertical_);
    const auto limit = [&](double v) {
      const double clamped = std::clamp(v, -options_.limit_mm, options_.limit_mm);
      c.limited = c.limited || clamped != v;
      return clamped;
    };
    lateral = limit(lateral), vertical = limit(vertical);
    const double step = options_.max_slope * std::max(0.0, s - last_.s_mm);
    const auto slow = [&](double target, double previous) {
      const double v = std::clamp(target, previous - step, previous + step);
      c.rate_limited = c.rate_limited || v != target;
      return v;
    };
    c.lateral_mm = slow(lateral, last_.lateral_mm);
    c.vertical_mm = slow(vertical, last_.vertical_mm);
    c.age = now - Timestamp::from_ns(static_cast<std::int64_t>(median(times_)));
    c.state = TrackState::tracking;
    last_good_s_ = s;
    fresh_time_ = now;
    fresh_age_ = c.age;
    if (c.limited) ++stats_.limited;
    if (c.rate_limited) ++stats_.rate_limited;
  } else {
    const double held = s - last_good_s_;
    c.lateral_mm = last_.lateral_mm;
    c.vertical_mm = last_.vertical_mm;
    c.age = fresh_age_ + (now - fresh_time_);  // the held data grows older
    c.state = held > options_.grace_mm ? TrackState::lost : TrackState::holding;
    c.message = fmt::format(
        "no seam at s = {:.1f} mm ({} good of {} buffered samples within ±{} mm): {} the "
        "correction of s = {:.1f} mm for {:.1f} of {} mm",
        s, c.samples, std::distance(first, last), half,
        c.state == TrackState::lost ? "held" : "holding", last_good_s_, held, options_.grace_mm);
    ++stats_.holding;
    stats_.max_held_mm = std::max(stats_.max_held_mm, held);
  }
  c.offset_mm = reference_.offset_at(s, c.lateral_mm, c.vertical_mm);
  buffer_.drop_before(s - options_.window_mm);
  last_ = c;  // the rate limit counts from the last correction sent, fresh or held
  return c;
}

}  // namespace seamtrack::tracking
