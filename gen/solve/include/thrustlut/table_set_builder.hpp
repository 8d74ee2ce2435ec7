// Building a combination set (docs/allocation.md#combinations): one convex table per combination
// of pieces, on one common grid box, then the combinations that are never the best answer at any
// node pruned away.
#pragma once

#include <memory>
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
  /// The layout named no grid, and some combination cannot reach every direction: the default
  /// capacity shells gave way to the default box (kDefaultSetBoxPoints per axis).
  bool box_fallback = false;
};

/// Points per axis of the box a combination set takes when its layout names no grid and the default
/// capacity shells do not apply (15,625 nodes per table).
inline constexpr int kDefaultSetBoxPoints = 25;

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

/// The exact online optimum over every enumerated combination (pruned ones too): the exact
/// active-set method per combination, warm-started from its previous active set, and the set's
/// choice rule (BetterAnswer: an optimal answer by its objective, else a saturated one by its miss).
/// The reference `check --accuracy`, `allocate --method qp` and BM_activeset_osv measure against.
class ExactEnumeration {
 public:
  /// `inv_scale` [3]: 1 / S_a of the set's grid box (the miss's scale).
  ExactEnumeration(const Layout& layout, const double inv_scale[3]);
  ~ExactEnumeration();
  struct Answer {
    int combination = -1;   ///< index into combinations(); -1 when every one is infeasible
    bool exact = false;     ///< optimal (the force is tau), else saturated
    double objective = 0.0; ///< SetObjective of the answer
    /// Mounting-frame forces in the thrusters' own frames (the layout's mounts).
    std::vector<double> own;
  };
  Answer Solve(const double tau[3]);
  const std::vector<std::vector<int>>& combinations() const { return combinations_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::vector<int>> combinations_;
};

/// Builds every combination's table (BuildTable, in enumeration order), prunes those never best at
/// any node of any table, and returns the set. Throws InputError when more than
/// kMaxCombinationTables remain, and whatever BuildTable throws.
TableSet BuildTableSet(const Layout& layout, const BuildOptions& options, SetBuildStats* stats);

}  // namespace thrustlut
