// The paper's calibration on a synthetic observation table: cone centres on a 4 mm grid seen from
// 15 poses (three heights, level and tilted by 10 degrees about X and Y), with image points made
// exactly by the true model, solved from the datasheet.
#include "powell_calibration.hpp"
#include "synthetic_plate.hpp"

#include <chrono>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "mean_deviation.hpp"

namespace seamtrack::powell {
namespace {

using namespace model;

// The shared synthetic table (plugins/calibration-testing): the start, the truth, and one row per
// cone and pose.
Parameters start_parameters() {
  return synthetic::start();
}
Parameters truth() {
  return synthetic::truth();
}
std::vector<ReferenceObservation> observe_plate(const Parameters& truth, int half_i, int half_j) {
  return synthetic::observe_plate(truth, synthetic::calibration_poses(), 2 * half_i + 1,
                                  2 * half_j + 1);
}

ConeCalibrationProblem make_problem(std::vector<ReferenceObservation> observations) {
  ConeCalibrationProblem problem;
  problem.observations = std::move(observations);
  problem.start = start_parameters();
  return problem;
}

// The table is built once: 15 poses x 11 x 9 cones (a 40 x 32 mm part of the plate, to keep the
// test fast).
const std::vector<ReferenceObservation>& exact_table() {
  static const std::vector<ReferenceObservation> table = observe_plate(truth(), 5, 4);
  return table;
}

TEST(SyntheticPlate, IsExactForTheTruthAndSeenFromEveryPose) {
  const auto& table = exact_table();
  EXPECT_EQ(table.size(), 15u * 11 * 9);
  EXPECT_LT(mean_deviation_mm(truth(), table), 1e-9);
  EXPECT_GT(mean_deviation_mm(start_parameters(), table), 1.0);
}

TEST(MeanDeviation, AgreesWithTheProblemsDefinition) {
  const auto& table = exact_table();
  std::vector<Rejection> rejected(table.size(), Rejection::none);
  for (std::size_t i = 0; i < rejected.size(); i += 3) rejected[i] = Rejection::outlier;
  const MeanDeviation dev(table, rejected);
  EXPECT_EQ(dev.used(), table.size() - (table.size() + 2) / 3);
  const double expected = mean_deviation_mm(start_parameters(), table, rejected);
  EXPECT_NEAR(dev(start_parameters()), expected, 1e-12 * expected);
}

TEST(MeanDeviation, IsInfiniteWhenARayMissesTheLaserPlane) {
  Parameters p = start_parameters();
  p[alpha_deg] = -30;  // the plane tilts away: rows above the centre never meet it
  EXPECT_EQ(MeanDeviation(exact_table())(p), std::numeric_limits<double>::infinity());
}

TEST(CalibrationOptions, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_TRUE(CalibrationOptions{}.validate().ok());
  const Status bad = CalibrationOptions{.randomisation = 0}.validate();
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("randomisation is 0"), std::string::npos);
}

TEST(Solve, ReachesBelowTenMicrometresFromTheDatasheetOnNoiseFreeData) {
  ConeCalibrationProblem problem = make_problem(exact_table());
  problem.fixed[k2_per_px4] = true;  // besides dU and dV
  const auto started = std::chrono::steady_clock::now();
  const Result<Summary> summary = solve(problem, {});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  std::printf("%zu observations: %s; %d DEV evaluations, %.2f s\n", problem.observations.size(),
              summary->brief_report().c_str(), problem.evaluations, seconds);

  EXPECT_EQ(summary->termination, Termination::converged) << summary->message;
  EXPECT_LT(problem.dev_mm, 0.01);
  EXPECT_DOUBLE_EQ(summary->final_cost, problem.dev_mm);
  EXPECT_GT(summary->initial_cost, 1.0);
  EXPECT_GT(summary->iterations, 0);
  EXPECT_GT(problem.evaluations, summary->iterations);
  // Fixed parameters keep their start values exactly.
  for (std::size_t i : {du_mm, dv_mm, k2_per_px4})
    EXPECT_EQ(problem.solution[i], problem.start[i]) << kParamNames[i];
  // The strongly observable parameters come back to the truth.
  const Parameters t = truth();
  for (std::size_t i = user_x_mm; i <= user_z_mm; ++i)
    EXPECT_NEAR(problem.solution[i], t[i], 0.05) << kParamNames[i];
  ASSERT_EQ(problem.residuals_mm.size(), problem.observations.size());
  ASSERT_EQ(problem.rejected.size(), problem.observations.size());
  for (Rejection r : problem.rejected) EXPECT_EQ(r, Rejection::none);
  double largest = 0;
  for (const Eigen::Vector3d& r : problem.residuals_mm) largest = std::max(largest, r.norm());
  EXPECT_LT(largest, 0.05);
  EXPECT_TRUE(problem.covariance.empty());
  EXPECT_TRUE(problem.warnings.empty());
}

TEST(Solve, MarksCorruptedObservationsAsOutliersAndSolvesWithoutThem) {
  // Isotropic scatter of 0.03 mm per axis on every reference point (detection and plate errors),
  // and every 20th point shifted by 0.5 mm along X (a burr).
  std::vector<ReferenceObservation> table = exact_table();
  std::mt19937_64 rng(42);
  std::normal_distribution<double> scatter(0, 0.03);
  std::vector<bool> corrupted(table.size(), false);
  for (std::size_t i = 0; i < table.size(); ++i) {
    table[i].reference_mm += Eigen::Vector3d(scatter(rng), scatter(rng), scatter(rng));
    if (i % 20 == 7) {
      table[i].reference_mm.x() += 0.5;
      corrupted[i] = true;
    }
  }
  ConeCalibrationProblem problem = make_problem(std::move(table));
  const Result<Summary> summary = solve(problem, {});
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  std::printf("%s\n", summary->message.c_str());

  EXPECT_EQ(summary->termination, Termination::converged) << summary->message;
  ASSERT_EQ(problem.rejected.size(), problem.observations.size());
  for (std::size_t i = 0; i < problem.rejected.size(); ++i)
    EXPECT_EQ(problem.rejected[i], corrupted[i] ? Rejection::outlier : Rejection::none) << i;
  // DEV over the used rows is the scatter's: the mean of a 3D normal's length, 1.6 sigma.
  EXPECT_NEAR(problem.dev_mm, 1.596 * 0.03, 0.005);
  EXPECT_NE(summary->message.find("rejected as outliers"), std::string::npos);
}

TEST(Solve, GivesUpWithThePapersServiceWarning) {
  ConeCalibrationProblem problem = make_problem(exact_table());
  problem.dev_threshold_mm = 1e-9;
  const Result<Summary> summary = solve(problem, {.max_restarts = 1});
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->termination, Termination::no_convergence);
  EXPECT_FALSE(summary->usable());
  EXPECT_NE(summary->message.find("no convergence after 1 Powell run:"), std::string::npos)
      << summary->message;
  EXPECT_NE(summary->message.find(
                "check the robot's accuracy, clean the optics, check the exposure, refocus"),
            std::string::npos)
      << summary->message;
  // The best solution so far is still returned.
  EXPECT_LT(problem.dev_mm, summary->initial_cost / 10);
  // Not converged, so no outlier rejection.
  for (Rejection r : problem.rejected) EXPECT_EQ(r, Rejection::none);
}

TEST(Solve, IgnoresPriorsWithAWarning) {
  ConeCalibrationProblem problem = make_problem(exact_table());
  problem.prior_sigma[cu_px] = 20;
  const Result<Summary> summary = solve(problem, {.max_restarts = 1, .max_iterations = 1});
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  ASSERT_EQ(problem.warnings.size(), 1u);
  EXPECT_NE(problem.warnings[0].find("priors (prior_sigma) are not part of the paper's algorithm"),
            std::string::npos);
}

TEST(Solve, RefusesProblemsItCannotSolve) {
  ConeCalibrationProblem empty = make_problem({});
  Result<Summary> r = solve(empty, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(r.error().message.find("no observations"), std::string::npos);

  std::vector<ReferenceObservation> table(exact_table().begin(), exact_table().begin() + 10);
  table[3].v_px = std::nan("");
  ConeCalibrationProblem nan = make_problem(table);
  r = solve(nan, {});
  ASSERT_FALSE(r.ok());
  const std::string named = "observation 3 (scan 0, cone " + std::to_string(table[3].hole_i) + "," +
                            std::to_string(table[3].hole_j) + ")";
  EXPECT_NE(r.error().message.find(named), std::string::npos) << r.error().message;

  ConeCalibrationProblem bad_start = make_problem(exact_table());
  bad_start.start[f_mm] = std::numeric_limits<double>::infinity();
  r = solve(bad_start, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("start.f_mm is inf"), std::string::npos) << r.error().message;

  ConeCalibrationProblem all_fixed = make_problem(exact_table());
  all_fixed.fixed.fill(true);
  r = solve(all_fixed, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("nothing to estimate"), std::string::npos);
}

}  // namespace
}  // namespace seamtrack::powell
