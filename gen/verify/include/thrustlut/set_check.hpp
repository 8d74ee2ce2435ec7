// `thrustlut check` on a combination set (docs/allocation.md#combinations): every table as a table
// is checked, then what the set adds: no stored or interpolated command outside its unit's allowed
// set (inside a zone, outside a sector), tunnels' T~y exactly 0, limits held, the force exact where
// the status is ok, and the hysteresis bound; with --accuracy the sub-optimality per magnitude
// against the exact optimum enumerated over every combination (pruned ones too).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "thrustlut/table_check.hpp"
#include "thrustlut/table_set.hpp"

namespace thrustlut {

/// A command's direction may leave its unit's allowed arcs by round-off only (rad).
inline constexpr double kZoneRoundOff = 1e-9;
/// A stored node's force may lie outside its unit's allowed arcs by this, as a distance relative to
/// the table's thrust scale (|T| sin(angle outside)): the feasibility item's tolerance, since each
/// piece is the half-planes the node was solved in. (Gated as a force, not an angle: an idle unit's
/// T~ is round-off, and its direction is anything; the runtime clamps commands into the piece.)
inline constexpr double kNodeZoneRoundOff = 1e-12;
/// Relative force error allowed where the set's status is ok (per-axis scaled, as check --accuracy).
inline constexpr double kSetForceTolerance = 1e-9;

struct SetCheckOptions {
  long samples = 20000;        ///< seeded demands, uniform up to `reach` x the grid box
  double reach = 2.0;          ///< inside and beyond capacity
  std::uint64_t seed = 1;
  double hysteresis = 0.05;    ///< the allocator's margin for the series
  long table_samples = 200;    ///< nodes each table's own check re-solves
};

struct SetMagnitudeRow {
  double magnitude = 1.0;      ///< fraction of the grid box
  long samples = 0;            ///< samples with status ok and an attainable exact optimum
  long saturated = 0;          ///< samples the set or the exact optimum saturates (not compared)
  /// (J_set - J_opt) / J_opt, J_opt the best exact optimum over every enumerated combination:
  /// the stateless best (hysteresis 0), and with the hysteresis along the sample series.
  double mean = 0.0, p99 = 0.0, max = 0.0;
  double hysteresis_mean = 0.0, hysteresis_p99 = 0.0, hysteresis_max = 0.0;
  /// Largest J_hysteresis / J_stateless - 1/(1-h) over the samples (<= 0: the bound holds).
  double bound_excess = 0.0;
  long switches_stateless = 0, switches_hysteresis = 0;  ///< combination changes along the series
};

struct SetCheckReport {
  std::vector<CheckReport> tables;  ///< each table's own check
  CheckReport set;                  ///< the set's items
  std::vector<SetMagnitudeRow> by_magnitude;  ///< --accuracy only
  double hysteresis = 0.0;
  bool pass() const;
  std::string ToText() const;
  std::string ToJson() const;
};

/// Every table's CheckTable, and the set's geometry items over every stored node and `samples`
/// seeded demands through a CombinationAllocator.
SetCheckReport CheckTableSet(const TableSet& set, const SetCheckOptions& options);

/// Sub-optimality per magnitude (fractions of the grid box) against the enumerated exact optimum,
/// `samples` seeded demands per magnitude; fills report->by_magnitude and adds the bound's item.
void MeasureSetOptimality(const TableSet& set, const std::vector<double>& magnitudes, long samples, std::uint64_t seed,
                          double hysteresis, SetCheckReport* report);

}  // namespace thrustlut
