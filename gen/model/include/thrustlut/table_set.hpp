// A combination set (docs/allocation.md#combinations, docs/formats.md#combination-sets): the tables
// of a layout whose allowed sets are not all convex, one convex table per retained combination of
// pieces, and the layout as its file describes it (zones, wide sectors).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/table.hpp"

namespace thrustlut {

/// HDF5 format version of a combination-set file (a table file stays version 2).
inline constexpr int kTableSetFormatVersion = 3;

/// The runtime description of a TableSet: a TableSetData pointing into arrays this object owns
/// (and into the set's tables, which must outlive it). Not copyable: the pointers are its own.
struct TableSetRuntime {
  std::vector<TableData> tables;
  std::vector<std::int8_t> combination;
  std::vector<double> mount_angle, weight, swing_weight;
  TableSetData data;
  TableSetRuntime() = default;
  TableSetRuntime(const TableSetRuntime&) = delete;
  TableSetRuntime& operator=(const TableSetRuntime&) = delete;
};

struct TableSet {
  Layout layout;                ///< as its file describes it (pieced thrusters, zones)
  std::string layout_sha256;    ///< LayoutSha256(layout)
  std::string generator;        ///< "thrustlut <version>"
  std::vector<Table> tables;    ///< the retained combinations' convex tables
  /// [tables][n] index into Pieces(thruster i) of each pieced thruster (0 for a convex one).
  std::vector<std::vector<int>> combinations;
  long enumerated = 0;          ///< combinations before pruning
  int loaded_version = 0;       ///< format version it was loaded from (0: built in memory)

  int thrusters() const { return static_cast<int>(layout.thrusters.size()); }
  /// The runtime description (valid while this set lives and is not changed).
  std::unique_ptr<TableSetRuntime> Runtime() const;
};

}  // namespace thrustlut
