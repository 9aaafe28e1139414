// A simulated trigger line in process: the output is wired to the input (loopback), so a pulse
// queues a rising and a falling edge that wait_edge() returns, and every edge is handed
// synchronously to registered listeners (the fake camera exposes on the rising edge). Edges are
// stamped on an injected Clock, so the virtual cell's simulated time is what the camera and the
// pose sampler see. fd() is an eventfd, pollable like a real line's event fd. Faults for tests: a
// missed edge (the input does not see it, listeners do), and a bounded event queue that overflows
// like the kernel's.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "seamtrack/clock.hpp"
#include "seamtrack/io/trigger.hpp"

namespace seamtrack::io {

struct SimulatedTriggerOptions {
  // The kernel's GPIO v1 line-event queue holds 16 events; further edges are lost (and counted).
  std::size_t queue_capacity = 16;
  std::string name = "simulated trigger line";
};

class SimulatedTriggerLine final : public TriggerLine {
 public:
  using Listener = std::function<void(const Edge&)>;
  using ListenerId = std::uint64_t;

  // `clock` must outlive the line. An error only when no eventfd can be created.
  static Result<std::unique_ptr<SimulatedTriggerLine>> create(Clock& clock,
                                                              SimulatedTriggerOptions options = {});
  ~SimulatedTriggerLine() override;

  // The rising edge is stamped clock.now(); then clock.sleep_for(width) (a simulated clock
  // advances, the system clock sleeps); then the falling edge.
  Result<Timestamp> pulse(Duration width) override;
  // Waits in real time for an edge from another thread until the deadline as the clock reads it;
  // a simulated clock that has not reached the deadline by then is advanced to it, so a wait on
  // simulated time always ends.
  Result<std::optional<Edge>> wait_edge(Timestamp deadline) override;
  [[nodiscard]] int fd() const override { return event_fd_; }
  [[nodiscard]] std::string describe() const override { return options_.name; }
  [[nodiscard]] TriggerCounters counters() const override;

  // Called on the pulsing thread, in order, for each edge of the output (also for edges the input
  // misses). A listener must not add or remove listeners of this line.
  ListenerId add_listener(Listener listener);
  void remove_listener(ListenerId id);

  // Fault injection: the input misses the next `count` edges (the wire is cut for them); the
  // next edge it sees reports them in `lost_before`, as a real line would by inference.
  void miss_next_edges(std::uint64_t count);
  // An edge on the input that no pulse produced (noise, another device on the wire), at
  // clock.now().
  void inject_edge(EdgeType type);

 private:
  SimulatedTriggerLine(Clock& clock, SimulatedTriggerOptions options, int event_fd);
  void emit(EdgeType type, Timestamp time);  // to the input queue, then to the listeners

  Clock& clock_;
  SimulatedTriggerOptions options_;
  int event_fd_ = -1;

  mutable std::mutex mutex_;
  std::condition_variable edge_queued_;
  std::deque<Edge> queue_;
  std::uint64_t sequence_ = 0;      // edges on the wire
  std::uint64_t lost_pending_ = 0;  // lost since the last queued edge
  std::uint64_t miss_next_ = 0;
  TriggerCounters counters_;

  std::mutex listeners_mutex_;
  std::vector<std::pair<ListenerId, Listener>> listeners_;
  ListenerId next_listener_ = 1;
};

}  // namespace seamtrack::io
