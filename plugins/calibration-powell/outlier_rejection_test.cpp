// The outlier rule on residuals with a known spread.
#include "outlier_rejection.hpp"

#include <gtest/gtest.h>

namespace seamtrack::powell {
namespace {

TEST(RobustSpread, IsTheMedianAnd1Point4826TimesTheMedianAbsoluteDeviation) {
  // x: 1..5, median 3, |x - 3| = 2 1 0 1 2, MAD 1. y: 10 plus an outlier, MAD 0. z: even count.
  const std::vector<Eigen::Vector3d> r = {{1, 10, 0}, {2, 10, 1},   {3, 10, 2},
                                          {4, 10, 3}, {5, 1000, 4}, {-50, -50, -50}};
  const std::vector<Rejection> rejected = {Rejection::none, Rejection::none, Rejection::none,
                                           Rejection::none, Rejection::none, Rejection::outlier};
  const RobustSpread s = robust_spread(r, rejected);
  EXPECT_DOUBLE_EQ(s.median.x(), 3);
  EXPECT_DOUBLE_EQ(s.sigma.x(), 1.4826);
  EXPECT_DOUBLE_EQ(s.median.y(), 10);
  EXPECT_DOUBLE_EQ(s.sigma.y(), 0);
  EXPECT_DOUBLE_EQ(s.median.z(), 2);
  EXPECT_DOUBLE_EQ(s.sigma.z(), 1.4826);  // |z - 2| = 2 1 0 1 2 -> 1
}

TEST(MarkOutliers, MarksRowsBeyondTheLimitOnAnyAxisAndOnlyThose) {
  // Every axis alternates +-0.1 about 0 (sigma 0.14826); row 7 is off by 1 mm in y, row 12 by
  // 0.7 mm in z: beyond 3 sigma (0.445 mm). Row 3 is 0.4 mm from the median in x: within.
  std::vector<Eigen::Vector3d> r(20);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = Eigen::Vector3d::Constant(i % 2 ? 0.1 : -0.1);
  r[7].y() += 1;
  r[12].z() -= 0.7;
  r[3].x() += 0.3;
  std::vector<Rejection> rejected;
  EXPECT_EQ(mark_outliers(r, 3, 0.0, rejected), 2u);
  ASSERT_EQ(rejected.size(), r.size());
  for (std::size_t i = 0; i < r.size(); ++i)
    EXPECT_EQ(rejected[i], i == 7 || i == 12 ? Rejection::outlier : Rejection::none) << i;
}

TEST(MarkOutliers, LeavesRowsAlreadyRejectedOutOfTheSpreadAndTheCount) {
  std::vector<Eigen::Vector3d> r(10, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < r.size(); ++i) r[i].x() = 0.01 * double(i);  // 3 sigma: 0.13 mm
  r[4].x() = 50;
  std::vector<Rejection> rejected(r.size(), Rejection::none);
  rejected[4] = Rejection::outlier;
  EXPECT_EQ(mark_outliers(r, 3, 0.0, rejected), 0u);
  EXPECT_EQ(rejected[4], Rejection::outlier);
}

TEST(MarkOutliers, TheFloorKeepsNearPerfectDataWhole) {
  // Scatter of 1 um: row 2 is 150 sigma off but only 0.015 mm, within the 0.02 mm floor; row 5 is
  // 0.03 mm off.
  std::vector<Eigen::Vector3d> r(10);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = Eigen::Vector3d::Constant(i % 2 ? 1e-4 : -1e-4);
  r[2].z() += 0.015;
  r[5].z() += 0.03;
  std::vector<Rejection> rejected;
  EXPECT_EQ(mark_outliers(r, 5, kMinOutlierMm, rejected), 1u);
  for (std::size_t i = 0; i < r.size(); ++i)
    EXPECT_EQ(rejected[i], i == 5 ? Rejection::outlier : Rejection::none) << i;
}

}  // namespace
}  // namespace seamtrack::powell
