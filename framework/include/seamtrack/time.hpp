// Every time in seamtrack is CLOCK_MONOTONIC in nanoseconds: GPIO edge events, camera triggers and
// robot pose samples are all stamped on that clock, so they can be compared without conversion.
#pragma once

#include <chrono>
#include <compare>
#include <cstdint>

namespace seamtrack {

using Duration = std::chrono::nanoseconds;

class Timestamp {
 public:
  constexpr Timestamp() = default;
  static constexpr Timestamp from_ns(std::int64_t ns) { return Timestamp(ns); }
  // The current CLOCK_MONOTONIC time.
  static Timestamp now() noexcept;

  [[nodiscard]] constexpr std::int64_t ns() const { return ns_; }
  [[nodiscard]] constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }

  constexpr auto operator<=>(const Timestamp&) const = default;
  constexpr Timestamp operator+(Duration d) const { return Timestamp(ns_ + d.count()); }
  constexpr Timestamp operator-(Duration d) const { return Timestamp(ns_ - d.count()); }
  constexpr Duration operator-(Timestamp other) const { return Duration(ns_ - other.ns_); }
  constexpr Timestamp& operator+=(Duration d) {
    ns_ += d.count();
    return *this;
  }

 private:
  constexpr explicit Timestamp(std::int64_t ns) : ns_(ns) {}
  std::int64_t ns_ = 0;
};

}  // namespace seamtrack
