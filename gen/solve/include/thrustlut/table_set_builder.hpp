// Building a combination set (docs/allocation.md#combinations): one convex table per combination
// of pieces, on one common grid box, then the combinations that are never the best answer at any
// node pruned away.
#pragma once

#include <vector>

#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_set.hpp"

namespace thrustlut {

struct SetBuildStats {
  BuildStats total;   ///< summed over every enumerated combination's table (wall time: the whole build)
  long enumerated = 0;
  long retained = 0;
  /// [n][pieces of thruster i]: nodes (of the comparison) at which the best answer uses that piece.
  std::vector<std::vector<long>> piece_nodes;
  long compared_nodes = 0;  ///< demands the combinations were compared at (every table's nodes)
};

/// The enumerated combinations' layouts with every automatic grid axis set to the union of their
/// attainable sets' bounding boxes, so that every table has the same grid box (and box tables the
/// same nodes). `combinations` receives the piece indices.
std::vector<Layout> CombinationLayouts(const Layout& layout, std::vector<std::vector<int>>* combinations);

/// For each table of `tables` (all of one layout's combinations), whether it gives the best answer
/// (BetterAnswer) at some demand of `demands` [3 each]; `piece_nodes` (optional, sized like
/// SetBuildStats::piece_nodes) counts, per thruster and piece, the demands its best answer serves;
/// `infeasible` (optional) receives the first demand whose best answer is infeasible in every table.
std::vector<bool> BestSomewhere(const Layout& layout, const std::vector<Table>& tables,
                                const std::vector<std::vector<int>>& combinations, const std::vector<double>& demands,
                                std::vector<std::vector<long>>* piece_nodes, std::vector<double>* infeasible = nullptr);

/// Builds every combination's table (BuildTable, in enumeration order), prunes those never best at
/// any node of any table, and returns the set. Throws InputError when more than
/// kMaxCombinationTables remain, and whatever BuildTable throws.
TableSet BuildTableSet(const Layout& layout, const BuildOptions& options, SetBuildStats* stats);

}  // namespace thrustlut
