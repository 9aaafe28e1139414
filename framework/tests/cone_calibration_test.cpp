#include "seamtrack/problems/cone_calibration.hpp"

#include <random>

#include <gtest/gtest.h>

namespace seamtrack {
namespace {

std::vector<Eigen::Vector3d> gaussian_rows(std::size_t n, const Eigen::Vector3d& sigma,
                                           std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0, 1);
  std::vector<Eigen::Vector3d> rows(n);
  for (Eigen::Vector3d& r : rows)
    r = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).cwiseProduct(sigma);
  return rows;
}

TEST(RobustScatter, IsEachAxisStandardDeviationUnmovedByWildRows) {
  std::vector<Eigen::Vector3d> rows = gaussian_rows(20000, {0.1, 0.05, 0.02}, 1);
  for (std::size_t i = 0; i < rows.size(); i += 50) rows[i] += Eigen::Vector3d(5, -5, 5);  // 2 %
  const std::vector<Rejection> none(rows.size(), Rejection::none);
  const AxisScatter s = robust_scatter(rows, none);
  EXPECT_NEAR(s.sigma.x(), 0.1, 0.004);
  EXPECT_NEAR(s.sigma.y(), 0.05, 0.002);
  EXPECT_NEAR(s.sigma.z(), 0.02, 0.0008);
  EXPECT_NEAR(s.median.x(), 0.0, 0.005);
}

TEST(MarkOutliers, MarksRowsBeyondTheLimitOnAnyAxisAndOnlyThose) {
  std::vector<Eigen::Vector3d> rows = gaussian_rows(2000, {0.02, 0.02, 0.02}, 2);
  rows[10].z() += 0.3;   // 15 sigma on Z only
  rows[20].x() -= 0.15;  // 7.5 sigma on X
  std::vector<Rejection> rejected(rows.size(), Rejection::none);
  EXPECT_EQ(mark_outliers(rows, 5, 0.02, rejected), 2u);
  EXPECT_EQ(rejected[10], Rejection::outlier);
  EXPECT_EQ(rejected[20], Rejection::outlier);
  // Again: nothing new among the rest.
  EXPECT_EQ(mark_outliers(rows, 5, 0.02, rejected), 0u);
}

TEST(MarkOutliers, KeepsEveryRowOfNearlyPerfectData) {
  // Scatter of 1 um with one row 10 um off: 50 robust sigmas, but within the 0.02 mm floor.
  std::vector<Eigen::Vector3d> rows = gaussian_rows(500, {1e-3, 1e-3, 1e-3}, 3);
  rows[7].x() += 0.01;
  std::vector<Rejection> rejected(rows.size(), Rejection::none);
  EXPECT_EQ(mark_outliers(rows, 5, 0.02, rejected), 0u);
}

TEST(MarkOutliers, LeavesRejectedRowsOutOfTheScatter) {
  // Half the rows far off and already rejected: the rest's scatter decides.
  std::vector<Eigen::Vector3d> rows = gaussian_rows(1000, {0.02, 0.02, 0.02}, 4);
  std::vector<Rejection> rejected(rows.size(), Rejection::none);
  for (std::size_t i = 0; i < rows.size(); i += 2) {
    rows[i].x() += 1.0;
    rejected[i] = Rejection::outlier;
  }
  EXPECT_NEAR(robust_scatter(rows, rejected).sigma.x(), 0.02, 0.002);
  rows[1].x() += 0.2;
  EXPECT_EQ(mark_outliers(rows, 5, 0.02, rejected), 1u);
  EXPECT_EQ(rejected[1], Rejection::outlier);
}

ConeCalibrationProblem one_row_problem() {
  ConeCalibrationProblem p;
  p.start[model::cu_px] = 640;
  p.start[model::cv_px] = 512;
  p.start[model::f_mm] = 8;
  p.start[model::du_mm] = p.start[model::dv_mm] = 0.0048;
  p.start[model::l_mm] = 55;
  p.start[model::alpha_deg] = 20;
  p.observations.push_back({640, 512, Pose::Identity(), Eigen::Vector3d::Zero(), 0, 1, 2});
  return p;
}

TEST(ValidateProblem, AcceptsAUsableProblemAndNamesWhatIsWrongOtherwise) {
  EXPECT_TRUE(validate(one_row_problem()));
  ConeCalibrationProblem p = one_row_problem();
  p.observations.clear();
  EXPECT_NE(validate(p).error().message.find("no observations"), std::string::npos);
  p = one_row_problem();
  p.observations[0].v_px = NAN;
  EXPECT_NE(validate(p).error().message.find("observation 0 (scan 0, cone 1,2)"),
            std::string::npos);
  p = one_row_problem();
  p.prior_sigma[model::l_mm] = -1;
  EXPECT_NE(validate(p).error().message.find("prior_sigma.l_mm is -1"), std::string::npos);
  p = one_row_problem();
  p.fixed.fill(true);
  EXPECT_NE(validate(p).error().message.find("every parameter is fixed"), std::string::npos);
  p = one_row_problem();
  p.start[model::alpha_deg] = 0;  // the top row's ray then misses the plane behind the camera
  p.observations[0].v_px = 0;
  p.start[model::l_mm] = -55;
  EXPECT_NE(validate(p).error().message.find("misses the laser plane"), std::string::npos);
}

}  // namespace
}  // namespace seamtrack
