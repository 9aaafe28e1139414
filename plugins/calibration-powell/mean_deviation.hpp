// DEV (paper eq. 12) for the optimiser's inner loop: the same value as mean_deviation_mm of
// cone_calibration.hpp (to rounding), but through model::Triangulator, which computes the
// trigonometry and the rotations once per parameter set instead of once per observation, and with
// no allocation per call.
#pragma once

#include <cstddef>
#include <vector>

#include "seamtrack/model.hpp"
#include "seamtrack/problems/cone_calibration.hpp"

namespace seamtrack::powell {

class MeanDeviation {
 public:
  // Over the observations not rejected (all when `rejected` is empty). Keeps a reference to
  // `observations`, which must outlive it.
  MeanDeviation(const std::vector<ReferenceObservation>& observations,
                const std::vector<Rejection>& rejected = {});

  // DEV in mm; +infinity when an observation's viewing ray misses the laser plane.
  [[nodiscard]] double operator()(const model::Parameters& p) const;
  [[nodiscard]] std::size_t used() const { return used_.size(); }

 private:
  const std::vector<ReferenceObservation>& observations_;
  std::vector<std::size_t> used_;
};

}  // namespace seamtrack::powell
