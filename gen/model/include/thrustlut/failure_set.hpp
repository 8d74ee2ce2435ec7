// A failure set (docs/capability.md#failure-tables): the intact table of a layout and one table per
// single failure of a redundancy group, each for the remaining thrusters with their own A~, P and
// V2, in one file (format version 4, docs/formats.md#failure-sets). A failure that leaves the
// remaining thrusters without authority in some degree of freedom (rank < 3) is stored as
// `no_authority`, without a table. A layout with non-convex allowed sets (zones, wide sectors) has a
// combination set per configuration instead of a table (format version 5).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "thrustlut/combination_configuration_allocator.hpp"
#include "thrustlut/configuration_allocator.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/table.hpp"
#include "thrustlut/table_set.hpp"

namespace thrustlut {

/// HDF5 format version of a failure-set file.
inline constexpr int kFailureSetFormatVersion = 4;
/// HDF5 format version of a failure set whose configurations are combination sets.
inline constexpr int kCombinationFailureSetFormatVersion = 5;

/// One configuration: intact (index 0, nothing failed) or one group failed.
struct FailureConfiguration {
  std::string name;          ///< "intact" or the group's name
  std::vector<int> failed;   ///< failed thrusters, increasing indices into the set's layout
  bool authority = true;     ///< false: rank < 3 without them, no table
  std::string lost;          ///< without authority: the lost degrees of freedom ("sway and yaw")
  Table table;               ///< the remaining thrusters' table (when authority, convex layout)
  TableSet set;              ///< the remaining thrusters' combination set (when authority, pieced layout)
  /// A box table of a limited layout: the exact utilisation u >= 0 (infinity: unattainable
  /// direction) at each node, in T's node order; the consequence analysis blends it
  /// (docs/capability.md#consequence-analysis). A combination set: each table's own
  /// combination's u, table after table. Empty when not stored (older files, shells).
  std::vector<double> utilisation;
};

/// The runtime description of a FailureSet: ConfigurationData pointing into arrays this object
/// owns (and into the set's tables, which must outlive it).
struct FailureSetRuntime {
  std::vector<TableData> tables;
  std::vector<std::int8_t> active, authority;
  std::vector<double> utilisation;
  ConfigurationData data;  ///< a convex layout's failure set
  // A pieced layout's: each configuration's combination set.
  std::vector<std::unique_ptr<TableSetRuntime>> set_runtimes;
  std::vector<TableSetData> sets;
  CombinationConfigurationData set_data;
  FailureSetRuntime() = default;
  FailureSetRuntime(const FailureSetRuntime&) = delete;
  FailureSetRuntime& operator=(const FailureSetRuntime&) = delete;
};

struct FailureSet {
  Layout layout;              ///< the intact layout (with its redundancy groups)
  std::string layout_sha256;  ///< LayoutSha256(layout)
  std::string generator;
  std::vector<FailureConfiguration> configurations;  ///< [0] intact, then Layout::FailureGroups() in order

  int thrusters() const { return static_cast<int>(layout.thrusters.size()); }
  /// Its configurations are combination sets (the layout has zones or a sector wider than 90 deg).
  bool pieced() const { return layout.pieced(); }
  /// The format version it is written in (4, or 5 when pieced).
  int format_version() const { return pieced() ? kCombinationFailureSetFormatVersion : kFailureSetFormatVersion; }
  /// The working thrusters of configuration k with authority, as its table or set stores them.
  int working(size_t k) const;
  /// Index of the configuration named `name` ("intact" is 0), -1 when there is none.
  int Find(const std::string& name) const;
  /// The runtime description (valid while this set lives and is not changed): `data` for a convex
  /// layout, `set_data` for a pieced one.
  std::unique_ptr<FailureSetRuntime> Runtime() const;
};

/// The layout of the thrusters that remain when `failed` (increasing indices) fail: same order,
/// same grid settings, name and redundancy groups dropped to the layout's own name and none.
Layout RemainingLayout(const Layout& layout, const std::vector<int>& failed);

}  // namespace thrustlut
