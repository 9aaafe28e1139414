#include "seamtrack/host/detector_pool.hpp"

#include <algorithm>
#include <atomic>
#include <optional>
#include <thread>

#include <fmt/format.h>

namespace seamtrack::host {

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
  std::atomic<std::size_t> next{0};
  auto work = [&](DetectorInstance& detector, std::size_t w) {
    for (std::size_t i : known[w]) {
      slots[i] = detector.detect(*scans[i]);
      assignment[i] = static_cast<int>(w);
    }
    for (std::size_t k = next++; k < open.size(); k = next++) {
      slots[open[k]] = detector.detect(*scans[open[k]]);
      assignment[open[k]] = static_cast<int>(w);
    }
  };
  {
    std::vector<std::jthread> threads;
    for (std::size_t w = 1; w < workers; ++w)
      threads.emplace_back([&, w] { work(*extra_[w - 1], w); });
    work(*first_, 0);
  }  // joined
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
