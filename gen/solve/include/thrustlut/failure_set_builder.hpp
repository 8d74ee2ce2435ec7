// Building a failure set (docs/capability.md#failure-tables): the intact table and one table per
// redundancy group failure, each generated as any table of the remaining thrusters.
#pragma once

#include "thrustlut/failure_set.hpp"
#include "thrustlut/table_builder.hpp"

namespace thrustlut {

struct FailureBuildStats {
  BuildStats total;           ///< summed over the configurations' tables (wall time: the whole build)
  int without_authority = 0;  ///< configurations stored as no_authority
  /// Failure configurations whose attainable set holds no neighbourhood of tau = 0, built with the
  /// least-squares saturation policy (docs/allocation.md#least-squares-saturation).
  int least_squares = 0;
};

/// How messages and progress name a configuration: "configuration 'intact'", or with the group's
/// failed thrusters, "configuration 'bow' (bow-port, bow-starboard failed)".
std::string ConfigurationLabel(const Layout& layout, const RedundancyGroup& group);

/// Builds the set of a layout: a table per configuration for a convex layout; for a pieced one
/// (zones, wide sectors) a combination set per configuration (BuildTableSet of the remaining
/// thrusters), each box table with its own combination's node utilisation when every unit is
/// limited. A failure whose remaining attainable set holds no neighbourhood of tau = 0 gets the
/// least-squares saturation policy (on a box) unless the layout has it already, so that no node of
/// it is infeasible. A failure that leaves rank < 3 (or fewer than 2 thrusters) is stored without a table,
/// its lost degrees of freedom named. Same layout and options, same set.
FailureSet BuildFailureSet(const Layout& layout, const BuildOptions& options, FailureBuildStats* stats);

}  // namespace thrustlut
