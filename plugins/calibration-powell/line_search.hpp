// One-dimensional minimisation for Powell's method: bracketing of a minimum by golden-section
// expansion with parabolic extrapolation, then Brent's method inside the bracket (Press et al.,
// Numerical Recipes, 3rd ed., sections 10.1 and 10.3; Brent, "Algorithms for Minimization without
// Derivatives", 1973). Templates, so that the function call inlines in the DEV loop's caller.
//
// A function value that is not finite (a parameter set whose rays miss the laser plane) must be
// passed in as +infinity: it then only ever narrows the bracket, and the comparisons below never
// take a parabolic step through it.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

namespace seamtrack::powell {

inline constexpr double kGoldenRatio = 1.618033988749894848;  // (1 + sqrt(5)) / 2

// Three abscissae with `b` between `a` and `c` and f(b) no higher than f(a) and f(c): a minimum
// lies between a and c (unless the expansion gave up, see bracket_minimum).
struct Bracket {
  double a = 0, b = 0, c = 0;
  double fa = 0, fb = 0, fc = 0;
};

struct LineMinimum {
  double t = 0;  // abscissa of the lowest value found
  double f = 0;
};

// Brackets a minimum of f, starting from a (with f(a) = fa, known) and b = a + initial_step: walks
// downhill, each step the golden ratio longer than the last, jumping to the vertex of the parabola
// through the last three points when that is ahead (at most kMaxMagnification times the last step).
// Gives up after kMaxExpansions steps (f decreasing without bound), returning the last three points
// with fb the lowest value found.
template <class F>
Bracket bracket_minimum(F&& f, double a, double fa, double initial_step) {
  constexpr double kMaxMagnification = 100;
  constexpr int kMaxExpansions = 60;
  constexpr double kTiny = 1e-20;  // keeps the parabola's denominator off zero

  Bracket br{a, a + initial_step, 0, fa, 0, 0};
  br.fb = f(br.b);
  if (br.fb > br.fa) {  // walk from the higher to the lower of the two
    std::swap(br.a, br.b);
    std::swap(br.fa, br.fb);
  }
  br.c = br.b + kGoldenRatio * (br.b - br.a);
  br.fc = f(br.c);
  auto shift = [&br](double u, double fu) {
    br.a = br.b, br.fa = br.fb;
    br.b = br.c, br.fb = br.fc;
    br.c = u, br.fc = fu;
  };
  for (int expansion = 0; br.fb > br.fc && expansion < kMaxExpansions; ++expansion) {
    const double golden = br.c + kGoldenRatio * (br.c - br.b);
    // Vertex of the parabola through (a, fa), (b, fb), (c, fc).
    const double r = (br.b - br.a) * (br.fb - br.fc);
    const double q = (br.b - br.c) * (br.fb - br.fa);
    const double denominator = 2 * std::copysign(std::max(std::abs(q - r), kTiny), q - r);
    const double vertex = br.b - ((br.b - br.c) * q - (br.b - br.a) * r) / denominator;
    const double limit = br.c + kMaxMagnification * (br.c - br.b);

    if (!std::isfinite(vertex)) {
      shift(golden, f(golden));
    } else if ((br.b - vertex) * (vertex - br.c) > 0) {  // vertex between b and c
      const double fv = f(vertex);
      if (fv < br.fc) {  // the minimum is between b and c
        br.a = br.b, br.fa = br.fb;
        br.b = vertex, br.fb = fv;
        return br;
      }
      if (fv > br.fb) {  // ... between a and the vertex
        br.c = vertex, br.fc = fv;
        return br;
      }
      shift(golden, f(golden));                           // the parabola did not help
    } else if ((br.c - vertex) * (vertex - limit) > 0) {  // ahead of c, within the limit
      const double fv = f(vertex);
      shift(vertex, fv);
      if (fv < br.fb) {
        const double further = br.c + kGoldenRatio * (br.c - br.b);
        shift(further, f(further));
      }
    } else if ((vertex - limit) * (limit - br.c) >= 0) {  // beyond the limit: go to the limit
      shift(limit, f(limit));
    } else {  // behind: expand by the golden ratio
      shift(golden, f(golden));
    }
  }
  return br;
}

// Brent's method: the minimum inside a bracket to |t - t_min| <= relative_tolerance |t| +
// absolute_tolerance, by parabolic interpolation through the three best points where it behaves
// and golden-section steps where it does not. Returns the lowest point evaluated (never higher
// than br.fb).
template <class F>
LineMinimum brent_minimise(F&& f, const Bracket& br, double relative_tolerance,
                           double absolute_tolerance, int max_iterations = 100) {
  constexpr double kGoldenSection = 0.381966011250105152;  // 2 - golden ratio

  double low = std::min(br.a, br.c), high = std::max(br.a, br.c);
  // x: lowest so far; w: second lowest; v: the previous w.
  double x = br.b, w = br.b, v = br.b;
  double fx = br.fb, fw = br.fb, fv = br.fb;
  double step = 0;         // the step just taken
  double step_before = 0;  // the one before it: a parabolic step must be less than half of it
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const double middle = 0.5 * (low + high);
    const double tolerance = relative_tolerance * std::abs(x) + absolute_tolerance;
    if (std::abs(x - middle) <= 2 * tolerance - 0.5 * (high - low)) break;

    bool parabolic = false;
    if (std::abs(step_before) > tolerance) {
      // Parabola through x, w, v: its vertex is x + p / q.
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::abs(q);
      const double limit = step_before;
      step_before = step;
      // Written so that NaN (from an infinite f) fails every test.
      if (std::abs(p) < std::abs(0.5 * q * limit) && p > q * (low - x) && p < q * (high - x)) {
        step = p / q;
        const double u = x + step;
        if (u - low < 2 * tolerance || high - u < 2 * tolerance)
          step = std::copysign(tolerance, middle - x);
        parabolic = true;
      }
    }
    if (!parabolic) {  // golden section into the larger part
      step_before = (x >= middle ? low : high) - x;
      step = kGoldenSection * step_before;
    }
    const double u = std::abs(step) >= tolerance ? x + step : x + std::copysign(tolerance, step);
    const double fu = f(u);
    if (fu <= fx) {
      (u >= x ? low : high) = x;
      v = w, fv = fw;
      w = x, fw = fx;
      x = u, fx = fu;
    } else {
      (u < x ? low : high) = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw;
        w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  return {x, fx};
}

}  // namespace seamtrack::powell
