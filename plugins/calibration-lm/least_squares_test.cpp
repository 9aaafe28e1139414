// The least-squares problem's residuals and Jacobian, whose shared part is computed once per
// evaluation point (SharedChain), against the model's own templates: reference_deviation in
// Jets (residuals and Jacobian) and in doubles (residuals only), at three points, each
// evaluation through the shared part prepared for its point.
#include "least_squares.hpp"

#include <cmath>

#include <ceres/crs_matrix.h>
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "synthetic_plate.hpp"

namespace seamtrack::lm {
namespace {

using namespace model;
using Jet = ceres::Jet<double, kParamCount>;

struct Evaluated {
  std::vector<double> residuals;
  Eigen::MatrixXd jacobian;  // rows x free parameters, block units
};

Evaluated evaluate(LeastSquares& problem, bool with_jacobian = true) {
  ceres::Problem::EvaluateOptions options;
  options.apply_loss_function = false;
  Evaluated out;
  ceres::CRSMatrix crs;
  EXPECT_TRUE(problem.ceres().Evaluate(options, nullptr, &out.residuals, nullptr,
                                       with_jacobian ? &crs : nullptr));
  if (!with_jacobian) return out;
  out.jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k)
      out.jacobian(r, crs.cols[k]) = crs.values[k];
  return out;
}

TEST(LeastSquares, ResidualsAndJacobianAreTheModelsAtEveryPointEvaluated) {
  ConeCalibrationProblem problem;
  problem.observations =
      synthetic::observe_plate(synthetic::truth(), synthetic::calibration_poses());
  problem.start = synthetic::start();
  ASSERT_GT(problem.observations.size(), 100u);
  const std::vector<Rejection> none(problem.observations.size(), Rejection::none);
  const Units units = jacobi_units(problem, none, problem.start);
  LeastSquares ls(problem, none, problem.start, units, {.loss = Loss::none});
  ASSERT_EQ(ls.free().size(), kParamCount - 2);  // dU and dV held

  // The start, then a point between it and the truth: the second evaluation must see the block's
  // new values, not the shared part computed for the first.
  Parameters second = problem.start;
  for (std::size_t i = 0; i < kParamCount; ++i)
    if (!problem.fixed[i]) second[i] = 0.5 * (problem.start[i] + synthetic::truth()[i]);
  for (const Parameters& at : {problem.start, second}) {
    for (std::size_t i = 0; i < kParamCount; ++i) ls.block()[i] = at[i] / units[i];
    const Evaluated got = evaluate(ls);
    EXPECT_TRUE(ls.shares_chain_at_block(true));
    ASSERT_EQ(got.residuals.size(), 3 * problem.observations.size());
    ASSERT_EQ(got.jacobian.cols(), static_cast<Eigen::Index>(ls.free().size()));
    double worst_value = 0, worst_derivative = 0;
    for (std::size_t r = 0; r < problem.observations.size(); ++r) {
      const ReferenceObservation& o = problem.observations[r];
      std::array<Jet, kParamCount> p;
      for (std::size_t i = 0; i < kParamCount; ++i)
        p[i] = Jet(ls.block()[i], static_cast<int>(i)) * units[i];
      const Vec3<Jet> expected = reference_deviation(p.data(), o);
      for (int k = 0; k < 3; ++k) {
        const auto row = static_cast<Eigen::Index>(3 * r + std::size_t(k));
        worst_value =
            std::max(worst_value, std::abs(got.residuals[std::size_t(row)] - expected[k].a));
        for (std::size_t c = 0; c < ls.free().size(); ++c) {
          const double want = expected[k].v[static_cast<Eigen::Index>(ls.free()[c])];
          const double diff = std::abs(got.jacobian(row, static_cast<Eigen::Index>(c)) - want);
          worst_derivative = std::max(worst_derivative, diff / std::max(1.0, std::abs(want)));
        }
      }
    }
    EXPECT_LT(worst_value, 1e-11) << "mm";
    EXPECT_LT(worst_derivative, 1e-11);
    // And the point really moved: the deviations at the start are large.
    double largest = 0;
    for (double v : got.residuals) largest = std::max(largest, std::abs(v));
    EXPECT_GT(largest, at == problem.start ? 0.5 : 0.05);
  }

  // Residuals only (the doubles), at the truth, where they vanish.
  for (std::size_t i = 0; i < kParamCount; ++i) ls.block()[i] = synthetic::truth()[i] / units[i];
  EXPECT_FALSE(ls.shares_chain_at_block(false));  // prepared for the last point, not this one
  const Evaluated residuals = evaluate(ls, false);
  EXPECT_TRUE(ls.shares_chain_at_block(false));
  ASSERT_EQ(residuals.residuals.size(), 3 * problem.observations.size());
  double worst = 0;
  for (std::size_t r = 0; r < problem.observations.size(); ++r) {
    Parameters p;
    for (std::size_t i = 0; i < kParamCount; ++i) p[i] = ls.block()[i] * units[i];
    const Vec3<double> expected = reference_deviation(p.data(), problem.observations[r]);
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs(residuals.residuals[3 * r + std::size_t(k)] - expected[k]));
  }
  EXPECT_LT(worst, 1e-11) << "mm";
}

}  // namespace
}  // namespace seamtrack::lm
