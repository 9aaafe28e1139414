// The cone-plate calibration as a Ceres least-squares problem: one residual block of 3 per
// observation in use (its deviation, measured minus reference, in mm, through the robust loss), one
// block of Gaussian priors, and one parameter block holding the 24 parameters in scaled units.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>
#include <vector>

#include <memory>

#include <ceres/problem.h>
#include <Eigen/Core>

#include "seamtrack/model.hpp"
#include "seamtrack/problems/cone_calibration.hpp"

namespace seamtrack::lm {

enum class Loss { huber, cauchy, none };

// How the residuals are weighted.
struct Weighting {
  Loss loss = Loss::huber;
  double loss_scale_mm = 0.1;  // where the loss turns from quadratic to robust, on the 3D distance
  // The standard deviation of a deviation's components that the priors are weighed against: a
  // prior residual is noise_mm * (x - start) / sigma, so that the sum of squares is the negative
  // log-likelihood of data and priors times noise_mm squared.
  double noise_mm = 0.05;
};

// The parameter block holds value[i] / units[i]. Ceres' parameter tolerance and its covariance's
// rank truncation work on the block's values, and the raw parameters span 13 orders of magnitude
// in effect (k2 per px^4 against mm), so the block is expressed in units of equal effect.
using Units = model::Parameters;

class LeastSquares {
 public:
  // Rows with rejected[i] != none are left out; `at` is the initial value of the parameters.
  LeastSquares(const ConeCalibrationProblem& problem, const std::vector<Rejection>& rejected,
               const model::Parameters& at, const Units& units, const Weighting& weighting);
  ~LeastSquares();
  LeastSquares(const LeastSquares&) = delete;
  LeastSquares& operator=(const LeastSquares&) = delete;

  ceres::Problem& ceres() { return problem_; }
  double* block() { return block_.data(); }
  [[nodiscard]] const Units& units() const { return units_; }
  [[nodiscard]] model::Parameters parameters() const;
  // The indices of the free parameters, in the order of the Jacobian's columns.
  [[nodiscard]] const std::vector<std::size_t>& free() const { return free_; }
  [[nodiscard]] std::size_t observations_used() const { return used_; }

  // The Jacobian at the current block with respect to the free parameters (in block units), dense,
  // with the priors' rows last. With apply_loss, the rows are those Ceres solves with.
  [[nodiscard]] Eigen::MatrixXd jacobian(bool apply_loss, int threads = 1);

  // Whether the residuals' shared part was prepared for the block's current values (in Jets too
  // when `jets`): the last evaluation used it rather than each residual's full chain.
  [[nodiscard]] bool shares_chain_at_block(bool jets) const;

 private:
  std::array<double, model::kParamCount> block_{};
  Units units_;
  std::vector<std::size_t> free_;
  std::size_t used_ = 0;
  // What every observation's residual shares (the trigonometry and rotations of the intrinsics,
  // hand-eye and user frame), computed once per evaluation point, in doubles and in Ceres' Jets;
  // the residual blocks read it. Declared before the problem, which is given it.
  std::unique_ptr<class SharedChain> shared_;
  ceres::Problem problem_;
};

// Units in which every free parameter's Jacobian column at `at` has unit norm (1 for fixed
// parameters and for those without effect): the Jacobi scaling, computed once, from every 8th
// row in use (a scaling needs the columns' sizes, not their exact norms; all rows cost a fifth of
// a solve).
Units jacobi_units(const ConeCalibrationProblem& problem, const std::vector<Rejection>& rejected,
                   const model::Parameters& at);

}  // namespace seamtrack::lm
