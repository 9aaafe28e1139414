// The ISO 5817 subset of the weld inspection: the limits of each level, and the judgement.
#include "weld_inspection.hpp"

#include <gtest/gtest.h>

namespace seamtrack::cli {
namespace {

// EN ISO 5817:2014 table 1, t > 3 mm (docs/welding.md), for a 10 mm wall and a 16 mm wide cap.
TEST(WeldInspection, LimitsFollowTheTableForEachLevel) {
  EXPECT_DOUBLE_EQ(excess_weld_metal_limit(QualityLevel::B, 16), 2.6);  // 1 + 0.1 b
  EXPECT_DOUBLE_EQ(excess_weld_metal_limit(QualityLevel::C, 16), 3.4);  // 1 + 0.15 b
  EXPECT_DOUBLE_EQ(excess_weld_metal_limit(QualityLevel::D, 16), 5.0);  // 1 + 0.25 b
  EXPECT_DOUBLE_EQ(excess_weld_metal_limit(QualityLevel::B, 60), 5.0);  // the cap of 5 mm
  EXPECT_DOUBLE_EQ(undercut_limit(QualityLevel::B, 10), 0.5);           // 0.05 t
  EXPECT_DOUBLE_EQ(undercut_limit(QualityLevel::C, 10), 0.5);           // 0.1 t, max 0.5
  EXPECT_DOUBLE_EQ(undercut_limit(QualityLevel::D, 10), 1.0);           // 0.2 t, max 1
  EXPECT_DOUBLE_EQ(undercut_limit(QualityLevel::B, 4), 0.2);
  EXPECT_DOUBLE_EQ(underfill_limit(QualityLevel::B, 10), 0.0);  // not permitted
  EXPECT_DOUBLE_EQ(underfill_limit(QualityLevel::C, 10), 0.5);
  EXPECT_DOUBLE_EQ(underfill_limit(QualityLevel::D, 10), 1.0);
  EXPECT_DOUBLE_EQ(misalignment_limit(QualityLevel::B, 10), 2.0);  // 0.5 t, max 2
  EXPECT_DOUBLE_EQ(misalignment_limit(QualityLevel::D, 10), 4.0);
  EXPECT_EQ(parse_quality_level("C"), QualityLevel::C);
  EXPECT_FALSE(parse_quality_level("A"));
}

TEST(WeldInspection, EachImperfectionIsJudgedPerSection) {
  SectionMeasure good{0, 0, 1.0, 16, 0.05, 0.1, 0.0, 0.1};
  SectionMeasure bad{3, 135, 3.0, 16, 0.4, 0.7, 2.5, 0.6};
  const auto findings = inspect({good, bad}, QualityLevel::B, 10, 0.5);
  ASSERT_EQ(findings.size(), 10u);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(findings[k].passed) << findings[k].imperfection;
  for (int k = 5; k < 10; ++k) {
    EXPECT_FALSE(findings[k].passed) << findings[k].imperfection;
    EXPECT_EQ(findings[k].section, 3);
    EXPECT_EQ(findings[k].angle_deg, 135);
  }
  // At level D the same excess metal, undercut and underfill pass; the misalignment too.
  const auto lenient = inspect({bad}, QualityLevel::D, 10, 0.5);
  EXPECT_TRUE(lenient[0].passed);
  EXPECT_TRUE(lenient[1].passed);
  EXPECT_TRUE(lenient[2].passed);
  EXPECT_TRUE(lenient[3].passed);
  EXPECT_FALSE(lenient[4].passed);  // the target tolerance does not depend on the level
}

}  // namespace
}  // namespace seamtrack::cli
