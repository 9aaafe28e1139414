#include "seamtrack/host/text.hpp"

#include <gtest/gtest.h>

namespace seamtrack::host {
namespace {

TEST(EditDistance, CountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("robot", "robot"), 0u);
  EXPECT_EQ(edit_distance("robto", "robot"), 2u);
  EXPECT_EQ(edit_distance("sensr", "sensor"), 1u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(ClosestMatch, SuggestsOnlyPlausibleTypos) {
  const std::vector<std::string> keys = {"cell", "plugin_paths", "robot", "sensor", "detectors"};
  EXPECT_EQ(closest_match("detectrs", keys), "detectors");
  EXPECT_EQ(closest_match("sensors", keys), "sensor");
  EXPECT_EQ(closest_match("plugin_path", keys), "plugin_paths");
  EXPECT_FALSE(closest_match("weather", keys).has_value());
  EXPECT_EQ(closest_match("rate", {"pose", "rate_hz", "retries"}), "rate_hz");
  EXPECT_EQ(closest_match("parameters", {"id", "plugin", "params"}), "params");
  EXPECT_FALSE(closest_match("colour", {"pose", "rate_hz", "retries"}).has_value());
}

}  // namespace
}  // namespace seamtrack::host
