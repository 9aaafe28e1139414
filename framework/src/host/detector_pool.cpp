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
  std::vector<std::optional<Result<Detection>>> slots(scans.size());
  std::atomic<std::size_t> next{0};
  auto work = [&](DetectorInstance& detector) {
    for (std::size_t i = next++; i < scans.size(); i = next++)
      slots[i] = detector.detect(*scans[i]);
  };
  {
    std::vector<std::jthread> threads;
    const std::size_t helpers = std::min(extra_.size(), scans.empty() ? 0 : scans.size() - 1);
    for (std::size_t w = 0; w < helpers; ++w) threads.emplace_back([&, w] { work(*extra_[w]); });
    work(*first_);
  }  // joined
  std::vector<Result<Detection>> results;
  results.reserve(scans.size());
  for (auto& slot : slots) results.push_back(std::move(*slot));
  return results;
}

}  // namespace seamtrack::host
