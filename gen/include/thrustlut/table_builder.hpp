// Building a table: every node of the layout's grid solved and certified (issue 2 §3).
//
// The grid is cut into X-slices. Each slice is solved by one worker process from a fresh solver,
// node after node in a serpentine sweep so that every node but the first has a solved neighbour
// (continuation). A slice's result depends on nothing but the slice, so any --jobs gives the same
// bytes. Worker processes, not threads: Ipopt 3.11 with Debian's sequential MUMPS is not thread-safe.
#pragma once

#include <functional>
#include <string>

#include "thrustlut/node_solver.hpp"
#include "thrustlut/table.hpp"

namespace thrustlut {

struct BuildOptions {
  SolverKind solver = SolverKind::kIpopt;  ///< for seeds and nodes continuation cannot certify
  bool continuation = true;                ///< false: every node through `solver`
  int jobs = 0;                            ///< worker processes; 0 = number of online cores
  bool allow_infeasible = false;           ///< store infeasible nodes instead of failing
  /// Called in the parent about every 0.2 s and at the end: nodes done, total.
  std::function<void(long, long)> progress;
};

struct BuildStats {
  long nodes = 0;
  long infeasible = 0;
  long saturated = 0;  ///< nodes beyond the attainable set (limited layouts)
  long by_continuation = 0;
  long by_solver = 0;
  long by_fallback = 0;
  long by_boundary = 0;  ///< saturated targets solved by the bisection's exact method
  double worst_violation = 0.0;  ///< over optimal nodes
  double worst_kkt_residual = 0.0;
  double wall_seconds = 0.0;
  int jobs = 0;
};

/// Thrown when some node is infeasible and allow_infeasible is false; the CLI exits with code 2.
class InfeasibleLayoutError : public InputError {
 public:
  using InputError::InputError;
};

/// Builds the table of `layout` (validated, rank checked by AllocationModel). Throws InputError
/// (rank, infeasible nodes) or std::runtime_error (a worker failed; the message says how).
Table BuildTable(const Layout& layout, const BuildOptions& options, BuildStats* stats);

/// The layout with every automatic grid axis (min/max left out) set to the attainable set's
/// bounding box along that axis. Throws InputError when that range does not contain 0 inside.
Layout ResolveGrid(const Layout& layout, const AllocationModel& model);

/// Number of online cores (the default job count).
int DefaultJobs();

}  // namespace thrustlut
