// `thrustlut check` of a failure set's stored node utilisation (docs/capability.md#consequence-analysis).
#pragma once

#include <cstdint>
#include <vector>

#include "thrustlut/failure_set.hpp"
#include "thrustlut/table_check.hpp"

namespace thrustlut {

/// A stored utilisation agrees with its node's status to this: a saturated node's u >= 1 - tol,
/// any other node's u <= 1 + tol (u is a ratio of thrusts: unit-free).
inline constexpr double kUtilisationStatusTolerance = 1e-6;
/// A re-solved node's utilisation agrees with the stored one to this, relative to max(1, u): the
/// same LP on the same node, so only a changed file (or a changed LP) can exceed it.
inline constexpr double kUtilisationResolveTolerance = 1e-9;

/// The stored utilisation of configuration k of `set` (each box table's, in file order), checked:
/// every node's u against its status, and `samples` seeded nodes (every node when samples is at
/// least the count) re-solved by the attainability LP of the table's own layout (the remaining
/// thrusters, or the combination of their pieces the table is for). No items when the
/// configuration stores no utilisation (shell tables, older files, no authority).
std::vector<CheckItem> CheckStoredUtilisation(const FailureSet& set, size_t k, long samples, std::uint64_t seed);

}  // namespace thrustlut
