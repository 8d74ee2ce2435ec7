// Building a table: every node of the layout's grid solved and certified (issue 2 §3).
//
// The grid is cut into X-slices. Each slice is solved by one worker process from a fresh solver,
// node after node in a serpentine sweep so that every node but the first has a solved neighbour
// (continuation). A slice's result depends on nothing but the slice, so any --jobs gives the same
// bytes. Worker processes, not threads: Ipopt 3.11 with Debian's sequential MUMPS is not thread-safe.
#pragma once

#include <cstdint>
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
  /// A failure set's configuration being built, as messages name it
  /// (ConfigurationLabel: "configuration 'bow' (bow-port, bow-starboard failed)"); empty otherwise.
  std::string configuration;
  /// Called in the parent about every 0.2 s and at the end: nodes done, total.
  std::function<void(long, long)> progress;
  /// A failure set: called with the configuration's label before its table (or combination set)
  /// is built, so progress can say which one the following reports are about.
  std::function<void(const std::string&)> begin_configuration;
};

struct BuildStats {
  long nodes = 0;
  long infeasible = 0;
  long saturated = 0;  ///< nodes beyond the attainable set (limited layouts)
  long by_continuation = 0;
  long by_solver = 0;
  long by_fallback = 0;
  long by_boundary = 0;  ///< saturated targets solved at the saturation factor by the exact method (saturation.hpp)
  long by_exact = 0;     ///< limited layouts: found attainable by the exact saturation test, stored as solved there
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

/// Where StreamTable sends a table, so that nobody holds the whole of it.
struct TableStream {
  /// Called once with the table's header (everything but the per-node arrays) before any worker
  /// starts or memory for nodes is taken; it may throw to refuse the table.
  std::function<void(const Table& header)> begin;
  /// Called in the parent for slices 0, 1, ..., slices() - 1 in this order (Table::slices()).
  std::function<void(long s, const TableSlice& slice)> slice;
};

/// Solves every node like BuildTable and hands the table to `stream` slice by slice; returns the
/// header. Box grids stream: the workers' shared memory holds 2 x jobs slices, whatever the number
/// of X points. Shell grids hold all 6 faces' records (edges are copied between faces), then
/// stream. Statistics and the infeasibility check run over the slices as they pass. Throws like
/// BuildTable (an exception from `stream` stops the workers and propagates).
Table StreamTable(const Layout& layout, const BuildOptions& options, const TableStream& stream, BuildStats* stats);

/// The header StreamTable gives `begin` (grid resolved), without solving anything.
Table PlanTable(const Layout& layout, const BuildOptions& options);

/// Worker processes a build of `header` uses: options.jobs (0: cores), at most one per slice.
int ResolveJobs(const Table& header, const BuildOptions& options);

/// Peak memory of generating a table, over all processes (bytes; the model and its measurement
/// are stated in table_builder.cpp and the README, "Bounded resources").
struct MemoryEstimate {
  std::uint64_t bytes = 0;           ///< total
  std::uint64_t fixed_bytes = 0;     ///< processes, libraries, Ipopt workspaces
  std::uint64_t shared_bytes = 0;    ///< worker results in shared memory (slots x slice nodes)
  std::uint64_t slice_bytes = 0;     ///< one slice in the parent and HDF5's chunk buffers
  std::uint64_t bytes_per_node = 0;  ///< a collected Table per node (0 when streamed)
  std::uint64_t record_bytes = 0;    ///< one worker result
};
/// `keep_table`: the whole Table is collected (BuildTable, generated headers) instead of streamed.
MemoryEstimate EstimateBuildMemory(const Table& header, int jobs, bool keep_table);

/// Saturated nodes measured on a fixed-seed sample of the grid's nodes (layouts with thrust limits).
struct SaturationSample {
  int sampled = 0;                     ///< nodes tried (0 without thrust limits)
  int saturated = 0;                   ///< of which beyond the attainable set
  double saturated_node_seconds = 0.0; ///< median time of one saturated node's Saturate, s
  double capacity_direction_seconds = 0.0; ///< capacity shells: one face direction's saturation, s
};
SaturationSample SampleSaturation(const Table& header);

/// A first estimate of the wall time (s): the solver path's measured rate per node and job for the
/// attainable nodes, the sample's measured cost for the saturated share.
double EstimateBuildSeconds(const Table& header, const BuildOptions& options, const SaturationSample& sample);

/// The layout with every automatic grid axis (min/max left out) set to the attainable set's
/// bounding box along that axis. Throws InputError when that range does not contain 0 inside.
Layout ResolveGrid(const Layout& layout, const AllocationModel& model);

/// Number of online cores (the default job count).
int DefaultJobs();

}  // namespace thrustlut
