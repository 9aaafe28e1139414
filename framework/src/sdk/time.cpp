#include "seamtrack/time.hpp"

#include <ctime>

namespace seamtrack {

Timestamp Timestamp::now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

}  // namespace seamtrack
