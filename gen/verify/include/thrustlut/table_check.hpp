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

/// How much force a thruster gives per unit of demanded force (docs/formats.md#amplification):
/// per thruster i, the largest |T~_i| / |target|_L over the stored nodes that are not infeasible,
/// with |tau|_L = sqrt(X^2 + Y^2 + (N / L)^2) and L = `reference_length`, the layout's largest
/// lever arm max_i sqrt(x_i^2 + y_i^2). A sound layout gives about 1 or less; a sector typed in
/// radians (max_swing_deg: 0.785) gives tens.
struct Amplification {
  double reference_length = 0.0;  ///< L, m
  std::vector<double> per_thruster;
  double max() const;
  /// "aft-port 0.71, aft-starboard 0.71, bow 0.52".
  std::string ToText(const Layout& layout) const;
  /// An empty accumulation for a table (L from its thruster positions). A biased table's thrusts
  /// count without their bias part b B (which is there by design, even at tau = 0).
  static Amplification For(const Table& header);
  /// Adds `nodes` nodes starting at flat index `first`: T [nodes][2n], status [nodes], target
  /// [nodes][3] (a slice, or a table).
  void Add(const double* T, const std::int8_t* status, const double* target, long nodes, long first = 0);

 private:
  const Table* header_ = nullptr;  // biased tables: BiasAt and the bias allocation
};

/// The objective in words: "quadratic", "quadratic, weights ...", "biased, bias 0.05, B = ...",
/// "power" (for check and generate).
std::string ObjectiveText(const Table& table);
/// Over every stored node of a table (in memory). `generate` accumulates it slice by slice instead.
Amplification ThrustAmplification(const Table& table);
/// `generate` warns above this: no sound layout needs a thruster to give 10x the demanded force.
inline constexpr double kAmplificationWarning = 10.0;

/// Tolerance of the matrix comparisons (|A~_stored - A~| and |A~ V2| per row of A~, |P_stored - pinv(A~)|
/// per column of P, each relative to that row's or column's largest entry; |V2^T V2 - I|; |h_stored - h|
/// relative to the thrust scale): unit-free (docs/allocation.md#scales).
inline constexpr double kMatrixTolerance = 1e-12;
/// Re-solved nodes must agree with the stored T~ to this, relative to the node's thrust scale.
inline constexpr double kResolveTolerance = 1e-10;
/// A stored node's A~ T~ must equal its target to this, per axis relative to the grid's extent on that
/// axis (Scales::Force): T~ = P tau + V2 c is exact up to the round-off of two small matrix products.
inline constexpr double kNodeForceTolerance = 1e-12;
/// A saturated node's factor is maximal when this much more is proved unattainable (the stored factor
/// is the LP's, refined on its vertex, backed off by at most 1e-10 relative, or the bisection's,
/// bracket 1e-13: 1e-9 leaves a wide margin).
inline constexpr double kMaximalityMargin = 1e-9;

}  // namespace thrustlut
