// Powell's conjugate-direction method (Powell 1964; Press et al., Numerical Recipes, 3rd ed.,
// section 10.7): minimises a function of n variables without derivatives by line minimisations
// along a set of directions, starting from the coordinate axes. After each sweep the net
// displacement becomes a new direction, replacing the direction along which the function decreased
// most (that one is the likeliest to be nearly parallel to the new one), unless the test of
// Powell's rule says the set would lose its independence or the old set is still good.
#pragma once

#include <functional>

#include <Eigen/Core>

namespace seamtrack::powell {

struct PowellOptions {
  int max_iterations = 200;  // sweeps over the direction set
  // A run ends when a sweep lowers f by less than this fraction: 2 (f0 - f1) <= relative
  // (|f0| + |f1|) + absolute.
  double relative_tolerance = 2e-5;
  double absolute_tolerance = 1e-12;
  // Brent's tolerance on the abscissa along a direction, relative, plus an absolute floor (the
  // variables are scaled, so 1 is a meaningful step in each).
  double line_tolerance = 1e-4;
  double line_absolute_tolerance = 1e-10;
};

struct PowellResult {
  Eigen::VectorXd x;   // the lowest point found
  double f = 0;        // f(x)
  int iterations = 0;  // sweeps done
  int evaluations = 0;
  bool converged = false;  // met the tolerance (else ran out of iterations)
};

// f may return +infinity (or NaN, read as +infinity) where it is undefined; f(x0) must be finite.
using Objective = std::function<double(const Eigen::VectorXd&)>;

PowellResult minimise_powell(const Objective& f, const Eigen::VectorXd& x0,
                             const PowellOptions& options);

}  // namespace seamtrack::powell
