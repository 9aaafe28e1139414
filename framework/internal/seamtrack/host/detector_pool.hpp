// Detection of many scans at once. A detector sees one call at a time (detector.hpp), so the pool
// gives each worker thread its own instance of the same plugin, configured with the same
// parameters as the cell's: the scans of a calibration are detected on every core without a
// plugin ever having to be thread-safe.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "seamtrack/host/instance.hpp"
#include "seamtrack/host/manifest.hpp"

namespace seamtrack::host {

class DetectorPool {
 public:
  // `first` is the cell's instance (active), made from `entry`; the pool adds workers - 1 more
  // instances (workers < 1: one per core). `first` must outlive the pool.
  static Result<DetectorPool> create(DetectorInstance& first, const ComponentEntry& entry,
                                     int workers);

  // detect(*scans[i]) for every i, spread over the workers; the results in the scans' order.
  // The calling thread is one of the workers (with `first`). A scan (by address) that an earlier
  // call detected goes to the same worker again, so that a detector which keeps per-scan state
  // between calls (a segmentation to re-measure) sees it; the others go to whichever worker is
  // free first, so that the workers finish together.
  std::vector<Result<Detection>> detect_all(const std::vector<const Scan*>& scans);

  [[nodiscard]] int workers() const { return static_cast<int>(extra_.size()) + 1; }
  // The worker that detected each scan of the last call (0 is the calling thread).
  [[nodiscard]] const std::vector<int>& last_assignment() const { return last_assignment_; }
  // The kernel thread id (gettid) each worker ran on in the last call (0 for a worker left idle).
  // The workers beyond the calling thread live as long as the pool: a detector's working memory
  // (tens of megabytes for a scan, kept per thread) stays mapped from call to call instead of
  // being faulted in afresh by a new thread every time; it goes when its thread ends (with the
  // pool, but for the calling thread's).
  [[nodiscard]] const std::vector<long>& last_threads() const { return last_threads_; }

  DetectorPool(DetectorPool&&) noexcept;
  DetectorPool& operator=(DetectorPool&&) noexcept;
  ~DetectorPool();

 private:
  struct Threads;
  explicit DetectorPool(DetectorInstance& first);
  DetectorInstance* first_;
  std::vector<std::unique_ptr<DetectorInstance>> extra_;
  std::unique_ptr<Threads> threads_;  // a thread per extra instance
  std::vector<long> last_threads_;
  // The worker of every scan detected so far (up to kOwnersKept; then those of the last call).
  std::map<const Scan*, int> owner_;
  std::vector<int> last_assignment_;
};

}  // namespace seamtrack::host
