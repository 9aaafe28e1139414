#include "simulated_axis.hpp"

#include <cmath>

#include <fmt/format.h>

#include "seamtrack/options.hpp"

namespace seamtrack::sim {

Status SimulatedAxisOptions::validate() const {
  OptionChecker check("SimulatedAxisOptions");
  check.positive("max_speed_deg_s", max_speed_deg_s);
  check.non_negative("repeatability_deg", repeatability_deg);
  return check.status();
}

SimulatedAxis::SimulatedAxis(const SimulatedAxisOptions& options, Timestamp now)
    : options_(options), t0_(now), t1_(now), rng_(options.seed ^ 0x61786973ULL) {}

Status SimulatedAxis::move(double target_deg, double speed_deg_s, Timestamp now) {
  if (!std::isfinite(target_deg))
    return make_error(ErrorCode::invalid_argument, "the axis target is not finite");
  if (!(speed_deg_s > 0) || speed_deg_s > options_.max_speed_deg_s)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("axis speed {} deg/s is outside (0, {}] deg/s", speed_deg_s,
                                  options_.max_speed_deg_s));
  if (is_moving(now))
    return make_error(ErrorCode::invalid_state,
                      "an axis move is still running; wait until it ends, or stop the axis");
  start_deg_ = true_at(now);
  target_deg_ = target_deg;
  t0_ = now;
  t1_ = now + Duration(std::llround(std::abs(target_deg_ - start_deg_) / speed_deg_s * 1e9));
  return {};
}

void SimulatedAxis::stop(Timestamp now) {
  start_deg_ = target_deg_ = true_at(now);
  t0_ = t1_ = now;
}

double SimulatedAxis::true_at(Timestamp t) const {
  if (t >= t1_) return target_deg_;
  if (t <= t0_) return start_deg_;
  const double s = double((t - t0_).count()) / double((t1_ - t0_).count());
  return start_deg_ + s * (target_deg_ - start_deg_);
}

double SimulatedAxis::measured_at(Timestamp t) {
  const double truth = true_at(t);
  if (options_.repeatability_deg <= 0) return truth;
  return truth + std::normal_distribution<double>(0, options_.repeatability_deg)(rng_);
}

}  // namespace seamtrack::sim
