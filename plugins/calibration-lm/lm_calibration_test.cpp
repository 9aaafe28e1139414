// The Levenberg-Marquardt calibration on the synthetic cone plate (synthetic_plate.hpp): solved
// from the datasheet, noise-free, with scatter on the reference points, with corrupted rows, with
// poor pose sets, with priors, and with an unreachable threshold.
#include "lm_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "synthetic_plate.hpp"

namespace seamtrack::lm {
namespace {

using namespace model;

const std::vector<ReferenceObservation>& exact_table() {
  static const std::vector<ReferenceObservation> table =
      synthetic::observe_plate(synthetic::truth(), synthetic::calibration_poses());
  return table;
}

// Every reference point moved by Gaussian scatter of `sigma_mm` per axis (plate and detection
// errors): the image points stay those of the true positions.
std::vector<ReferenceObservation> scattered_table(double sigma_mm, std::uint64_t seed) {
  std::vector<ReferenceObservation> table = exact_table();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> scatter(0, sigma_mm);
  for (ReferenceObservation& o : table)
    o.reference_mm += Eigen::Vector3d(scatter(rng), scatter(rng), scatter(rng));
  return table;
}

ConeCalibrationProblem make_problem(std::vector<ReferenceObservation> observations) {
  ConeCalibrationProblem problem;
  problem.observations = std::move(observations);
  problem.start = synthetic::start();
  return problem;
}

CalibrationOptions test_options() {
  CalibrationOptions options;
  options.threads = 1;  // the test machine's cores are shared
  return options;
}

// The distance between where the solution and the truth put each observation: what the
// calibration gets wrong about the measurement, free of the reference points' own errors.
struct PredictionError {
  double mean_mm = 0, max_mm = 0;
};
PredictionError prediction_error(const Parameters& solution,
                                 const std::vector<ReferenceObservation>& table) {
  const Parameters t = synthetic::truth();
  PredictionError e;
  for (const ReferenceObservation& o : table) {
    const double d = (user_point(solution.data(), o.flange_in_base, o.u_px, o.v_px) -
                      user_point(t.data(), o.flange_in_base, o.u_px, o.v_px))
                         .norm();
    e.mean_mm += d / double(table.size());
    e.max_mm = std::max(e.max_mm, d);
  }
  return e;
}

bool has_warning(const ConeCalibrationProblem& problem, std::string_view text) {
  return std::any_of(problem.warnings.begin(), problem.warnings.end(),
                     [&](const std::string& w) { return w.find(text) != std::string::npos; });
}

void print(const char* what, const ConeCalibrationProblem& problem, const Summary& summary) {
  const PredictionError e = prediction_error(problem.solution, problem.observations);
  std::printf(
      "%s: %zu rows, %s; DEV %.3g mm, prediction error mean %.2e max %.2e mm, %d "
      "evaluations, %zu warnings\n",
      what, problem.observations.size(), summary.brief_report().c_str(), problem.dev_mm, e.mean_mm,
      e.max_mm, problem.evaluations, problem.warnings.size());
  for (const std::string& w : problem.warnings) std::printf("  warning: %s\n", w.c_str());
}

// The scattered problem, solved once for the tests that read its outputs.
struct Solved {
  ConeCalibrationProblem problem;
  Summary summary;
};
const Solved& scattered_solved() {
  static const Solved solved = [] {
    Solved s{make_problem(scattered_table(0.02, 7)), {}};
    Result<Summary> summary = solve(s.problem, test_options());
    EXPECT_TRUE(summary.ok()) << summary.error().message;
    if (summary) s.summary = *summary;
    return s;
  }();
  return solved;
}

TEST(SyntheticPlate, IsExactForTheTruthAndSeenFromEveryPose) {
  const auto& table = exact_table();
  // All 21 x 16 points from each of the 15 poses.
  EXPECT_EQ(table.size(), 15u * 21 * 16);
  std::vector<int> per_scan(15, 0);
  for (const ReferenceObservation& o : table) ++per_scan.at(static_cast<std::size_t>(o.scan));
  for (int scan = 0; scan < 15; ++scan) EXPECT_EQ(per_scan[scan], 21 * 16) << "scan " << scan;
  EXPECT_LT(mean_deviation_mm(synthetic::truth(), table), 1e-9);
  EXPECT_GT(mean_deviation_mm(synthetic::start(), table), 1.0);
}

TEST(CalibrationOptions, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_TRUE(CalibrationOptions{}.validate().ok());
  const Status bad = CalibrationOptions{.loss_scale_mm = 0}.validate();
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("loss_scale_mm is 0"), std::string::npos);
  EXPECT_FALSE(CalibrationOptions{.threads = 0}.validate().ok());
  EXPECT_FALSE(CalibrationOptions{.max_correlation = 1.5}.validate().ok());
}

TEST(Loss, NamesRoundTripAndUnknownNamesAreRefused) {
  for (Loss loss : {Loss::huber, Loss::cauchy, Loss::none})
    EXPECT_EQ(loss_from_string(to_string(loss)), loss);
  EXPECT_FALSE(loss_from_string("tukey").has_value());
}

TEST(Validate, RefusesEmptyAllFixedAndNegativePriors) {
  ConeCalibrationProblem empty;
  EXPECT_FALSE(validate(empty).ok());
  ConeCalibrationProblem all_fixed = make_problem({exact_table().front()});
  all_fixed.fixed.fill(true);
  EXPECT_FALSE(validate(all_fixed).ok());
  ConeCalibrationProblem negative = make_problem({exact_table().front()});
  negative.prior_sigma[cu_px] = -1;
  const Status s = validate(negative);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("prior_sigma.cu_px is -1"), std::string::npos);
}

TEST(Solve, ReachesTheTruthsPredictionsFromTheDatasheetOnNoiseFreeData) {
  ConeCalibrationProblem problem = make_problem(exact_table());
  const Result<Summary> summary = solve(problem, test_options());
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  print("noise-free", problem, *summary);

  EXPECT_EQ(summary->termination, Termination::converged) << summary->message;
  EXPECT_LT(problem.dev_mm, 1e-4);
  EXPECT_LT(prediction_error(problem.solution, problem.observations).max_mm, 1e-3);
  EXPECT_GT(summary->iterations, 0);
  EXPECT_GT(summary->initial_cost, 1e3 * summary->final_cost);
  EXPECT_NE(summary->message.find("Ceres Solver Report"), std::string::npos);
  for (std::size_t i : {du_mm, dv_mm}) EXPECT_EQ(problem.solution[i], problem.start[i]);
  // The plate's pose is strongly observable and comes back to the truth.
  const Parameters t = synthetic::truth();
  for (std::size_t i = user_x_mm; i <= user_z_mm; ++i)
    EXPECT_NEAR(problem.solution[i], t[i], 0.01) << kParamNames[i];
  ASSERT_EQ(problem.residuals_mm.size(), problem.observations.size());
  EXPECT_EQ(std::count(problem.rejected.begin(), problem.rejected.end(), Rejection::none),
            static_cast<std::ptrdiff_t>(problem.observations.size()));
  // Two rotation axes: no pose-diversity warning.
  EXPECT_FALSE(has_warning(problem, "rotate about one axis"));
}

TEST(Solve, ScatteredReferencePointsGiveTheirScatterAsDevAndConverge) {
  const Solved& s = scattered_solved();
  print("0.02 mm scatter", s.problem, s.summary);
  EXPECT_EQ(s.summary.termination, Termination::converged) << s.summary.message;
  // The mean length of a 3D Gaussian vector of 0.02 mm per axis is 0.032 mm.
  EXPECT_GT(s.problem.dev_mm, 0.02);
  EXPECT_LT(s.problem.dev_mm, 0.04);
  EXPECT_LT(prediction_error(s.problem.solution, s.problem.observations).mean_mm, 0.01);
}

// A re-detection round: it starts from the last round's solution (a step or two instead of the
// whole way from the datasheet), and skips the covariance, which only the final solve needs.
TEST(Solve, StartsFromTheInitialPointAndSkipsTheAnalysisWhenAsked) {
  const Solved& first = scattered_solved();
  ConeCalibrationProblem again = make_problem(first.problem.observations);
  again.initial = first.problem.solution;
  (*again.initial)[du_mm] +=
      1.0;  // a fixed parameter keeps its start value, whatever `initial` says
  again.analyse = false;
  const Result<Summary> summary = solve(again, test_options());
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  print("warm start, no analysis", again, *summary);
  EXPECT_EQ(summary->termination, Termination::converged) << summary->message;
  EXPECT_LE(summary->iterations, 2);
  EXPECT_LT(summary->iterations, first.summary.iterations);
  EXPECT_NEAR(again.dev_mm, first.problem.dev_mm, 1e-6);
  EXPECT_EQ(again.solution[du_mm], again.start[du_mm]);
  EXPECT_TRUE(again.covariance.empty());
  EXPECT_TRUE(again.singular_values.empty());
  EXPECT_NE(summary->message.find("observability not analysed"), std::string::npos);
  EXPECT_FALSE(first.problem.covariance.empty());

  again.initial = first.problem.solution;
  (*again.initial)[f_mm] = std::numeric_limits<double>::quiet_NaN();
  const Status refused = validate(again);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("initial.f_mm is nan"), std::string::npos)
      << refused.error().message;
}

TEST(Solve, CovarianceIsSymmetricFiniteAndZeroForFixedParameters) {
  const ConeCalibrationProblem& p = scattered_solved().problem;
  constexpr std::size_t n = kParamCount;
  ASSERT_EQ(p.covariance.size(), n * n);
  double largest = 0;
  for (double c : p.covariance) largest = std::max(largest, std::abs(c));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      const double c = p.covariance[i * n + j];
      ASSERT_TRUE(std::isfinite(c));
      EXPECT_NEAR(c, p.covariance[j * n + i], 1e-9 * largest) << i << ", " << j;
      if (p.fixed[i] || p.fixed[j]) {
        EXPECT_EQ(c, 0.0) << kParamNames[i] << ", " << kParamNames[j];
      }
    }
    if (!p.fixed[i]) {
      EXPECT_GT(p.covariance[i * n + i], 0.0) << kParamNames[i];
    }
  }
  // The plate's position is known to a few micrometres from 5000 rows of 0.02 mm scatter (the
  // covariance in raw parameter units gives 1e-17 mm and less: truncated for the units' sake).
  for (std::size_t i = user_x_mm; i <= user_z_mm; ++i) {
    const double sd = std::sqrt(p.covariance[i * n + i]);
    std::printf("sd %s %.2e\n", std::string(kParamNames[i]).c_str(), sd);
    EXPECT_GT(sd, 1e-3) << kParamNames[i];
    EXPECT_LT(sd, 5e-3) << kParamNames[i];
  }
  ASSERT_EQ(p.singular_values.size(), n - 2);
  EXPECT_EQ(p.singular_values.front(), 1.0);
  EXPECT_TRUE(std::is_sorted(p.singular_values.rbegin(), p.singular_values.rend()));
  std::printf("smallest singular value %.2e; weakest:", p.singular_values.back());
  for (const auto& [name, w] : p.weakest_direction) std::printf(" %s %.2f", name.c_str(), w);
  std::printf("\n");
}

TEST(Solve, CauchyAndNoLossConvergeToTheSameScatter) {
  for (Loss loss : {Loss::cauchy, Loss::none}) {
    ConeCalibrationProblem problem = make_problem(scattered_table(0.02, 7));
    CalibrationOptions options = test_options();
    options.loss = loss;
    const Result<Summary> summary = solve(problem, options);
    ASSERT_TRUE(summary.ok()) << summary.error().message;
    EXPECT_EQ(summary->termination, Termination::converged) << to_string(loss);
    EXPECT_NEAR(problem.dev_mm, scattered_solved().problem.dev_mm, 1e-4) << to_string(loss);
  }
}

TEST(Solve, RejectsTheShiftedRowsByIndexAndSolvesWithoutThem) {
  // Every 20th row's reference point 0.5 mm off along X (a burr, a misdetected cone).
  std::vector<ReferenceObservation> table = scattered_table(0.02, 11);
  std::vector<bool> shifted(table.size(), false);
  for (std::size_t i = 3; i < table.size(); i += 20) {
    table[i].reference_mm.x() += 0.5;
    shifted[i] = true;
  }
  ConeCalibrationProblem problem = make_problem(std::move(table));
  const Result<Summary> summary = solve(problem, test_options());
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  print("5 % shifted by 0.5 mm", problem, *summary);

  EXPECT_EQ(summary->termination, Termination::converged) << summary->message;
  std::size_t missed = 0, wrongly = 0, corrupted = 0;
  for (std::size_t i = 0; i < shifted.size(); ++i) {
    corrupted += shifted[i];
    const bool out = problem.rejected[i] == Rejection::outlier;
    missed += shifted[i] && !out;
    wrongly += !shifted[i] && out;
  }
  std::printf("%zu shifted rows, %zu missed, %zu rejected wrongly\n", corrupted, missed, wrongly);
  EXPECT_EQ(missed, 0u);
  EXPECT_LE(wrongly, shifted.size() / 500);  // 0.2 %
  // Without them, DEV is that of the scatter alone; the rejected rows keep their residuals.
  EXPECT_LT(problem.dev_mm, 0.04);
  EXPECT_NEAR(problem.residuals_mm[3].x(), -0.5, 0.1);  // measured minus reference
  EXPECT_LT(prediction_error(problem.solution, problem.observations).mean_mm, 0.01);
}

TEST(Solve, WarnsThatPureTranslationsCannotSeparateHandEyeAndUserFrame) {
  const synthetic::PoseSet level_only{.depths_mm = {-40, 0, 40}, .tilts = {{0, 0}}};
  ConeCalibrationProblem problem =
      make_problem(synthetic::observe_plate(synthetic::truth(), level_only));
  const Result<Summary> summary = solve(problem, test_options());
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  print("pure translations", problem, *summary);

  EXPECT_TRUE(has_warning(problem, "the poses rotate about one axis only (or not at all)"));
  EXPECT_TRUE(has_warning(problem, "weak direction"));
  // Hand-eye and plate translations trade places along all three axes: three exact null
  // directions (about 1e-15), apart from the weak intrinsic ones (1e-8).
  const auto null = std::count_if(problem.singular_values.begin(), problem.singular_values.end(),
                                  [](double s) { return s < 1e-12; });
  EXPECT_EQ(null, 3);
  // One hand-eye and one user-frame translation, of equal weight (so in either order).
  ASSERT_EQ(problem.weakest_direction.size(), 2u);
  std::vector<std::string> frames;
  for (const auto& [name, weight] : problem.weakest_direction)
    frames.push_back(name.substr(0, name.find('_')));
  std::sort(frames.begin(), frames.end());
  EXPECT_EQ(frames, (std::vector<std::string>{"hand", "user"}));
  EXPECT_NEAR(std::abs(problem.weakest_direction[0].second),
              std::abs(problem.weakest_direction[1].second), 0.05);
}

TEST(Solve, WarnsAboutRotationsAboutOneAxisOnly) {
  const synthetic::PoseSet about_x{.depths_mm = {-40, 0, 40}, .tilts = {{0, 0}, {10, 0}, {-10, 0}}};
  ConeCalibrationProblem problem =
      make_problem(synthetic::observe_plate(synthetic::truth(), about_x));
  const Result<Summary> summary = solve(problem, test_options());
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_TRUE(has_warning(problem, "the poses rotate about one axis only"));
}

TEST(Solve, ATinyThresholdGivesNoConvergenceAndTheServiceWarning) {
  ConeCalibrationProblem problem = make_problem(scattered_table(0.02, 7));
  problem.dev_threshold_mm = 0.001;
  const Result<Summary> summary = solve(problem, test_options());
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->termination, Termination::no_convergence);
  EXPECT_FALSE(summary->usable());
  EXPECT_NEAR(problem.dev_mm, scattered_solved().problem.dev_mm, 1e-6);
  const std::string expected = fmt::format("DEV {:.3f} mm above the 0.001 mm threshold: {}",
                                           problem.dev_mm, kServiceWarning);
  EXPECT_TRUE(has_warning(problem, expected)) << expected;
  EXPECT_NE(summary->message.find("above the 0.001 mm threshold"), std::string::npos);
}

TEST(Solve, RunningOutOfIterationsIsNoConvergenceWithTheServiceWarning) {
  ConeCalibrationProblem problem = make_problem(scattered_table(0.02, 7));
  problem.max_iterations = 1;
  const Result<Summary> summary = solve(problem, test_options());
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  print("one iteration", problem, *summary);
  EXPECT_EQ(summary->termination, Termination::no_convergence);
  EXPECT_TRUE(has_warning(problem, "below the 0.100 mm threshold but no convergence"));
  EXPECT_TRUE(has_warning(problem, kServiceWarning));
}

TEST(Solve, APriorHoldsAWeakParameterNearItsStart) {
  // cv_px leads the weakest direction: without a prior its standard deviation is large, with a
  // tight one the solution stays at the datasheet's 512 px (the truth is 504) and its standard
  // deviation is the prior's.
  ConeCalibrationProblem problem = make_problem(scattered_table(0.02, 7));
  problem.prior_sigma[cv_px] = 0.05;
  const Result<Summary> summary = solve(problem, test_options());
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  print("prior on cv", problem, *summary);

  constexpr std::size_t n = kParamCount;
  const double free_sd = std::sqrt(scattered_solved().problem.covariance[cv_px * n + cv_px]);
  const double prior_sd = std::sqrt(problem.covariance[cv_px * n + cv_px]);
  std::printf("cv_px: %.3f px (sd %.3g) without the prior, %.3f px (sd %.3g) with it\n",
              scattered_solved().problem.solution[cv_px], free_sd, problem.solution[cv_px],
              prior_sd);
  EXPECT_EQ(summary->termination, Termination::converged) << summary->message;
  EXPECT_NEAR(problem.solution[cv_px], 512, 0.1);
  EXPECT_LE(prior_sd, 0.05);
  EXPECT_GT(free_sd, 10 * prior_sd);
  EXPECT_LT(problem.dev_mm, 0.04);
}

// The covariance against one computed here independently: s^2 (J^T J)^-1 with a central-difference
// Jacobian, on a problem without weak directions (the intrinsics fixed at the truth).
TEST(Solve, CovarianceIsTheResidualVarianceTimesTheInverseNormalMatrix) {
  ConeCalibrationProblem problem = make_problem(scattered_table(0.02, 5));
  const Parameters t = synthetic::truth();
  for (std::size_t i = 0; i < kIntrinsicCount; ++i) {
    problem.start[i] = t[i];
    problem.fixed[i] = true;
  }
  CalibrationOptions options = test_options();
  options.loss = Loss::none;
  const Result<Summary> summary = solve(problem, options);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  ASSERT_EQ(problem.covariance.size(), kParamCount * kParamCount);

  constexpr int m = 12;  // hand-eye and user frame
  const std::size_t rows = problem.observations.size();
  Eigen::MatrixXd j(3 * rows, m);
  double squares = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    const ReferenceObservation& o = problem.observations[r];
    squares += reference_deviation(problem.solution.data(), o).squaredNorm();
    for (int k = 0; k < m; ++k) {
      constexpr double h = 1e-5;
      Parameters plus = problem.solution, minus = problem.solution;
      plus[kHandEyeOffset + k] += h;
      minus[kHandEyeOffset + k] -= h;
      j.block<3, 1>(static_cast<Eigen::Index>(3 * r), k) =
          (reference_deviation(plus.data(), o) - reference_deviation(minus.data(), o)) / (2 * h);
    }
  }
  const double variance = squares / double(3 * rows - m);
  const Eigen::MatrixXd expected = variance * (j.transpose() * j).inverse();
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      const double got =
          problem.covariance[(kHandEyeOffset + a) * kParamCount + kHandEyeOffset + b];
      const double scale = std::sqrt(expected(a, a) * expected(b, b));
      EXPECT_NEAR(got, expected(a, b), 0.01 * scale)
          << kParamNames[kHandEyeOffset + a] << ", " << kParamNames[kHandEyeOffset + b];
    }
  }
  std::printf("sd hand_eye_x %.2e mm, hand_eye_rx %.2e deg, user_x %.2e mm\n",
              std::sqrt(expected(0, 0)), std::sqrt(expected(3, 3)), std::sqrt(expected(6, 6)));
  // No weak direction, but +-10 degrees of rotation leave the hand-eye and plate positions
  // correlated (0.99 for X).
  EXPECT_FALSE(has_warning(problem, "weak direction"));
  EXPECT_TRUE(has_warning(problem, "between hand_eye_x_mm and user_x_mm"));
  EXPECT_FALSE(has_warning(problem, "rotate about one axis"));
}

}  // namespace
}  // namespace seamtrack::lm
