// thrustlut runtime: a non-owning, validated view of an allocation table.
//
// A table (made by `thrustlut generate`, see docs/allocation.md) holds the optimal null-space
// coefficients c*(tau) of the angle-constrained allocation QP at every node of a (X, Y, N) grid, plus
// the matrices P and V2 it was computed with (docs/allocation.md#facts, fact 3: the runtime never
// recomputes them).
//
// Memory layout (all arrays row-major, the last index fastest):
//   c        [size_x][size_y][size_n][null_dim]
//   status   [size_x][size_y][size_n]          (NodeStatus codes; nullptr means all optimal)
//   P        [2n][3]                            (T~ = P tau + V2 c)
//   V2       [2n][null_dim]
//   per thruster [n]: mount_angle (rad), max_swing (rad), thrust_coefficient (T = k n|n|)
//
// Standard library only, C++17, no heap, no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <cstdint>

namespace thrustlut {

/// Compile-time maximum thruster count; the allocator's state is sized by it.
inline constexpr int kMaxThrusters = 16;
/// Largest null-space dimension m = 2n - 3.
inline constexpr int kMaxNullDim = 2 * kMaxThrusters - 3;
/// Version of the table format this runtime reads (HDF5 `format_version`, generated headers).
inline constexpr int kTableFormatVersion = 1;

/// Per-node outcome stored in a table (HDF5 `/table/status`).
enum class NodeStatus : std::int8_t {
  kOptimal = 0,     ///< certified optimum of the QP
  kInfeasible = 1,  ///< no allocation within the sectors produces tau; c minimises the violation
};

/// Raw, non-owning description of a table: what a generated header or the HDF5 loader provides.
struct TableData {
  int thrusters = 0;  ///< n, 2..kMaxThrusters
  int null_dim = 0;   ///< m = 2n - 3
  int size_x = 0;     ///< grid points along X
  int size_y = 0;     ///< grid points along Y
  int size_n = 0;     ///< grid points along N
  const double* axis_x = nullptr;  ///< [size_x] strictly increasing, N (force units)
  const double* axis_y = nullptr;  ///< [size_y] strictly increasing
  const double* axis_n = nullptr;  ///< [size_n] strictly increasing, moment units
  const double* c = nullptr;       ///< [size_x][size_y][size_n][null_dim]
  const std::int8_t* status = nullptr;  ///< [size_x][size_y][size_n] or nullptr (all optimal)
  const double* P = nullptr;            ///< [2n][3]
  const double* V2 = nullptr;           ///< [2n][null_dim]
  const double* mount_angle = nullptr;  ///< [n] delta_i0, rad
  const double* max_swing = nullptr;    ///< [n] theta_bar_i, rad, in (0, pi/2]
  const double* thrust_coefficient = nullptr;  ///< [n] k_i > 0
};

/// Why a TableData cannot be used.
enum class TableError : std::uint8_t {
  kNone = 0,
  kNullPointer,        ///< a required array is missing
  kThrusterCount,      ///< n outside [2, kMaxThrusters]
  kNullDim,            ///< null_dim != 2n - 3
  kAxisTooShort,       ///< fewer than 2 points on an axis
  kAxisNotIncreasing,  ///< axis values not finite and strictly increasing
  kAxisExcludesZero,   ///< the grid box does not contain tau = 0
  kNotFinite,          ///< NaN or infinity in c, P, V2 or thruster data
  kMaxSwing,           ///< max swing outside (0, pi/2]
  kThrustCoefficient,  ///< thrust coefficient not > 0
  kStatusCode,         ///< a node status code is unknown
};

/// Human-readable rule for a TableError. Never throws, does not allocate.
constexpr const char* ToString(TableError e) noexcept {
  switch (e) {
    case TableError::kNone: return "valid";
    case TableError::kNullPointer: return "required array is null";
    case TableError::kThrusterCount: return "thruster count must be in [2, 16]";
    case TableError::kNullDim: return "null_dim must equal 2n - 3";
    case TableError::kAxisTooShort: return "axis must have at least 2 points";
    case TableError::kAxisNotIncreasing: return "axis must be finite and strictly increasing";
    case TableError::kAxisExcludesZero: return "axis range must contain 0 (min <= 0 <= max)";
    case TableError::kNotFinite: return "value is not finite";
    case TableError::kMaxSwing: return "max swing must be in (0, pi/2]";
    case TableError::kThrustCoefficient: return "thrust coefficient must be > 0";
    case TableError::kStatusCode: return "unknown node status code";
  }
  return "unknown error";
}

/// Result of validating a TableData: which rule failed, in which array, at which flat index.
struct TableCheck {
  TableError error = TableError::kNone;
  const char* field = "";  ///< array name, as in the HDF5 format ("table/c", "grid/X", ...)
  long index = -1;         ///< flat index of the offending element, -1 when not element-specific
  constexpr bool ok() const noexcept { return error == TableError::kNone; }
};

/// Validated, non-owning view of a table. Only obtainable through Create(), so every view in use
/// has passed validation; nothing is checked again on the hot path. Trivially copyable.
class TableView {
 public:
  /// An empty view (valid() is false).
  constexpr TableView() noexcept = default;

  /// Validates `data` once (sizes, strictly increasing axes, box containing 0, finite numbers,
  /// ranges). On failure returns an empty view and says why in *check (if non-null).
  /// Cost is linear in the table size. Never throws, does not allocate.
  static TableView Create(const TableData& data, TableCheck* check = nullptr) noexcept {
    TableCheck result = Validate(data);
    if (check != nullptr) *check = result;
    TableView view;
    if (!result.ok()) return view;
    view.data_ = data;
    view.valid_ = true;
    const double* axes[3] = {data.axis_x, data.axis_y, data.axis_n};
    const int sizes[3] = {data.size_x, data.size_y, data.size_n};
    for (int a = 0; a < 3; ++a) view.axes_[a] = MakeAxis(axes[a], sizes[a]);
    const long stride_n = data.null_dim;
    const long stride_y = static_cast<long>(data.size_n) * stride_n;
    const long stride_x = static_cast<long>(data.size_y) * stride_y;
    for (int k = 0; k < 8; ++k) {
      view.corner_offset_[k] = (k >> 2) * stride_x + ((k >> 1) & 1) * stride_y + (k & 1) * stride_n;
    }
    view.has_infeasible_ = false;
    if (data.status != nullptr) {
      const long nodes = view.nodes();
      for (long k = 0; k < nodes; ++k) {
        if (data.status[k] != static_cast<std::int8_t>(NodeStatus::kOptimal)) {
          view.has_infeasible_ = true;
          break;
        }
      }
    }
    return view;
  }

  /// Checks a TableData against every rule. Never throws, does not allocate.
  static TableCheck Validate(const TableData& d) noexcept {
    auto fail = [](TableError e, const char* field, long index = -1) {
      TableCheck c;
      c.error = e;
      c.field = field;
      c.index = index;
      return c;
    };
    if (d.thrusters < 2 || d.thrusters > kMaxThrusters) return fail(TableError::kThrusterCount, "layout");
    if (d.null_dim != 2 * d.thrusters - 3) return fail(TableError::kNullDim, "allocation/V2");
    const double* axes[3] = {d.axis_x, d.axis_y, d.axis_n};
    const int sizes[3] = {d.size_x, d.size_y, d.size_n};
    const char* names[3] = {"grid/X", "grid/Y", "grid/N"};
    for (int a = 0; a < 3; ++a) {
      if (axes[a] == nullptr) return fail(TableError::kNullPointer, names[a]);
      if (sizes[a] < 2) return fail(TableError::kAxisTooShort, names[a]);
      for (int i = 0; i < sizes[a]; ++i) {
        if (!std::isfinite(axes[a][i])) return fail(TableError::kAxisNotIncreasing, names[a], i);
        if (i > 0 && !(axes[a][i] > axes[a][i - 1])) return fail(TableError::kAxisNotIncreasing, names[a], i);
      }
      if (!(axes[a][0] <= 0.0 && axes[a][sizes[a] - 1] >= 0.0)) return fail(TableError::kAxisExcludesZero, names[a]);
    }
    if (d.c == nullptr) return fail(TableError::kNullPointer, "table/c");
    if (d.P == nullptr) return fail(TableError::kNullPointer, "allocation/P");
    if (d.V2 == nullptr) return fail(TableError::kNullPointer, "allocation/V2");
    if (d.mount_angle == nullptr) return fail(TableError::kNullPointer, "layout/mount_angle");
    if (d.max_swing == nullptr) return fail(TableError::kNullPointer, "layout/max_swing");
    if (d.thrust_coefficient == nullptr) return fail(TableError::kNullPointer, "layout/thrust_coefficient");
    const long nodes = static_cast<long>(d.size_x) * d.size_y * d.size_n;
    if (const long k = FirstNonFinite(d.c, nodes * d.null_dim); k >= 0) return fail(TableError::kNotFinite, "table/c", k);
    if (const long k = FirstNonFinite(d.P, 2L * d.thrusters * 3); k >= 0) return fail(TableError::kNotFinite, "allocation/P", k);
    if (const long k = FirstNonFinite(d.V2, 2L * d.thrusters * d.null_dim); k >= 0) return fail(TableError::kNotFinite, "allocation/V2", k);
    if (const long k = FirstNonFinite(d.mount_angle, d.thrusters); k >= 0) return fail(TableError::kNotFinite, "layout/mount_angle", k);
    constexpr double kHalfPi = 1.57079632679489661923;
    for (int i = 0; i < d.thrusters; ++i) {
      if (!(d.max_swing[i] > 0.0 && d.max_swing[i] <= kHalfPi)) return fail(TableError::kMaxSwing, "layout/max_swing", i);
      if (!(d.thrust_coefficient[i] > 0.0 && std::isfinite(d.thrust_coefficient[i]))) {
        return fail(TableError::kThrustCoefficient, "layout/thrust_coefficient", i);
      }
    }
    if (d.status != nullptr) {
      for (long k = 0; k < nodes; ++k) {
        if (d.status[k] != 0 && d.status[k] != 1) return fail(TableError::kStatusCode, "table/status", k);
      }
    }
    return TableCheck{};
  }

  constexpr bool valid() const noexcept { return valid_; }
  constexpr const TableData& data() const noexcept { return data_; }
  constexpr int thrusters() const noexcept { return data_.thrusters; }
  constexpr int null_dim() const noexcept { return data_.null_dim; }
  constexpr long nodes() const noexcept { return static_cast<long>(data_.size_x) * data_.size_y * data_.size_n; }
  /// True when some node is stored as infeasible (then the allocator checks the cell's corners).
  constexpr bool has_infeasible() const noexcept { return has_infeasible_; }
  /// Lower and upper bound of the grid box along axis a (0 = X, 1 = Y, 2 = N).
  constexpr double lower(int a) const noexcept { return axes_[a].lo; }
  constexpr double upper(int a) const noexcept { return axes_[a].hi; }
  /// True when axis a is uniform, so that its cell is found in O(1).
  constexpr bool uniform(int a) const noexcept { return axes_[a].uniform; }

  /// Flat node index of grid node (ix, iy, in), row-major (N fastest).
  constexpr long NodeIndex(int ix, int iy, int in) const noexcept {
    return (static_cast<long>(ix) * data_.size_y + iy) * data_.size_n + in;
  }
  /// Offset in doubles, within c, from a cell's lower corner to its corner k = (bx, by, bn) in
  /// bits 2, 1, 0.
  constexpr long corner_offset(int k) const noexcept { return corner_offset_[k]; }
  constexpr const long* corner_offsets() const noexcept { return corner_offset_; }

  /// Finds the cell of value v along axis a: lower node index *i (0 <= i <= size - 2) and the
  /// fraction *t in [0, 1] towards node i + 1. v outside the axis is clamped to it.
  /// O(1) on uniform axes, O(log size) otherwise. Never throws, does not allocate.
  void Locate(int a, double v, int* i, double* t) const noexcept {
    const Axis& ax = axes_[a];
    const int last = ax.size - 2;
    int k;
    double frac;
    if (ax.uniform) {
      const double f = (v - ax.lo) * ax.inv_step;
      k = f <= 0.0 ? 0 : (f >= last ? last : static_cast<int>(f));
      // The formula can land one cell off by rounding: settle on the cell that holds v.
      if (k > 0 && v < ax.v[k]) --k;
      if (k < last && v >= ax.v[k + 1]) ++k;
      // Measured from the cell's own lower node, so that a node gives exactly 0 (and the box's
      // upper end exactly 1): the table's value there is returned bit for bit.
      frac = v >= ax.hi ? 1.0 : (v - ax.v[k]) * ax.inv_step;
    } else {
      int lo = 0;
      int hi = last;
      while (lo < hi) {  // largest k with ax.v[k] <= v, within [0, last]
        const int mid = (lo + hi + 1) / 2;
        if (ax.v[mid] <= v) lo = mid; else hi = mid - 1;
      }
      k = lo;
      frac = (v - ax.v[k]) / (ax.v[k + 1] - ax.v[k]);
    }
    *i = k;
    *t = frac < 0.0 ? 0.0 : (frac > 1.0 ? 1.0 : frac);
  }

 private:
  struct Axis {
    const double* v = nullptr;
    int size = 0;
    double lo = 0.0;
    double hi = 0.0;
    double inv_step = 0.0;
    bool uniform = false;
  };

  static long FirstNonFinite(const double* x, long count) noexcept {
    for (long k = 0; k < count; ++k) {
      if (!std::isfinite(x[k])) return k;
    }
    return -1;
  }

  static Axis MakeAxis(const double* v, int size) noexcept {
    // Uniform when every node is within a few ulps of the evenly spaced position (what the
    // generator writes); then Locate() computes the cell and its fraction without a division.
    constexpr double kUniformTolerance = 1e-14;  // relative to the axis span
    Axis ax;
    ax.v = v;
    ax.size = size;
    ax.lo = v[0];
    ax.hi = v[size - 1];
    const double span = ax.hi - ax.lo;
    const double step = span / (size - 1);
    ax.inv_step = 1.0 / step;
    ax.uniform = true;
    for (int i = 0; i < size; ++i) {
      if (std::fabs(v[i] - (ax.lo + i * step)) > kUniformTolerance * span) {
        ax.uniform = false;
        break;
      }
    }
    return ax;
  }

  TableData data_{};
  Axis axes_[3]{};
  long corner_offset_[8] = {};
  bool valid_ = false;
  bool has_infeasible_ = false;
};

}  // namespace thrustlut
