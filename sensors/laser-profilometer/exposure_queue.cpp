#include "exposure_queue.hpp"

#include <algorithm>

namespace seamtrack::laser_profilometer {

void ExposureQueue::restart(Timestamp due, std::uint64_t next_index) {
  pending_.clear();
  next_index_ = next_index;
  last_due_ = due - options_.period;
}

Timestamp ExposureQueue::due(Timestamp now) const {
  if (!last_due_) return now;
  return std::max(*last_due_ + options_.period, now);
}

std::uint64_t ExposureQueue::fired(Timestamp due, Timestamp edge, Timestamp fired) {
  last_due_ = due;
  pending_.push_back({next_index_, edge, fired});
  return next_index_++;
}

std::optional<ExposureQueue::Exposure> ExposureQueue::expire(Timestamp now) {
  if (pending_.empty() || now < expiry()) return std::nullopt;
  Exposure lost = pending_.front();
  pending_.pop_front();
  return lost;
}

ExposureQueue::Match ExposureQueue::match(std::uint64_t frame_index) {
  Match m;
  while (!pending_.empty() && pending_.front().index < frame_index) {
    pending_.pop_front();
    ++m.lost;
  }
  if (!pending_.empty() && pending_.front().index == frame_index) {
    m.exposure = pending_.front();
    pending_.pop_front();
  }
  return m;
}

}  // namespace seamtrack::laser_profilometer
