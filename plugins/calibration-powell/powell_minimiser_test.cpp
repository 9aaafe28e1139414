// Powell's method on functions whose minima are known.
#include "powell_minimiser.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Dense>

namespace seamtrack::powell {
namespace {

TEST(MinimisePowell, SolvesAnIllConditionedRotatedQuadratic) {
  // f = (x - m)' A (x - m) with eigenvalues from 1 to 1e4 on rotated axes.
  constexpr int n = 6;
  const Eigen::MatrixXd q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(Eigen::MatrixXd::Random(n, n)).householderQ();
  Eigen::VectorXd eigenvalues(n);
  eigenvalues << 1, 10, 100, 1e3, 3e3, 1e4;
  const Eigen::MatrixXd a = q * eigenvalues.asDiagonal() * q.transpose();
  Eigen::VectorXd minimum(n);
  minimum << 1, -2, 3, -4, 5, -6;
  const Objective f = [&](const Eigen::VectorXd& x) {
    return (x - minimum).dot(a * (x - minimum));
  };

  const PowellResult r = minimise_powell(
      f, Eigen::VectorXd::Zero(n),
      {.relative_tolerance = 1e-12, .absolute_tolerance = 1e-20, .line_tolerance = 1e-8});
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.x - minimum).norm(), 1e-5);
  EXPECT_LT(r.f, 1e-9);
  // Conjugate directions: a handful of sweeps, where coordinate descent would need hundreds.
  EXPECT_LE(r.iterations, 30);
}

TEST(MinimisePowell, FollowsTheRosenbrockValley) {
  const Objective f = [](const Eigen::VectorXd& x) {
    return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
  };
  const PowellResult r = minimise_powell(
      f, Eigen::Vector2d(-1.2, 1),
      {.relative_tolerance = 1e-14, .absolute_tolerance = 1e-20, .line_tolerance = 1e-8});
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x[0], 1, 1e-4);
  EXPECT_NEAR(r.x[1], 1, 1e-4);
}

TEST(MinimisePowell, StaysWhereTheFunctionIsDefined) {
  // Undefined (+inf, or NaN) left of x = 0.5: the minimum at (1, 2) is reached from the right.
  const Objective f = [](const Eigen::VectorXd& x) {
    if (x[0] < 0.5)
      return x[1] > 0 ? std::numeric_limits<double>::quiet_NaN()
                      : std::numeric_limits<double>::infinity();
    return std::pow(x[0] - 1, 2) + std::pow(x[1] - 2, 2);
  };
  const PowellResult r = minimise_powell(f, Eigen::Vector2d(4, -3), {});
  EXPECT_NEAR(r.x[0], 1, 1e-3);
  EXPECT_NEAR(r.x[1], 2, 1e-3);
  EXPECT_TRUE(std::isfinite(r.f));
}

TEST(MinimisePowell, StopsAtTheIterationLimit) {
  const Objective f = [](const Eigen::VectorXd& x) {
    return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
  };
  const PowellResult r =
      minimise_powell(f, Eigen::Vector2d(-1.2, 1), {.max_iterations = 2, .relative_tolerance = 0});
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_LT(r.f, f(Eigen::Vector2d(-1.2, 1)));
  EXPECT_GT(r.evaluations, 4);
}

}  // namespace
}  // namespace seamtrack::powell
