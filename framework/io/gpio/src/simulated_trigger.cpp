#include "seamtrack/io/simulated_trigger.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <thread>

#include <fmt/format.h>

namespace seamtrack::io {

Result<std::unique_ptr<SimulatedTriggerLine>> SimulatedTriggerLine::create(
    Clock& clock, SimulatedTriggerOptions options) {
  if (options.queue_capacity == 0)
    return make_error(ErrorCode::invalid_argument,
                      "queue_capacity = 0: the event queue must hold at least one edge",
                      options.name);
  const int fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (fd < 0)
    return make_error(ErrorCode::io,
                      fmt::format("cannot create an eventfd: {}", std::strerror(errno)),
                      options.name);
  return std::unique_ptr<SimulatedTriggerLine>(
      new SimulatedTriggerLine(clock, std::move(options), fd));
}

SimulatedTriggerLine::SimulatedTriggerLine(Clock& clock, SimulatedTriggerOptions options,
                                           int event_fd)
    : clock_(clock), options_(std::move(options)), event_fd_(event_fd) {}

SimulatedTriggerLine::~SimulatedTriggerLine() {
  ::close(event_fd_);
}

Result<Timestamp> SimulatedTriggerLine::pulse(Duration width) {
  if (width.count() <= 0)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("pulse width {} ns: must be positive", width.count()),
                      options_.name);
  const Timestamp rising = clock_.now();
  {
    std::lock_guard lock(mutex_);
    ++counters_.pulses;
  }
  emit(EdgeType::rising, rising);
  clock_.sleep_for(width);
  emit(EdgeType::falling, clock_.now());
  return rising;
}

void SimulatedTriggerLine::inject_edge(EdgeType type) {
  emit(type, clock_.now());
}

void SimulatedTriggerLine::miss_next_edges(std::uint64_t count) {
  std::lock_guard lock(mutex_);
  miss_next_ += count;
}

void SimulatedTriggerLine::emit(EdgeType type, Timestamp time) {
  Edge edge;
  edge.type = type;
  edge.time = time;
  {
    std::lock_guard lock(mutex_);
    edge.sequence = ++sequence_;
    if (miss_next_ > 0) {
      --miss_next_;
      ++lost_pending_;
    } else if (queue_.size() >= options_.queue_capacity) {
      ++lost_pending_;  // the kernel drops new events when its FIFO is full
    } else {
      Edge queued = edge;
      queued.lost_before = std::exchange(lost_pending_, 0);
      if (queue_.empty()) {
        const std::uint64_t one = 1;
        [[maybe_unused]] const ssize_t n = ::write(event_fd_, &one, sizeof one);
      }
      queue_.push_back(queued);
      edge_queued_.notify_all();
    }
  }
  std::lock_guard lock(listeners_mutex_);
  for (const auto& [id, listener] : listeners_) listener(edge);
}

Result<std::optional<Edge>> SimulatedTriggerLine::wait_edge(Timestamp deadline) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (!queue_.empty()) {
      Edge edge = queue_.front();
      queue_.pop_front();
      if (queue_.empty()) {
        std::uint64_t value = 0;
        [[maybe_unused]] const ssize_t n = ::read(event_fd_, &value, sizeof value);
      }
      ++counters_.edges;
      ++(edge.type == EdgeType::rising ? counters_.rising : counters_.falling);
      counters_.lost += edge.lost_before;
      return std::optional<Edge>(edge);
    }
    const Duration left = deadline - clock_.now();
    if (left.count() <= 0) {
      ++counters_.timeouts;
      return std::optional<Edge>();
    }
    if (edge_queued_.wait_for(lock, left) == std::cv_status::timeout && queue_.empty()) {
      // A simulated clock has not moved while we waited in real time: move it to the deadline.
      const Duration behind = deadline - clock_.now();
      if (behind.count() > 0) {
        lock.unlock();
        clock_.sleep_for(behind);
        lock.lock();
      }
    }
  }
}

TriggerCounters SimulatedTriggerLine::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

SimulatedTriggerLine::ListenerId SimulatedTriggerLine::add_listener(Listener listener) {
  std::lock_guard lock(listeners_mutex_);
  const ListenerId id = next_listener_++;
  listeners_.emplace_back(id, std::move(listener));
  return id;
}

void SimulatedTriggerLine::remove_listener(ListenerId id) {
  std::lock_guard lock(listeners_mutex_);
  std::erase_if(listeners_, [id](const auto& entry) { return entry.first == id; });
}

}  // namespace seamtrack::io
