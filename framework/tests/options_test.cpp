#include "seamtrack/options.hpp"

#include <gtest/gtest.h>

namespace seamtrack {
namespace {

TEST(OptionChecker, PassesWhenEveryRuleHolds) {
  OptionChecker check("Example");
  check.positive("speed", 1);
  check.in_range("ratio", 0.5, 0, 1);
  EXPECT_TRUE(check.status().ok());
}

TEST(OptionChecker, ListsEveryBrokenRuleWithFieldValueAndRule) {
  OptionChecker check("ScanOptions");
  check.positive("speed_mm_s", -2);
  check.at_least("rate_hz", 0.5, 1);
  check.in_range("overlap", 1.5, 0, 1);
  const Status s = check.status();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(s.error().source, "ScanOptions");
  EXPECT_EQ(s.error().message,
            "speed_mm_s = -2: must be > 0; rate_hz = 0.5: must be >= 1; overlap = 1.5: must be in "
            "[0, 1]");
}

}  // namespace
}  // namespace seamtrack
