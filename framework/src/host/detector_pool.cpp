#include "seamtrack/host/detector_pool.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>

namespace seamtrack::host {

// The worker threads beyond the calling one. They wait for a call's work, run it as workers
// 1..n, and wait again; the caller runs worker 0 and then waits until they are done.
struct DetectorPool::Threads {
  std::mutex mutex;
  std::condition_variable wake, done;
  std::function<void(std::size_t)> work;  // the current call's, for worker w
  std::uint64_t call = 0;                 // counts the calls, so that each worker runs each once
  std::size_t taking_part = 0;            // workers 1..taking_part - 1 run the current call
  std::size_t running = 0;
  std::exception_ptr failure;
  bool stop = false;
  std::vector<std::jthread> threads;

  void serve(std::size_t w) {
    std::uint64_t seen = 0;
    std::unique_lock lock(mutex);
    for (;;) {
      wake.wait(lock, [&] { return stop || call != seen; });
      if (stop) return;
      seen = call;
      if (w >= taking_part) continue;
      lock.unlock();
      try {
        work(w);
      } catch (...) {
        const std::lock_guard relock(mutex);
        if (!failure) failure = std::current_exception();
      }
      lock.lock();
      if (--running == 0) done.notify_one();
    }
  }

  // work(0) on the calling thread and work(1..workers - 1) on the threads; returns when all have.
  void run(std::size_t workers, std::function<void(std::size_t)> job) {
    {
      const std::lock_guard lock(mutex);
      work = std::move(job);
      taking_part = workers;
      running = workers - 1;
      failure = nullptr;
      ++call;
    }
    wake.notify_all();
    std::exception_ptr own;
    try {
      work(0);
    } catch (...) {
      own = std::current_exception();
    }
    std::unique_lock lock(mutex);
    done.wait(lock, [&] { return running == 0; });
    work = nullptr;  // it refers to the caller's locals
    if (own) std::rethrow_exception(own);
    if (failure) std::rethrow_exception(failure);
  }

  ~Threads() {
    {
      const std::lock_guard lock(mutex);
      stop = true;
    }
    wake.notify_all();
  }  // the jthreads join
};

DetectorPool::DetectorPool(DetectorInstance& first)
    : first_(&first), threads_(std::make_unique<Threads>()) {}
DetectorPool::DetectorPool(DetectorPool&&) noexcept = default;
DetectorPool& DetectorPool::operator=(DetectorPool&&) noexcept = default;
DetectorPool::~DetectorPool() = default;

Result<DetectorPool> DetectorPool::create(DetectorInstance& first, const ComponentEntry& entry,
                                          int workers) {
  if (!entry.library)
    return make_error(ErrorCode::internal,
                      fmt::format("`{}` was not resolved: run load_manifest first", entry.slot),
                      entry.id);
  if (workers < 1) workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  DetectorPool pool(first);
  for (int w = 1; w < workers; ++w) {
    auto instance = instantiate<DetectorInstance>(entry.library, entry.id);
    if (!instance) return std::move(instance).error();
    if (Status s = (*instance)->configure(entry.resolved); !s) return std::move(s).error();
    if (Status s = (*instance)->activate(); !s) return std::move(s).error();
    pool.extra_.push_back(std::move(instance).value());
  }
  Threads& threads = *pool.threads_;
  try {
    for (std::size_t w = 1; w < pool.extra_.size() + 1; ++w)
      threads.threads.emplace_back([&threads, w] { threads.serve(w); });
  } catch (const std::system_error& e) {
    return make_error(ErrorCode::internal,
                      fmt::format("cannot start the detection threads: {}", e.what()), entry.id);
  }
  return pool;
}

std::vector<Result<Detection>> DetectorPool::detect_all(const std::vector<const Scan*>& scans) {
  // Enough for a calibration's scans and its hold-out scans many times over; beyond it, the
  // owners of the scans not in this call are forgotten (their addresses may have been reused).
  constexpr std::size_t kOwnersKept = 1024;
  std::vector<std::optional<Result<Detection>>> slots(scans.size());
  std::vector<int> owners(scans.size(), -1);
  std::size_t workers = std::min(extra_.size() + 1, std::max<std::size_t>(scans.size(), 1));
  for (std::size_t i = 0; i < scans.size(); ++i) {
    if (const auto it = owner_.find(scans[i]); it != owner_.end()) {
      owners[i] = it->second;
      // A known scan always goes to its own worker, even with fewer scans than workers.
      workers = std::max(workers, std::size_t(it->second) + 1);
    }
  }
  std::vector<std::vector<std::size_t>> known(workers);
  std::vector<std::size_t> open;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    if (owners[i] >= 0)
      known[std::size_t(owners[i])].push_back(i);
    else
      open.push_back(i);
  }
  std::vector<int> assignment(scans.size(), -1);
  std::vector<long> ran_on(extra_.size() + 1, 0);
  std::atomic<std::size_t> next{0};
  auto work = [&](std::size_t w) {
    DetectorInstance& detector = w == 0 ? *first_ : *extra_[w - 1];
    ran_on[w] = static_cast<long>(gettid());
    for (std::size_t i : known[w]) {
      slots[i] = detector.detect(*scans[i]);
      assignment[i] = static_cast<int>(w);
    }
    for (std::size_t k = next++; k < open.size(); k = next++) {
      slots[open[k]] = detector.detect(*scans[open[k]]);
      assignment[open[k]] = static_cast<int>(w);
    }
  };
  if (workers == 1)
    work(0);
  else
    threads_->run(workers, work);
  last_threads_ = std::move(ran_on);
  if (owner_.size() + open.size() > kOwnersKept) {
    std::map<const Scan*, int> kept;
    for (std::size_t i = 0; i < scans.size(); ++i)
      if (owners[i] >= 0) kept[scans[i]] = owners[i];
    owner_ = std::move(kept);
  }
  for (std::size_t i = 0; i < scans.size(); ++i) owner_[scans[i]] = assignment[i];
  last_assignment_ = std::move(assignment);
  std::vector<Result<Detection>> results;
  results.reserve(scans.size());
  for (auto& slot : slots) results.push_back(std::move(*slot));
  return results;
}

}  // namespace seamtrack::host
