#include "seamtrack/host/detector_pool.hpp"

#include <algorithm>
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
  std::vector<std::optional<Result<Detection>>> slots(scans.size());
  const std::size_t workers = std::min(extra_.size() + 1, std::max<std::size_t>(scans.size(), 1));
  // Scan i always goes to worker i mod n, so that a detector which keeps something of a scan for
  // the next call (a segmentation to re-measure) sees the same scans every time.
  auto work = [&](DetectorInstance& detector, std::size_t w) {
    for (std::size_t i = w; i < scans.size(); i += workers) slots[i] = detector.detect(*scans[i]);
  };
  {
    std::vector<std::jthread> threads;
    for (std::size_t w = 1; w < workers; ++w)
      threads.emplace_back([&, w] { work(*extra_[w - 1], w); });
    work(*first_, 0);
  }  // joined
  std::vector<Result<Detection>> results;
  results.reserve(scans.size());
  for (auto& slot : slots) results.push_back(std::move(*slot));
  return results;
}

}  // namespace seamtrack::host
