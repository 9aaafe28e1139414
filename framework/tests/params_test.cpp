#include "seamtrack/params.hpp"

#include <array>

#include <gtest/gtest.h>

namespace seamtrack {
namespace {

constexpr std::array<double, 3> kList = {1.0, 2.0, 3.5};

TEST(ParamSpec, HelpersFillTypedDefaultsAndBounds) {
  constexpr ParamSpec n = param::number("rate_hz", "Hz", 250, {1, 1000}, "rate");
  static_assert(n.type == SEAMTRACK_PARAM_NUMBER && n.has_default == 1);
  EXPECT_EQ(std::get<double>(default_value(n)), 250.0);
  EXPECT_EQ(n.minimum, 1);
  EXPECT_EQ(n.maximum, 1000);
  EXPECT_EQ(
      std::get<std::int64_t>(default_value(param::integer("port", "", 10040, {1, 65535}, "p"))),
      10040);
  EXPECT_EQ(std::get<bool>(default_value(param::boolean("on", true, "b"))), true);
  EXPECT_EQ(std::get<std::string>(default_value(param::string("host", "10.0.0.2", nullptr, "h"))),
            "10.0.0.2");
  EXPECT_EQ(std::get<std::vector<double>>(
                default_value(param::number_list("v", "mm", kList, 3, {}, "l"))),
            (std::vector<double>{1.0, 2.0, 3.5}));
  EXPECT_EQ(param::required(n).has_default, 0u);
}

TEST(ParamValue, PrintsLikeTheManifest) {
  EXPECT_EQ(to_string(ParamValue{true}), "true");
  EXPECT_EQ(to_string(ParamValue{std::int64_t{42}}), "42");
  EXPECT_EQ(to_string(ParamValue{0.5}), "0.5");
  EXPECT_EQ(to_string(ParamValue{std::string("abc")}), "\"abc\"");
  EXPECT_EQ(to_string(ParamValue{std::vector<double>{1, 2.5}}), "[1, 2.5]");
}

TEST(ParamSet, TypedGettersAndTheirErrors) {
  ParamSet p;
  p.set("port", std::int64_t{10040});
  p.set("rate_hz", 250.0);
  p.set("host", std::string("127.0.0.1"));
  EXPECT_EQ(*p.get_integer("port"), 10040);
  EXPECT_EQ(*p.get_number("port"), 10040.0);  // an integer reads as a number
  EXPECT_EQ(*p.get_string("host"), "127.0.0.1");
  const auto wrong = p.get_integer("rate_hz");
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().message, "parameter `rate_hz` is 250, not an integer");
  const auto missing = p.get_bool("verbose");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::not_found);
  EXPECT_TRUE(p.contains("host"));
  EXPECT_FALSE(p.contains("verbose"));
}

}  // namespace
}  // namespace seamtrack
