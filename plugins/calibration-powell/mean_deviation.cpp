#include "mean_deviation.hpp"

#include <cmath>
#include <limits>

namespace seamtrack::powell {

MeanDeviation::MeanDeviation(const std::vector<ReferenceObservation>& observations,
                             const std::vector<Rejection>& rejected)
    : observations_(observations) {
  used_.reserve(observations.size());
  for (std::size_t i = 0; i < observations.size(); ++i)
    if (rejected.empty() || rejected[i] == Rejection::none) used_.push_back(i);
}

double MeanDeviation::operator()(const model::Parameters& p) const {
  if (used_.empty()) return std::numeric_limits<double>::quiet_NaN();
  const model::Triangulator triangulator(p);
  double sum = 0;
  for (std::size_t i : used_) {
    const ReferenceObservation& o = observations_[i];
    const Eigen::Vector3d sensor = triangulator.sensor_point(o.u_px, o.v_px);
    const Eigen::Vector3d user =
        triangulator.user_point(triangulator.base_point(o.flange_in_base, sensor));
    sum += (user - o.reference_mm).norm();
  }
  // A NaN sensor point (no intersection) makes the sum NaN.
  return std::isnan(sum) ? std::numeric_limits<double>::infinity() : sum / double(used_.size());
}

}  // namespace seamtrack::powell
