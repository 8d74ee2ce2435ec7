// The CSV row parser of `thrustlut allocate` (cli/csv_row.hpp), also fuzzed (tests/fuzz/fuzz_csv.cpp).
#include "csv_row.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace thrustlut::cli {
namespace {

TEST(GenCsvRow, ParsesThreeTrimmedNumbers) {
  double tau[3] = {0, 0, 0};
  std::string why;
  ASSERT_TRUE(ParseTauRow(" 1.5,\t-2e3 , 0x1p-3\r", tau, &why)) << why;
  EXPECT_EQ(tau[0], 1.5);
  EXPECT_EQ(tau[1], -2000.0);
  EXPECT_EQ(tau[2], 0.125);
  ASSERT_TRUE(ParseTauRow("nan,inf,1e400", tau, &why)) << why;
  EXPECT_TRUE(std::isnan(tau[0]));
  EXPECT_TRUE(std::isinf(tau[1]));
  EXPECT_TRUE(std::isinf(tau[2]));  // out of range: +inf, reported invalid by the allocator
}

TEST(GenCsvRow, MalformedRowsNameTheField) {
  double tau[3];
  std::string why;
  EXPECT_FALSE(ParseTauRow("1,2", tau, &why));
  EXPECT_EQ(why, "expected 3 fields X,Y,N, got 2");
  EXPECT_FALSE(ParseTauRow("1,2,", tau, &why));
  EXPECT_EQ(why, "N = '' is not a number");
  EXPECT_FALSE(ParseTauRow("1,2,3,", tau, &why));
  EXPECT_EQ(why, "expected 3 fields X,Y,N, got 4");
  EXPECT_FALSE(ParseTauRow("1,x,3", tau, &why));
  EXPECT_EQ(why, "Y = 'x' is not a number");
  EXPECT_FALSE(ParseTauRow("", tau, &why));
  EXPECT_EQ(why, "expected 3 fields X,Y,N, got 0");
  EXPECT_FALSE(ParseTauRow(std::string("1,2\0,3", 6), tau, &why));  // an embedded NUL is not a number
  EXPECT_TRUE(TrimBlanks(" \t\r ").empty());
}

}  // namespace
}  // namespace thrustlut::cli
