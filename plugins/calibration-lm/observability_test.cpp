#include "observability.hpp"

#include <gtest/gtest.h>

namespace seamtrack::lm {
namespace {

std::vector<ReferenceObservation> seen_from(const std::vector<YaskawaPose>& flanges) {
  std::vector<ReferenceObservation> rows;
  for (const YaskawaPose& f : flanges) {
    ReferenceObservation o;
    o.flange_in_base = pose_from_yaskawa(f);
    rows.push_back(o);
  }
  return rows;
}

TEST(RelativeRotationAxes, OnePerDirectionIgnoringSmallRotationsAndTranslations) {
  const auto rows = seen_from({{600, 0, 400, 180, 0, 0},
                               {650, 20, 380, 180, 0, 0},    // translated only
                               {600, 0, 400, 181, 0, 0},     // 1 degree: the same orientation
                               {600, 0, 400, 190, 0, 0},     // 10 degrees about X
                               {600, 0, 400, 170, 0, 0},     // -10 degrees about X: same axis
                               {600, 0, 400, 180, 10, 0}});  // about Y
  const std::vector<Eigen::Vector3d> axes = relative_rotation_axes(rows, {});
  ASSERT_EQ(axes.size(), 2u);
  EXPECT_NEAR(std::abs(axes[0].x()), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(axes[1].dot(axes[0])), 0.0, 1e-9);
}

TEST(PoseDiversityWarning, OnlyWhenTheRotationsLackASecondAxis) {
  EXPECT_TRUE(pose_diversity_warning(seen_from({{0, 0, 0, 180, 0, 0}, {50, 0, 0, 180, 0, 0}}), {})
                  .has_value());
  const auto about_x =
      seen_from({{0, 0, 0, 180, 0, 0}, {0, 0, 0, 190, 0, 0}, {0, 0, 0, 170, 0, 0}});
  const auto warning = pose_diversity_warning(about_x, {});
  ASSERT_TRUE(warning.has_value());
  EXPECT_NE(warning->find("the poses rotate about one axis only (or not at all)"),
            std::string::npos);
  // Axes 15 degrees apart are still one axis; 25 degrees apart are two.
  const auto near_x = seen_from({{0, 0, 0, 0, 0, 0}, {0, 0, 0, 10, 0, 0}, {0, 0, 0, 0, 0, 0}});
  auto tilted_axis = [](double degrees) {
    ReferenceObservation o;
    o.flange_in_base = Pose::Identity();
    o.flange_in_base.linear() =
        Eigen::AngleAxisd(
            0.2, Eigen::Vector3d(std::cos(degrees * M_PI / 180), std::sin(degrees * M_PI / 180), 0))
            .toRotationMatrix();
    return o;
  };
  std::vector<ReferenceObservation> fifteen = near_x, twentyfive = near_x;
  fifteen.push_back(tilted_axis(15));
  twentyfive.push_back(tilted_axis(25));
  EXPECT_TRUE(pose_diversity_warning(fifteen, {}).has_value());
  EXPECT_FALSE(pose_diversity_warning(twentyfive, {}).has_value());
  // The rows that bring the second axis do not count once rejected.
  std::vector<Rejection> rejected(twentyfive.size(), Rejection::none);
  rejected.back() = Rejection::outlier;
  EXPECT_TRUE(pose_diversity_warning(twentyfive, rejected).has_value());
}

}  // namespace
}  // namespace seamtrack::lm
