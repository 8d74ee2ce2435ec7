// `thrustlut allocate --consequence` rows against the runtime's own consequence analysis, for both
// failure-set allocators (failure_tables_test, combination_failure_test).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "thrustlut/configuration_allocator.hpp"

namespace thrustlut::test {

/// `count` seeded demands, uniform in [-scale_a, scale_a] per axis, as allocate's stdin (header first).
inline std::string SeededDemands(std::uint64_t seed, int count, const double scale[3]) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::ostringstream in;
  in.precision(17);
  in << "X,Y,N\n";
  for (int q = 0; q < count; ++q) {
    const double x = scale[0] * u(rng), y = scale[1] * u(rng), n = scale[2] * u(rng);
    in << x << "," << y << "," << n << "\n";
  }
  return in.str();
}

/// Every row of `csv` (allocate --consequence's output for the failure set `a` serves; `groups` its
/// configurations' names, intact first): lost_<group> is Analyse's bit, margin_<group> its margin
/// of that configuration bit for bit (%.17g reads back exactly; nan as nan), each margin_<group>
/// column right after its group's lost_<group>, a measured margin below 0 exactly where the group
/// loses tau, and margin (the column kept from before) is worst_margin: the least margin_<group>
/// when none is nan. Returns the rows compared.
template <class Allocator>
int ExpectConsequenceColumns(const Allocator& a, const std::vector<std::string>& groups, const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream cs(line);
    for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  if (rows.empty()) {
    ADD_FAILURE() << "no header";
    return 0;
  }
  std::map<std::string, size_t> column;
  for (size_t c = 0; c < rows[0].size(); ++c) column[rows[0][c]] = c;
  EXPECT_EQ(rows[0].back(), "margin") << "margin stays the last column";
  for (size_t k = 1; k < groups.size(); ++k) {
    EXPECT_EQ(column.count("lost_" + groups[k]), 1u) << groups[k];
    EXPECT_EQ(column["margin_" + groups[k]], column["lost_" + groups[k]] + 1) << groups[k];
  }
  auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  for (size_t r = 1; r < rows.size(); ++r) {
    const std::vector<std::string>& row = rows[r];
    const double tau[3] = {std::stod(row[0]), std::stod(row[1]), std::stod(row[2])};
    const Consequence c = a.Analyse(tau);
    double least = std::numeric_limits<double>::infinity();
    bool all = true;
    for (size_t k = 1; k < groups.size(); ++k) {
      const std::string& lost = row[column["lost_" + groups[k]]];
      const double margin = std::stod(row[column["margin_" + groups[k]]]);
      EXPECT_EQ(lost, ((c.lost >> k) & 1U) ? "1" : "0") << groups[k] << " row " << r;
      EXPECT_TRUE(same(margin, c.margin[k])) << groups[k] << " row " << r << ": " << margin << " vs " << c.margin[k];
      if (!std::isnan(margin)) {
        EXPECT_EQ(lost == "1", margin < 0.0) << groups[k] << " row " << r << ": margin " << margin;
      }
      all = all && !std::isnan(margin);
      least = std::min(least, margin);
    }
    const double overall = std::stod(row[column["margin"]]);
    EXPECT_TRUE(same(overall, c.worst_margin)) << "row " << r;
    if (all) {
      EXPECT_EQ(overall, least) << "row " << r << ": margin is the least margin_<group>";
    } else {
      EXPECT_TRUE(std::isnan(overall)) << "row " << r;
    }
  }
  return static_cast<int>(rows.size()) - 1;
}

}  // namespace thrustlut::test
