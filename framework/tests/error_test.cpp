#include "seamtrack/error.hpp"

#include <gtest/gtest.h>

namespace seamtrack {
namespace {

TEST(Error, WhatNamesTheSource) {
  EXPECT_EQ(make_error(ErrorCode::timeout, "no reply", "r1").what(), "r1: no reply");
  EXPECT_EQ(make_error(ErrorCode::timeout, "no reply").what(), "no reply");
}

TEST(Error, WithSourceKeepsAnExistingSource) {
  EXPECT_EQ(make_error(ErrorCode::io, "x").with_source("r1").source, "r1");
  EXPECT_EQ(make_error(ErrorCode::io, "x", "cell.yaml").with_source("r1").source, "cell.yaml");
}

TEST(Result, HoldsAValueOrAnError) {
  Result<int> good = 3;
  Result<int> bad = make_error(ErrorCode::not_found, "gone");
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::not_found);
  EXPECT_EQ(to_string(bad.error().code), "not found");
}

TEST(Status, FirstErrorPicksTheFirstFailureInOrder) {
  Result<int> a = 1;
  Result<double> b = make_error(ErrorCode::invalid_argument, "b is bad");
  Status c = make_error(ErrorCode::io, "c is bad");
  EXPECT_TRUE(first_error(a).ok());
  const Status s = first_error(a, b, c);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "b is bad");
}

}  // namespace
}  // namespace seamtrack
