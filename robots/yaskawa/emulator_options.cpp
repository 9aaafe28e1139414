#include "emulator_options.hpp"

#include <arpa/inet.h>

#include <cmath>

#include <fmt/format.h>

namespace seamtrack::yaskawa {

Status EmulatorOptions::validate() const {
  std::vector<std::string> problems;
  const auto require = [&](bool ok, std::string_view field, const auto& value,
                           std::string_view rule) {
    if (!ok) problems.push_back(fmt::format("{} = {}: {}", field, value, rule));
  };
  in_addr parsed{};
  require(inet_pton(AF_INET, bind_address.c_str(), &parsed) == 1, "bind_address",
          fmt::format("\"{}\"", bind_address), "must be an IPv4 address such as 127.0.0.1");
  constexpr double kMaxDelayMs = 10000;
  require(reply_delay_min_ms >= 0 && reply_delay_min_ms <= kMaxDelayMs, "reply_delay_min_ms",
          reply_delay_min_ms, "must be in [0, 10000]");
  require(reply_delay_max_ms >= reply_delay_min_ms && reply_delay_max_ms <= kMaxDelayMs,
          "reply_delay_max_ms", reply_delay_max_ms,
          fmt::format("must be in [reply_delay_min_ms ({}), 10000]", reply_delay_min_ms));
  require(packet_loss >= 0 && packet_loss <= 1, "packet_loss", packet_loss, "must be in [0, 1]");
  require(busy_fraction >= 0 && busy_fraction <= 1, "busy_fraction", busy_fraction,
          "must be in [0, 1]");
  require(position_reply_size == 44 || position_reply_size == 52, "position_reply_size",
          position_reply_size, "must be 44 (6 axes) or 52 (8 axes)");
  require(std::isfinite(full_joint_speed_mm_s) && full_joint_speed_mm_s > 0,
          "full_joint_speed_mm_s", full_joint_speed_mm_s, "must be > 0");
  require(shift_variable >= -1 && shift_variable <= 127, "shift_variable", shift_variable,
          "must be a P variable, 0-127, or -1 for none");
  require(std::isfinite(station_pulses_per_deg) && station_pulses_per_deg > 0,
          "station_pulses_per_deg", station_pulses_per_deg, "must be > 0");
  require(std::isfinite(station_full_speed_deg_s) && station_full_speed_deg_s > 0,
          "station_full_speed_deg_s", station_full_speed_deg_s, "must be > 0");
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const EmulatedJob& job = jobs[i];
    require(!job.name.empty() && job.name.size() <= 32 && job.name.find('\0') == std::string::npos,
            fmt::format("jobs[{}].name", i), fmt::format("\"{}\"", job.name),
            "must be 1-32 bytes without NUL");
    for (std::size_t j = 0; j < i; ++j)
      require(jobs[j].name != job.name, fmt::format("jobs[{}].name", i),
              fmt::format("\"{}\"", job.name), fmt::format("must differ from jobs[{}]'s", j));
    require(std::isfinite(job.duration_s) && job.duration_s >= 0,
            fmt::format("jobs[{}].duration_s", i), job.duration_s, "must be >= 0");
  }
  if (problems.empty()) return {};
  return make_error(ErrorCode::invalid_argument, fmt::format("{}", fmt::join(problems, "; ")),
                    "EmulatorOptions");
}

}  // namespace seamtrack::yaskawa
