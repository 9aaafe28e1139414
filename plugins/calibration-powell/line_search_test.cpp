// Bracketing and Brent's method on functions whose minima are known.
#include "line_search.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace seamtrack::powell {
namespace {

// f wrapped to count its calls.
template <class F>
struct Counted {
  F f;
  int calls = 0;
  double operator()(double t) {
    ++calls;
    return f(t);
  }
};
template <class F>
Counted<F> counted(F f) {
  return Counted<F>{f};
}

void expect_valid_bracket(const Bracket& br) {
  EXPECT_GT((br.b - br.a) * (br.c - br.b), 0) << "b is not between a and c";
  EXPECT_LE(br.fb, br.fa);
  EXPECT_LE(br.fb, br.fc);
}

TEST(BracketMinimum, EnclosesAMinimumAhead) {
  auto f = [](double t) { return (t - 3) * (t - 3); };
  const Bracket br = bracket_minimum(f, 0.0, f(0.0), 1.0);
  expect_valid_bracket(br);
  EXPECT_LT(std::min(br.a, br.c), 3.0);
  EXPECT_GT(std::max(br.a, br.c), 3.0);
}

TEST(BracketMinimum, TurnsRoundForAMinimumBehind) {
  auto f = [](double t) { return (t + 2) * (t + 2); };
  const Bracket br = bracket_minimum(f, 0.0, f(0.0), 1.0);
  expect_valid_bracket(br);
  EXPECT_LT(std::min(br.a, br.c), -2.0);
  EXPECT_GT(std::max(br.a, br.c), -2.0);
}

TEST(BracketMinimum, ReachesAFarMinimumInFewSteps) {
  // Golden expansion alone would need about 15 steps to reach 1000; the parabolic jump needs few.
  auto f = counted([](double t) { return std::abs(t - 1000) + 1e-3 * (t - 1000) * (t - 1000); });
  const Bracket br = bracket_minimum(f, 0.0, f.f(0.0), 1.0);
  expect_valid_bracket(br);
  EXPECT_LT(std::min(br.a, br.c), 1000.0);
  EXPECT_GT(std::max(br.a, br.c), 1000.0);
  EXPECT_LE(f.calls, 12);
}

TEST(BracketMinimum, StopsAtInfiniteValues) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto f = [](double t) { return t < 0.5 ? (t - 0.3) * (t - 0.3) : kInf; };
  const Bracket br = bracket_minimum(f, 0.0, f(0.0), 1.0);
  expect_valid_bracket(br);
  EXPECT_TRUE(std::isfinite(br.fb));
}

TEST(BrentMinimise, FindsTheVertexOfAParabolaInOneStep) {
  auto f = counted([](double t) { return 2 * (t - 3) * (t - 3) + 1; });
  const LineMinimum m = brent_minimise(f, {0, 1, 5, 19, 9, 9}, 1e-8, 1e-12);
  EXPECT_NEAR(m.t, 3, 1e-7);
  EXPECT_DOUBLE_EQ(m.f, 1);
  EXPECT_LE(f.calls, 8);
}

TEST(BrentMinimise, FindsPiAsTheMinimumOfCosine) {
  auto f = counted([](double t) { return std::cos(t); });
  const LineMinimum m =
      brent_minimise(f, {2, 3, 4.5, std::cos(2.0), std::cos(3.0), std::cos(4.5)}, 1e-8, 1e-12);
  EXPECT_NEAR(m.t, std::numbers::pi, 1e-7);
  EXPECT_NEAR(m.f, -1, 1e-14);
  EXPECT_LE(f.calls, 15);
}

TEST(BrentMinimise, HandlesAKinkedMinimum) {
  // |t - 0.7| has no parabola to fit: the golden-section steps must find it.
  auto f = [](double t) { return std::abs(t - 0.7); };
  const LineMinimum m = brent_minimise(f, {0, 0.5, 2, 0.7, 0.2, 1.3}, 1e-6, 1e-9);
  EXPECT_NEAR(m.t, 0.7, 1e-5);
}

TEST(BrentMinimise, IgnoresInfiniteValuesInsideTheBracket) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto f = [](double t) { return t < 0.5 ? (t - 0.3) * (t - 0.3) : kInf; };
  const LineMinimum m = brent_minimise(f, {1, 0, -1.618, kInf, 0.09, f(-1.618)}, 1e-8, 1e-12);
  EXPECT_NEAR(m.t, 0.3, 1e-7);
}

}  // namespace
}  // namespace seamtrack::powell
