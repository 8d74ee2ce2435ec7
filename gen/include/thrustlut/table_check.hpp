// `thrustlut check`: is a table file what it claims to be? (issue 2 §5)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "thrustlut/table.hpp"

namespace thrustlut {

struct CheckItem {
  std::string name;    ///< what was checked
  bool pass = false;
  double value = 0.0;  ///< the measured worst case
  double limit = 0.0;  ///< the tolerance it is held to
  std::string detail;
};

struct CheckReport {
  std::vector<CheckItem> items;
  bool pass() const;
  std::string ToText() const;
  std::string ToJson() const;
};

/// Recomputes A~, P and G from the stored layout and compares; checks A~ V2 = 0 and V2^T V2 = I;
/// certifies the KKT conditions of every stored optimal node; re-solves `samples` seeded nodes from
/// scratch with the exact dual method and compares.
CheckReport CheckTable(const Table& table, long samples, std::uint64_t seed);

/// Tolerance of the matrix comparisons (|A~_stored - A~|, |P_stored - pinv(A~)|, |A~ V2|, |V2^T V2 - I|).
inline constexpr double kMatrixTolerance = 1e-12;
/// Re-solved nodes must agree with the stored T~ to this, relative to max(1, |tau|).
inline constexpr double kResolveTolerance = 1e-10;
/// A stored node's A~ T~ must equal its target to this, relative to max(1, |target|): T~ = P tau +
/// V2 c is exact up to the round-off of two small matrix products.
inline constexpr double kNodeForceTolerance = 1e-12;
/// A saturated node's factor is maximal when this much more is proved unattainable (the bisection
/// closes to kSaturationBracket = 1e-13, so 1e-9 leaves a wide margin).
inline constexpr double kMaximalityMargin = 1e-9;

}  // namespace thrustlut
