#include "powell_minimiser.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "line_search.hpp"

namespace seamtrack::powell {

namespace {

double square(double x) {
  return x * x;
}

// The state of one run: the current point, and the buffers that keep the evaluations free of
// allocations.
class Run {
 public:
  Run(const Objective& f, const Eigen::VectorXd& x0, const PowellOptions& options)
      : f_(f), options_(options), x_(x0), trial_(x0.size()) {
    fx_ = evaluate(x_);
  }

  // Minimises along `direction` from the current point, moves there and scales `direction` to the
  // displacement taken. Returns the new f.
  double minimise_along(Eigen::VectorXd& direction) {
    auto along = [&](double t) {
      trial_ = x_ + t * direction;
      return evaluate(trial_);
    };
    const Bracket bracket = bracket_minimum(along, 0.0, fx_, 1.0);
    const LineMinimum minimum =
        brent_minimise(along, bracket, options_.line_tolerance, options_.line_absolute_tolerance);
    if (minimum.f < fx_) {  // keeps x and fx consistent when nothing lower was found
      direction *= minimum.t;
      x_ += direction;
      fx_ = minimum.f;
    } else {
      direction.setZero();
    }
    return fx_;
  }

  double evaluate(const Eigen::VectorXd& x) {
    ++evaluations_;
    const double value = f_(x);
    return std::isnan(value) ? std::numeric_limits<double>::infinity() : value;
  }

  [[nodiscard]] const Eigen::VectorXd& x() const { return x_; }
  [[nodiscard]] double fx() const { return fx_; }
  [[nodiscard]] int evaluations() const { return evaluations_; }

 private:
  const Objective& f_;
  const PowellOptions& options_;
  Eigen::VectorXd x_, trial_;
  double fx_ = 0;
  int evaluations_ = 0;
};

}  // namespace

PowellResult minimise_powell(const Objective& f, const Eigen::VectorXd& x0,
                             const PowellOptions& options) {
  const Eigen::Index n = x0.size();
  Run run(f, x0, options);
  Eigen::MatrixXd directions = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd direction(n), sweep_start(n), extrapolated(n);
  PowellResult result;
  for (result.iterations = 1; result.iterations <= options.max_iterations; ++result.iterations) {
    sweep_start = run.x();
    const double f_start = run.fx();
    double largest_decrease = 0;
    Eigen::Index largest = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double before = run.fx();
      direction = directions.col(i);
      run.minimise_along(direction);
      if (before - run.fx() > largest_decrease) {
        largest_decrease = before - run.fx();
        largest = i;
      }
    }
    const double f_end = run.fx();
    if (2 * (f_start - f_end) <=
        options.relative_tolerance * (std::abs(f_start) + std::abs(f_end)) +
            options.absolute_tolerance) {
      result.converged = true;
      break;
    }
    // The sweep's net displacement, and f one more such displacement further on.
    direction = run.x() - sweep_start;
    extrapolated = run.x() + direction;
    const double f_extrapolated = run.evaluate(extrapolated);
    if (f_extrapolated >= f_start) continue;  // the old directions still serve
    // Powell's test: keep the old set if the decrease did not come mostly from one direction, or
    // if f curves strongly along the new one.
    const double test =
        2 * (f_start - 2 * f_end + f_extrapolated) * square(f_start - f_end - largest_decrease) -
        largest_decrease * square(f_start - f_extrapolated);
    if (test >= 0) continue;
    run.minimise_along(direction);
    if (direction.squaredNorm() == 0) continue;  // no displacement: it would make the set singular
    directions.col(largest) = directions.col(n - 1);
    directions.col(n - 1) = direction;
  }
  result.iterations = std::min(result.iterations, options.max_iterations);
  result.x = run.x();
  result.f = run.fx();
  result.evaluations = run.evaluations();
  return result;
}

}  // namespace seamtrack::powell
