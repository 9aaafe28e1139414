// Collecting GeometryProblems with messages in one style: "must be > 0, got -4".
#pragma once

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "seamtrack/error.hpp"
#include "seamtrack/world/scene.hpp"

namespace seamtrack::world::detail {

inline double to_degrees(double rad) {
  return rad * 180.0 / std::numbers::pi;
}
inline double to_radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}

class Problems {
 public:
  void add(std::string key, std::string message) {
    list_.push_back({std::move(key), std::move(message)});
  }
  void positive(const std::string& key, double v) {
    if (!(v > 0)) add(key, fmt::format("must be > 0, got {:g}", v));
  }
  void non_negative(const std::string& key, double v) {
    if (!(v >= 0)) add(key, fmt::format("must be >= 0, got {:g}", v));
  }
  void finite(const std::string& key, double v) {
    if (!std::isfinite(v)) add(key, fmt::format("must be a finite number, got {:g}", v));
  }
  // An angle kept in radians, reported in degrees as in the files.
  void angle_between(const std::string& key, double rad, double lo_deg, double hi_deg) {
    const double deg = to_degrees(rad);
    if (!(deg > lo_deg && deg < hi_deg))
      add(key, fmt::format("must be between {:g} and {:g} deg (exclusive), got {:g}", lo_deg,
                           hi_deg, deg));
  }
  [[nodiscard]] bool empty() const { return list_.empty(); }
  std::vector<GeometryProblem>& list() { return list_; }

 private:
  std::vector<GeometryProblem> list_;
};

// Makes every pass's `up` unit length (after scan_problems() found none zero).
inline void normalise_up(std::vector<ScanPass>& passes) {
  for (ScanPass& pass : passes) pass.up.normalize();
}

// ok, or "<what>: key: message; key: message".
inline Status to_status(std::string_view what, const std::vector<GeometryProblem>& problems) {
  if (problems.empty()) return {};
  std::string message = fmt::format("{}: ", what);
  for (std::size_t i = 0; i < problems.size(); ++i)
    message += fmt::format("{}{}: {}", i ? "; " : "", problems[i].key, problems[i].message);
  return make_error(ErrorCode::invalid_argument, std::move(message));
}

}  // namespace seamtrack::world::detail
