// A CAN bus in memory for the tests: two channel ends, what one sends the other receives (as on
// CAN_RAW, a sender does not see its own frames), stamped on the test's clock, every frame kept in
// a log. Stands in for FdCanChannel over a socketpair until that lands (framework/io/can).
#pragma once

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "seamtrack/clock.hpp"
#include "seamtrack/io/can.hpp"

namespace seamtrack::laser_head::testing {

enum class End { host, head };

struct LoggedFrame {
  End from;
  Timestamp time;
  io::CanFrame frame;
  bool lost = false;  // cut off on the wire (set_cut)
};

class MemoryCanBus;

class MemoryCanChannel final : public io::CanChannel {
 public:
  MemoryCanChannel(MemoryCanBus& bus, End end)
      : bus_(bus), end_(end), event_(eventfd(0, EFD_NONBLOCK | EFD_SEMAPHORE)) {}
  ~MemoryCanChannel() override { ::close(event_); }

  Status send(const io::CanFrame& frame) override;
  Result<std::optional<io::ReceivedCanFrame>> receive(Timestamp deadline) override;
  [[nodiscard]] int fd() const override { return event_; }
  [[nodiscard]] std::string describe() const override {
    return end_ == End::host ? "memory bus (host end)" : "memory bus (head end)";
  }
  [[nodiscard]] io::CanChannelCounters counters() const override;

 private:
  friend class MemoryCanBus;
  void deliver(const io::ReceivedCanFrame& frame);

  MemoryCanBus& bus_;
  End end_;
  int event_;
  std::deque<io::ReceivedCanFrame> queue_;  // guarded by the bus's mutex, as broken_ is
  bool broken_ = false;
  io::CanChannelCounters counters_;
};

class MemoryCanBus {
 public:
  explicit MemoryCanBus(Clock& clock) : clock_(clock) {}

  MemoryCanChannel& host() { return host_; }
  MemoryCanChannel& head() { return head_; }
  // Frames sent from `from` are lost on the wire while cut (logged, marked lost).
  void set_cut(End from, bool cut) {
    std::lock_guard lock(mutex_);
    (from == End::host ? cut_host_ : cut_head_) = cut;
  }
  // While broken, reading the end fails as a channel whose peer is gone does.
  void set_broken(End end, bool broken) {
    std::lock_guard lock(mutex_);
    (end == End::host ? host_ : head_).broken_ = broken;
  }
  [[nodiscard]] std::vector<LoggedFrame> log() const {
    std::lock_guard lock(mutex_);
    return log_;
  }

 private:
  friend class MemoryCanChannel;
  Clock& clock_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  bool cut_host_ = false, cut_head_ = false;
  std::vector<LoggedFrame> log_;
  MemoryCanChannel host_{*this, End::host};
  MemoryCanChannel head_{*this, End::head};
};

inline Status MemoryCanChannel::send(const io::CanFrame& frame) {
  if (frame.len > (frame.fd ? io::kCanFdMaxData : io::kCanMaxData))
    return make_error(ErrorCode::invalid_argument, "frame longer than its kind allows", describe());
  std::lock_guard lock(bus_.mutex_);
  const Timestamp now = bus_.clock_.now();
  const bool lost = end_ == End::host ? bus_.cut_host_ : bus_.cut_head_;
  bus_.log_.push_back({end_, now, frame, lost});
  ++counters_.sent;
  if (!lost) (end_ == End::host ? bus_.head_ : bus_.host_).deliver({frame, now});
  bus_.arrived_.notify_all();
  return {};
}

inline void MemoryCanChannel::deliver(const io::ReceivedCanFrame& frame) {
  queue_.push_back(frame);
  const std::uint64_t one = 1;
  (void)::write(event_, &one, sizeof one);
}

inline Result<std::optional<io::ReceivedCanFrame>> MemoryCanChannel::receive(Timestamp deadline) {
  std::unique_lock lock(bus_.mutex_);
  if (broken_) return make_error(ErrorCode::io, "the peer is gone", describe());
  // The deadline is CLOCK_MONOTONIC, as the contract says; a past one (Timestamp{}) does not wait.
  while (queue_.empty()) {
    const Duration left = deadline - Timestamp::now();
    if (left <= Duration::zero()) return std::optional<io::ReceivedCanFrame>();
    bus_.arrived_.wait_for(lock, left);
  }
  io::ReceivedCanFrame frame = queue_.front();
  queue_.pop_front();
  std::uint64_t one = 0;
  (void)::read(event_, &one, sizeof one);
  ++counters_.received;
  return std::optional(frame);
}

inline io::CanChannelCounters MemoryCanChannel::counters() const {
  std::lock_guard lock(bus_.mutex_);
  return counters_;
}

// Simulated time that moves only in sleep_for, in steps of at most 1 ms; after each step it calls
// the step hook (a test ticks the head emulator there, so that a client blocked in a call sees
// the head answer).
class SteppedClock final : public Clock {
 public:
  [[nodiscard]] Timestamp now() const override { return Timestamp::from_ns(ns_); }
  void sleep_for(Duration duration) override {
    while (duration > Duration::zero()) {
      const Duration step = std::min<Duration>(duration, std::chrono::milliseconds(1));
      ns_ += step.count();
      duration -= step;
      if (on_step_) on_step_();
    }
  }
  void on_step(std::function<void()> hook) { on_step_ = std::move(hook); }

 private:
  std::int64_t ns_ = 1'000'000'000;
  std::function<void()> on_step_;
};

}  // namespace seamtrack::laser_head::testing
