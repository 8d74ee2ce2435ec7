// thrustlut runtime: a non-owning, validated view of an allocation table.
//
// A table (made by `thrustlut generate`, format v2, docs/formats.md) holds at every node of a
// (X, Y, N) grid the certified optimal mounting-frame forces T~ of the constrained allocation QP
// (docs/allocation.md): inside every thruster's sector and, for thrusters with a max_thrust, inside
// its inscribed thrust polygon. Beyond the attainable set a node holds the optimum for the saturation
// policy's target instead (status saturated).
//
// Two grid kinds (docs/formats.md, "grid kinds"):
//   box    (grid_kind 0): a tensor grid in (X, Y, N), nodes [size_x][size_y][size_n];
//   shells (grid_kind 1): directions p on the six faces of the cube max_a |tau_a| / S_a = 1, an
//          M x M grid of face coordinates per face, times cube-norm shells s_1 < ... < s_K; node
//          (f, i, j, k) has tau = s_k * S (.) p(f, face_axis[i], face_axis[j]), nodes [6][M][M][K].
//          Face f = 2a + (0 for +, 1 for -) has coordinate a at +-1 and (u, v) the other two axes in
//          increasing order (X face: (Y, N); Y face: (X, N); N face: (X, Y)).
//   bias shells (grid_kind 2): the shell geometry with levels of the (|tau| : b) ratio.
//   capacity shells (grid_kind 3): the shell geometry with levels rho_k of the fraction of each
//          direction's capacity c(p) (capacity [6][M][M]): node (f, i, j, k) has
//          tau = rho_k * c(f, i, j) * S (.) p, and rho_K = 1 is the attainable set's boundary
//          (docs/allocation.md#capacity-shells).
// Memory layout (all arrays row-major, the last index fastest):
//   T        [nodes][2n]                        (T~_1x, T~_1y, ..., T~_nx, T~_ny per node)
//   status   [nodes]                            (NodeStatus codes; nullptr means all optimal)
//   A        [3][2n]                            (A~: the force A~ T~ a command produces)
//   P        [2n][3]                            (pseudoinverse of A~, for AllocatePinv)
//   per thruster [n]: mount_angle (rad), max_swing (rad), thrust_coefficient (T = k n|n|),
//                     max_thrust (force units, +inf = unlimited; nullptr: all unlimited),
//                     idle_thrust (force units; nullptr: all 0), type (nullptr: all azimuth) with
//                     max_reverse_thrust and reverse_efficiency (tunnels)
//
// Standard library only, C++17, no heap, no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace thrustlut {

/// Compile-time maximum thruster count; the allocator's state is sized by it.
inline constexpr int kMaxThrusters = 16;
/// Largest null-space dimension m = 2n - 3.
inline constexpr int kMaxNullDim = 2 * kMaxThrusters - 3;
/// Version of the table format this runtime reads (HDF5 `format_version`, generated headers).
/// Version 1 files (null-space coefficients c) are converted by the HDF5 loader at load time.
inline constexpr int kTableFormatVersion = 2;

/// Per-node outcome stored in a table (HDF5 `/table/status`).
enum class NodeStatus : std::int8_t {
  kOptimal = 0,     ///< certified optimum of the QP for the node's tau
  kInfeasible = 1,  ///< no allocation within the sectors produces tau's direction; T~ reproduces tau
                    ///< but minimises the sector violation
  kSaturated = 2,   ///< tau is beyond the attainable set: T~ is the certified optimum for the
                    ///< saturation policy's target (HDF5 /table/target, /table/scale)
};

/// What a limited table does beyond the attainable set (HDF5 attribute `saturation_policy`).
enum class Saturation : std::int8_t {
  kDirection = 0,  ///< s * tau with the largest attainable s in [0, 1]
  kYawFirst = 1,   ///< keep N if attainable alone, shrink (X, Y) by the largest common factor
  kLeastSquares = 2,  ///< the attainable force nearest tau in a weighted norm (box tables only;
                      ///< beyond the box tau is clamped into it, axis by axis)
};

/// Raw, non-owning description of a table: what a generated header or the HDF5 loader provides.
///
/// Every array comes with its buffer's length (`<array>_length`, in elements, not bytes): the
/// number of elements the pointer may be read at. TableView::Create checks every declared size
/// (thrusters, size_x/y/n, face_points, shell_count) against these lengths before it reads an
/// element, so a TableData whose sizes disagree with its buffers is refused (kBufferSize) instead
/// of being read out of bounds. A length must equal the element count the sizes imply, exactly.
/// An optional array that is nullptr must have length 0; the arrays of the other grid kind are
/// not read and their lengths are not checked.
struct TableData {
  int thrusters = 0;  ///< n, 2..kMaxThrusters
  int size_x = 0;     ///< grid points along X
  int size_y = 0;     ///< grid points along Y
  int size_n = 0;     ///< grid points along N
  const double* axis_x = nullptr;  ///< [size_x] strictly increasing, N (force units)
  std::size_t axis_x_length = 0;
  const double* axis_y = nullptr;  ///< [size_y] strictly increasing
  std::size_t axis_y_length = 0;
  const double* axis_n = nullptr;  ///< [size_n] strictly increasing, moment units
  std::size_t axis_n_length = 0;
  const double* T = nullptr;       ///< [size_x][size_y][size_n][2n] mounting-frame forces
  std::size_t T_length = 0;
  const std::int8_t* status = nullptr;  ///< [size_x][size_y][size_n] or nullptr (all optimal)
  std::size_t status_length = 0;
  const double* A = nullptr;            ///< [3][2n] allocation matrix A~
  std::size_t A_length = 0;
  const double* P = nullptr;            ///< [2n][3] its pseudoinverse
  std::size_t P_length = 0;
  const double* mount_angle = nullptr;  ///< [n] delta_i0, rad
  std::size_t mount_angle_length = 0;
  const double* max_swing = nullptr;    ///< [n] theta_bar_i, rad, in (0, pi/2]
  std::size_t max_swing_length = 0;
  const double* thrust_coefficient = nullptr;  ///< [n] k_i > 0
  std::size_t thrust_coefficient_length = 0;
  const double* max_thrust = nullptr;   ///< [n] > 0, +inf = unlimited; nullptr: every thruster unlimited
  std::size_t max_thrust_length = 0;
  const double* idle_thrust = nullptr;  ///< [n] >= 0 absolute deadband; nullptr: none
  std::size_t idle_thrust_length = 0;
  std::int8_t saturation = 0;           ///< Saturation code (used when some max_thrust is finite)
  // Grid kind shells (grid_kind 1): size_x/y/n and axis_x/y/n are not used.
  std::int8_t grid_kind = 0;            ///< 0 box, 1 shells
  int face_points = 0;                  ///< M
  const double* face_axis = nullptr;    ///< [M] face coordinates, strictly increasing, -1 .. 1
  std::size_t face_axis_length = 0;
  int shell_count = 0;                  ///< K
  const double* shells = nullptr;       ///< [K] cube-norm levels s_1 < ... < s_K
  std::size_t shells_length = 0;
  const double* scale = nullptr;        ///< [3] S_X, S_Y, S_N > 0
  std::size_t scale_length = 0;
  // Bias shells (grid_kind 2, a biased objective without thrust limits; docs/allocation.md#biased-tables):
  // the shell geometry of kind 1, with `shells` holding the levels kappa of the (|tau| : b) ratio,
  // exactly 0 < ... < 1 < ... < exactly 2.
  double bias_reference = 0.0;  ///< b_ref > 0, force units: nodes at kappa <= 1 have b = b_ref
  double bias_level = 0.0;      ///< >= 0, force units: the run-time level an Allocator starts with
  // Thruster types (docs/allocation.md#thruster-types), last so that a table without them keeps
  // its initialiser.
  /// [n] thruster types (docs/formats.md): 0 azimuth, 1 tunnel (fixed axis, signed thrust, T~y = 0),
  /// 2 azimuth-360; nullptr: every thruster an azimuth. With it, the two arrays below are required.
  const std::int8_t* type = nullptr;
  std::size_t type_length = 0;
  const double* max_reverse_thrust = nullptr;  ///< [n] tunnels: largest reverse thrust > 0; others 0
  std::size_t max_reverse_thrust_length = 0;
  const double* reverse_efficiency = nullptr;  ///< [n] tunnels: reverse thrust per n|n| relative to forward, > 0
  std::size_t reverse_efficiency_length = 0;
  // Capacity shells (grid_kind 3; every thruster limited): `shells` holds the fractions
  // 0 < rho_1 < ... < rho_K = 1 of each direction's capacity.
  const double* capacity = nullptr;  ///< [6][M][M] capacity c > 0 per face node (cube norm)
  std::size_t capacity_length = 0;
};

/// Why a TableData cannot be used.
enum class TableError : std::uint8_t {
  kNone = 0,
  kNullPointer,        ///< a required array is missing
  kThrusterCount,      ///< n outside [2, kMaxThrusters]
  kAxisTooShort,       ///< fewer than 2 points on an axis
  kAxisNotIncreasing,  ///< axis values not finite and strictly increasing, or max - min not finite
  kAxisExcludesZero,   ///< the grid box does not contain tau = 0 inside (min < 0 < max)
  kNotFinite,          ///< NaN or infinity in c, P, V2 or thruster data
  kMaxSwing,           ///< max swing outside (0, pi/2] (azimuth), not 0 (tunnel) or not pi (azimuth-360)
  kThrustCoefficient,  ///< thrust coefficient not > 0
  kStatusCode,         ///< a node status code is unknown
  kMaxThrust,          ///< max thrust not > 0 (or NaN)
  kIdleThrust,         ///< idle thrust not finite and >= 0
  kSaturationPolicy,   ///< unknown saturation policy code
  kSaturatedUnlimited, ///< a node is saturated but no thruster is limited
  kGridKind,           ///< unknown grid kind
  kFacePoints,         ///< shells: fewer than 2 face points
  kFaceAxis,           ///< shells: face axis not finite, strictly increasing from exactly -1 to exactly 1
  kShellLevels,        ///< shells: levels not finite, > 0 and strictly increasing, or none
  kScale,              ///< shells: an axis scale S_a is not finite and > 0
  kBufferSize,         ///< a declared size does not match its buffer's length (or overflows)
  kBiasLevels,         ///< bias shells: levels not exactly 0, ..., 1, ..., 2 strictly increasing
  kBiasReference,      ///< bias shells: reference or default level not finite, or not > 0 / >= 0
  kBiasLimited,        ///< bias shells: a thruster has a finite max_thrust
  kThrusterType,       ///< unknown thruster type code, or a tunnel or fixed unit without a finite max_thrust
  kReverseThrust,      ///< a tunnel's reverse thrust or efficiency not finite and > 0 (others: 0 and 1)
  kCapacity,           ///< capacity shells: a capacity not finite and > 0, a level rule, an
                       ///< unlimited thruster or a node that is not optimal
};

/// Human-readable rule for a TableError. Never throws, does not allocate.
constexpr const char* ToString(TableError e) noexcept {
  switch (e) {
    case TableError::kNone: return "valid";
    case TableError::kNullPointer: return "required array is null";
    case TableError::kThrusterCount: return "thruster count must be in [2, 16]";
    case TableError::kAxisTooShort: return "axis must have at least 2 points";
    case TableError::kAxisNotIncreasing: return "axis must be finite and strictly increasing, with a finite span max - min";
    case TableError::kAxisExcludesZero: return "axis range must contain 0 inside (min < 0 < max)";
    case TableError::kNotFinite: return "value is not finite";
    case TableError::kMaxSwing: return "max swing must be in (0, pi/2] (an azimuth), 0 (a tunnel) or pi (an azimuth-360)";
    case TableError::kThrustCoefficient: return "thrust coefficient must be > 0";
    case TableError::kStatusCode: return "unknown node status code";
    case TableError::kMaxThrust: return "max thrust must be > 0 (+inf for unlimited)";
    case TableError::kIdleThrust: return "idle thrust must be finite and >= 0";
    case TableError::kSaturationPolicy:
      return "saturation policy must be 0 (direction), 1 (yaw-first) or 2 (least-squares, box tables only)";
    case TableError::kSaturatedUnlimited: return "saturated node in a table without thrust limits";
    case TableError::kGridKind: return "grid kind must be 0 (box), 1 (shells), 2 (bias shells) or 3 (capacity shells)";
    case TableError::kFacePoints: return "shells: face points must be at least 2";
    case TableError::kFaceAxis: return "shells: face axis must be finite and strictly increasing from -1 to 1";
    case TableError::kShellLevels: return "shells: levels must be finite, > 0 and strictly increasing (at least one)";
    case TableError::kScale: return "shells: axis scales must be finite and > 0";
    case TableError::kBufferSize: return "declared size does not match the buffer length";
    case TableError::kBiasLevels: return "bias shells: levels must run strictly increasing from exactly 0 through 1 to 2";
    case TableError::kBiasReference: return "bias shells: reference level must be finite and > 0, default level >= 0";
    case TableError::kBiasLimited: return "bias shells: no thruster may have a finite max_thrust";
    case TableError::kThrusterType:
      return "thruster type must be 0 (azimuth), 1 (tunnel, with a finite max thrust), 2 (azimuth-360) or 3 (fixed, with a "
             "finite max thrust)";
    case TableError::kReverseThrust: return "a tunnel's reverse thrust and efficiency must be finite and > 0 (0 and 1 for other types)";
    case TableError::kCapacity:
      return "capacity shells: capacities finite and > 0, levels up to exactly 1, every thruster limited, every node optimal";
  }
  return "unknown error";
}

/// Result of validating a TableData: which rule failed, in which array, at which flat index.
struct TableCheck {
  TableError error = TableError::kNone;
  const char* field = "";  ///< array name, as in the HDF5 format ("table/T", "grid/X", ...)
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
    view.shells_ = data.grid_kind >= 1;
    view.bias_shells_ = data.grid_kind == 2;
    view.capacity_shells_ = data.grid_kind == 3;
    if (view.shells_) {
      view.axes_[0] = MakeAxis(data.face_axis, data.face_points);
      // Corner k = (bi, bj, bk) in bits 2, 1, 0 of a face cell (i, j) between shells k and k + 1.
      const long stride_k = 2L * data.thrusters;
      const long stride_j = static_cast<long>(data.shell_count) * stride_k;
      const long stride_i = static_cast<long>(data.face_points) * stride_j;
      for (int k = 0; k < 8; ++k) {
        view.corner_offset_[k] = (k >> 2) * stride_i + ((k >> 1) & 1) * stride_j + (k & 1) * stride_k;
      }
      for (int a = 0; a < 3; ++a) view.inv_scale_[a] = 1.0 / data.scale[a];
      view.inv_first_shell_ = view.bias_shells_ || view.capacity_shells_ ? 0.0 : 1.0 / data.shells[0];
      view.inv_bias_reference_ = view.bias_shells_ ? 1.0 / data.bias_reference : 0.0;
    } else {
      const double* axes[3] = {data.axis_x, data.axis_y, data.axis_n};
      const int sizes[3] = {data.size_x, data.size_y, data.size_n};
      for (int a = 0; a < 3; ++a) view.axes_[a] = MakeAxis(axes[a], sizes[a]);
      const long stride_n = 2L * data.thrusters;
      const long stride_y = static_cast<long>(data.size_n) * stride_n;
      const long stride_x = static_cast<long>(data.size_y) * stride_y;
      for (int k = 0; k < 8; ++k) {
        view.corner_offset_[k] = (k >> 2) * stride_x + ((k >> 1) & 1) * stride_y + (k & 1) * stride_n;
      }
      // Box: 1 / max(|min_a|, |max_a|), the scale of a small demand (Allocator::kSmallDemand).
      for (int a = 0; a < 3; ++a) {
        const double lo = view.axes_[a].lo < 0.0 ? -view.axes_[a].lo : view.axes_[a].lo;
        const double hi = view.axes_[a].hi < 0.0 ? -view.axes_[a].hi : view.axes_[a].hi;
        view.inv_scale_[a] = 1.0 / (lo > hi ? lo : hi);
      }
      view.zero_at_origin_ = BlendAtOriginIsZero(view);
    }
    view.has_nonoptimal_ = false;
    if (data.status != nullptr) {
      const long nodes = view.nodes();
      for (long k = 0; k < nodes; ++k) {
        if (data.status[k] != static_cast<std::int8_t>(NodeStatus::kOptimal)) {
          view.has_nonoptimal_ = true;
          break;
        }
      }
    }
    view.limited_ = false;
    view.has_idle_ = false;
    view.has_tunnel_ = false;
    view.has_fixed_axis_ = false;
    for (int i = 0; data.type != nullptr && i < data.thrusters; ++i) {
      view.has_tunnel_ = view.has_tunnel_ || data.type[i] == 1;
      view.has_fixed_axis_ = view.has_fixed_axis_ || data.type[i] == 1 || data.type[i] == 3;
    }
    for (int i = 0; i < data.thrusters; ++i) {
      view.limited_ = view.limited_ || (data.max_thrust != nullptr && data.max_thrust[i] < kInfinity);
      view.has_idle_ = view.has_idle_ || (data.idle_thrust != nullptr && data.idle_thrust[i] > 0.0);
    }
    return view;
  }

  /// Checks a TableData against every rule. The declared sizes are checked against the buffers'
  /// lengths before any element is read. Never throws, does not allocate.
  static TableCheck Validate(const TableData& d) noexcept {
    auto fail = [](TableError e, const char* field, long index = -1) {
      TableCheck c;
      c.error = e;
      c.field = field;
      c.index = index;
      return c;
    };
    if (d.thrusters < 2 || d.thrusters > kMaxThrusters) return fail(TableError::kThrusterCount, "layout");
    if (d.grid_kind < 0 || d.grid_kind > 3) return fail(TableError::kGridKind, "grid/kind");
    const bool shell_kind = d.grid_kind >= 1;
    const std::size_t n = static_cast<std::size_t>(d.thrusters);
    const double* axes[3] = {d.axis_x, d.axis_y, d.axis_n};
    const std::size_t axis_lengths[3] = {d.axis_x_length, d.axis_y_length, d.axis_n_length};
    const int sizes[3] = {d.size_x, d.size_y, d.size_n};
    const char* names[3] = {"grid/X", "grid/Y", "grid/N"};
    if (shell_kind) {
      if (d.face_axis == nullptr) return fail(TableError::kNullPointer, "grid/face");
      if (d.shells == nullptr) return fail(TableError::kNullPointer, "grid/shells");
      if (d.scale == nullptr) return fail(TableError::kNullPointer, "grid/scale");
      if (d.face_points < 2) return fail(TableError::kFacePoints, "grid/face");
      if (d.shell_count < (d.grid_kind == 2 ? 3 : 1)) {
        return fail(d.grid_kind == 2 ? TableError::kBiasLevels : TableError::kShellLevels, "grid/shells");
      }
      if (d.face_axis_length != static_cast<std::size_t>(d.face_points)) return fail(TableError::kBufferSize, "grid/face");
      if (d.shells_length != static_cast<std::size_t>(d.shell_count)) return fail(TableError::kBufferSize, "grid/shells");
      if (d.scale_length != 3) return fail(TableError::kBufferSize, "grid/scale");
      if (d.grid_kind == 3) {
        // 6 M M fits a long whenever the node count 6 M M K does (checked below); check it here
        // on its own, before the buffer is compared with it.
        std::size_t faces = 0;
        if (d.capacity == nullptr) return fail(TableError::kNullPointer, "grid/capacity");
        if (!CheckedProduct(6 * static_cast<std::size_t>(d.face_points), static_cast<std::size_t>(d.face_points), &faces) ||
            d.capacity_length != faces) {
          return fail(TableError::kBufferSize, "grid/capacity");
        }
      }
    } else {
      for (int a = 0; a < 3; ++a) {
        if (axes[a] == nullptr) return fail(TableError::kNullPointer, names[a]);
        if (sizes[a] < 2) return fail(TableError::kAxisTooShort, names[a]);
        if (axis_lengths[a] != static_cast<std::size_t>(sizes[a])) return fail(TableError::kBufferSize, names[a]);
      }
    }
    if (d.T == nullptr) return fail(TableError::kNullPointer, "table/T");
    if (d.A == nullptr) return fail(TableError::kNullPointer, "allocation/A");
    if (d.P == nullptr) return fail(TableError::kNullPointer, "allocation/P");
    if (d.mount_angle == nullptr) return fail(TableError::kNullPointer, "layout/mount_angle");
    if (d.max_swing == nullptr) return fail(TableError::kNullPointer, "layout/max_swing");
    if (d.thrust_coefficient == nullptr) return fail(TableError::kNullPointer, "layout/thrust_coefficient");
    // Node and element counts, refused when they do not fit a long (the view's index type).
    const long nodes = NodeCount(d);
    if (nodes < 0) return fail(TableError::kBufferSize, "table/T");
    std::size_t forces = 0;
    if (!CheckedProduct(static_cast<std::size_t>(nodes), 2 * n, &forces)) return fail(TableError::kBufferSize, "table/T");
    if (d.T_length != forces) return fail(TableError::kBufferSize, "table/T");
    const bool status_ok = d.status == nullptr ? d.status_length == 0 : d.status_length == static_cast<std::size_t>(nodes);
    if (!status_ok) return fail(TableError::kBufferSize, "table/status");
    if (d.A_length != 3 * 2 * n) return fail(TableError::kBufferSize, "allocation/A");
    if (d.P_length != 2 * n * 3) return fail(TableError::kBufferSize, "allocation/P");
    if (d.mount_angle_length != n) return fail(TableError::kBufferSize, "layout/mount_angle");
    if (d.max_swing_length != n) return fail(TableError::kBufferSize, "layout/max_swing");
    if (d.thrust_coefficient_length != n) return fail(TableError::kBufferSize, "layout/thrust_coefficient");
    if (d.max_thrust_length != (d.max_thrust == nullptr ? 0 : n)) return fail(TableError::kBufferSize, "layout/max_thrust");
    if (d.idle_thrust_length != (d.idle_thrust == nullptr ? 0 : n)) return fail(TableError::kBufferSize, "layout/idle_thrust");
    if (d.type != nullptr && d.max_reverse_thrust == nullptr) return fail(TableError::kNullPointer, "layout/max_reverse_thrust");
    if (d.type != nullptr && d.reverse_efficiency == nullptr) return fail(TableError::kNullPointer, "layout/reverse_efficiency");
    if (d.type_length != (d.type == nullptr ? 0 : n)) return fail(TableError::kBufferSize, "layout/type");
    if (d.max_reverse_thrust_length != (d.type == nullptr ? 0 : n)) return fail(TableError::kBufferSize, "layout/max_reverse_thrust");
    if (d.reverse_efficiency_length != (d.type == nullptr ? 0 : n)) return fail(TableError::kBufferSize, "layout/reverse_efficiency");

    // Every length is now known to match: the elements can be read.
    if (shell_kind) {
      if (!(d.face_axis[0] == -1.0 && d.face_axis[d.face_points - 1] == 1.0)) return fail(TableError::kFaceAxis, "grid/face");
      for (int i = 1; i < d.face_points; ++i) {
        if (!(d.face_axis[i] > d.face_axis[i - 1])) return fail(TableError::kFaceAxis, "grid/face", i);
      }
      if (d.grid_kind == 2) {
        if (d.shells[0] != 0.0 || d.shells[d.shell_count - 1] != 2.0) {
          return fail(TableError::kBiasLevels, "grid/shells");
        }
        bool one = false;
        for (int k = 1; k < d.shell_count; ++k) {
          one = one || d.shells[k] == 1.0;
          if (!(d.shells[k] > d.shells[k - 1])) return fail(TableError::kBiasLevels, "grid/shells", k);
        }
        if (!one) return fail(TableError::kBiasLevels, "grid/shells");
        if (!(d.bias_reference > 0.0 && d.bias_reference < 1e300)) {
          return fail(TableError::kBiasReference, "objective/bias_reference");
        }
        if (!(d.bias_level >= 0.0 && d.bias_level < 1e300)) return fail(TableError::kBiasReference, "objective/bias");
      } else {
        // Capacity shells may store rho = 0 as level 0 (a biased objective's allocation at tau = 0).
        const bool zero_level = d.grid_kind == 3 && d.shell_count >= 2 && d.shells[0] == 0.0;
        for (int k = 0; k < d.shell_count; ++k) {
          const bool up = k == 0 ? (d.shells[0] > 0.0 || zero_level) : d.shells[k] > d.shells[k - 1];
          if (!(up && std::isfinite(d.shells[k]))) return fail(TableError::kShellLevels, "grid/shells", k);
        }
      }
      if (d.grid_kind == 3) {
        if (d.shells[d.shell_count - 1] != 1.0) return fail(TableError::kCapacity, "grid/shells", d.shell_count - 1);
        const long faces = static_cast<long>(d.capacity_length);
        for (long q = 0; q < faces; ++q) {
          // Bounded away from 0 and infinity so that the allocator's harmonic blend (w / c) is finite.
          if (!(d.capacity[q] > 1e-300 && d.capacity[q] < 1e300)) return fail(TableError::kCapacity, "grid/capacity", q);
        }
      }
      for (int a = 0; a < 3; ++a) {
        if (!(d.scale[a] > 0.0 && std::isfinite(d.scale[a]))) return fail(TableError::kScale, "grid/scale", a);
      }
    }
    for (int a = 0; a < (shell_kind ? 0 : 3); ++a) {
      for (int i = 0; i < sizes[a]; ++i) {
        if (!std::isfinite(axes[a][i])) return fail(TableError::kAxisNotIncreasing, names[a], i);
        if (i > 0 && !(axes[a][i] > axes[a][i - 1])) return fail(TableError::kAxisNotIncreasing, names[a], i);
      }
      // Strictly inside: a demand outside the box is scaled in along its ray from 0, which never
      // enters a box with 0 on its boundary (the factor would be 0 and its inverse infinite).
      if (!(axes[a][0] < 0.0 && axes[a][sizes[a] - 1] > 0.0)) return fail(TableError::kAxisExcludesZero, names[a]);
      // A finite span keeps every difference of axis values (cell widths, v - lower node) finite.
      if (!std::isfinite(axes[a][sizes[a] - 1] - axes[a][0])) return fail(TableError::kAxisNotIncreasing, names[a]);
    }
    if (const long k = FirstNonFinite(d.T, static_cast<long>(forces)); k >= 0) return fail(TableError::kNotFinite, "table/T", k);
    if (const long k = FirstNonFinite(d.A, 3L * 2 * d.thrusters); k >= 0) return fail(TableError::kNotFinite, "allocation/A", k);
    if (const long k = FirstNonFinite(d.P, 2L * d.thrusters * 3); k >= 0) return fail(TableError::kNotFinite, "allocation/P", k);
    if (const long k = FirstNonFinite(d.mount_angle, d.thrusters); k >= 0) return fail(TableError::kNotFinite, "layout/mount_angle", k);
    constexpr double kHalfPi = 1.57079632679489661923;
    for (int i = 0; i < d.thrusters; ++i) {
      const std::int8_t type = d.type != nullptr ? d.type[i] : 0;
      if (type < 0 || type > 3) return fail(TableError::kThrusterType, "layout/type", i);
      const bool axis = type == 1 || type == 3;  // tunnel, fixed: T~x on the mount axis
      const bool swing_ok = type == 0 ? d.max_swing[i] > 0.0 && d.max_swing[i] <= kHalfPi
                                      : d.max_swing[i] == (axis ? 0.0 : 2.0 * kHalfPi);
      if (!swing_ok) return fail(TableError::kMaxSwing, "layout/max_swing", i);
      if (axis && !(d.max_thrust != nullptr && d.max_thrust[i] > 0.0 && d.max_thrust[i] < kInfinity)) {
        return fail(TableError::kThrusterType, "layout/max_thrust", i);
      }
      if (d.type != nullptr) {
        const double rev = d.max_reverse_thrust[i];
        const double eff = d.reverse_efficiency[i];
        const bool rev_ok = type == 1 ? rev > 0.0 && rev < kInfinity && eff > 0.0 && eff < kInfinity : rev == 0.0 && eff == 1.0;
        if (!rev_ok) return fail(TableError::kReverseThrust, "layout/max_reverse_thrust", i);
      }
      if (!(d.thrust_coefficient[i] > 0.0 && std::isfinite(d.thrust_coefficient[i]))) {
        return fail(TableError::kThrustCoefficient, "layout/thrust_coefficient", i);
      }
      if (d.max_thrust != nullptr && !(d.max_thrust[i] > 0.0)) return fail(TableError::kMaxThrust, "layout/max_thrust", i);
      if (d.idle_thrust != nullptr && !(d.idle_thrust[i] >= 0.0 && std::isfinite(d.idle_thrust[i]))) {
        return fail(TableError::kIdleThrust, "layout/idle_thrust", i);
      }
    }
    // least-squares (2) is defined on box grids only: its targets are not radial.
    if (d.saturation < 0 || d.saturation > 2 || (d.saturation == 2 && d.grid_kind != 0)) {
      return fail(TableError::kSaturationPolicy, "saturation_policy");
    }
    bool limited = false;
    for (int i = 0; i < d.thrusters; ++i) limited = limited || (d.max_thrust != nullptr && d.max_thrust[i] < kInfinity);
    if (limited && d.grid_kind == 2) return fail(TableError::kBiasLimited, "layout/max_thrust");
    if (d.grid_kind == 3) {
      for (int i = 0; i < d.thrusters; ++i) {
        if (d.max_thrust == nullptr || !(d.max_thrust[i] < kInfinity)) return fail(TableError::kCapacity, "layout/max_thrust", i);
      }
      for (long k = 0; d.status != nullptr && k < nodes; ++k) {
        if (d.status[k] != 0) return fail(TableError::kCapacity, "table/status", k);
      }
    }
    if (d.status != nullptr) {
      for (long k = 0; k < nodes; ++k) {
        if (d.status[k] < 0 || d.status[k] > 2) return fail(TableError::kStatusCode, "table/status", k);
        if (d.status[k] == 2 && !limited) return fail(TableError::kSaturatedUnlimited, "table/status", k);
      }
    }
    return TableCheck{};
  }

  constexpr bool valid() const noexcept { return valid_; }
  constexpr const TableData& data() const noexcept { return data_; }
  constexpr int thrusters() const noexcept { return data_.thrusters; }
  constexpr long nodes() const noexcept { return NodeCount(data_); }
  /// Number of nodes a TableData describes (box: size_x size_y size_n; shells: 6 M M K), or -1
  /// when a size is negative or the product does not fit a long.
  static constexpr long NodeCount(const TableData& d) noexcept {
    const int f[4] = {d.grid_kind != 0 ? 6 : d.size_x, d.grid_kind != 0 ? d.face_points : d.size_y,
                      d.grid_kind != 0 ? d.face_points : d.size_n, d.grid_kind != 0 ? d.shell_count : 1};
    std::size_t count = 1;
    for (int v : f) {
      if (v < 0 || !CheckedProduct(count, static_cast<std::size_t>(v), &count)) return -1;
    }
    return static_cast<long>(count);
  }
  /// True for a shell table (grid kind 1, 2 or 3).
  constexpr bool shells() const noexcept { return shells_; }
  /// True for a capacity-shell table (grid kind 3): levels are fractions of each direction's capacity.
  constexpr bool capacity_shells() const noexcept { return capacity_shells_; }
  /// True for a bias-shell table (grid kind 2): the bias level is a run-time setting.
  constexpr bool bias_shells() const noexcept { return bias_shells_; }
  /// Bias shells: 1 / b_ref.
  constexpr double inv_bias_reference() const noexcept { return inv_bias_reference_; }
  /// Shells: 1 / S_a. Box: 1 / max(|min_a|, |max_a|).
  constexpr double inv_scale(int a) const noexcept { return inv_scale_[a]; }
  /// Box: the table's blend at tau = 0 is exactly the zero allocation (false for a biased table,
  /// whose nodes near 0 hold the bias allocation b B). Only then may a tiny demand be scaled up.
  constexpr bool zero_at_origin() const noexcept { return zero_at_origin_; }
  /// Shells: 1 / s_1 (the first shell level).
  constexpr double inv_first_shell() const noexcept { return inv_first_shell_; }
  /// Shells: flat node index of (face, i, j, shell k).
  constexpr long ShellNodeIndex(int face, int i, int j, int k) const noexcept {
    return ((static_cast<long>(face) * data_.face_points + i) * data_.face_points + j) * data_.shell_count + k;
  }
  /// True when some node is stored as infeasible or saturated (then the allocator checks the
  /// status of the cell's corners).
  constexpr bool has_nonoptimal() const noexcept { return has_nonoptimal_; }
  /// True when some thruster has a finite max_thrust: tau outside the box is saturated by the
  /// table's policy instead of scaled.
  constexpr bool limited() const noexcept { return limited_; }
  /// True when some thruster is a tunnel.
  constexpr bool has_tunnel() const noexcept { return has_tunnel_; }
  /// Thruster i is a tunnel: fixed axis along its mount, signed thrust, T~y = 0.
  constexpr bool tunnel(int i) const noexcept { return data_.type != nullptr && data_.type[i] == 1; }
  /// True when some thruster is a tunnel or a fixed unit (its command is converted differently).
  constexpr bool has_fixed_axis() const noexcept { return has_fixed_axis_; }
  /// Thruster i is a tunnel or a fixed unit (type 3: thrust >= 0 only, max_reverse_thrust 0): its
  /// thrust is T~x on its mount axis, T~y = 0.
  constexpr bool fixed_axis(int i) const noexcept {
    return data_.type != nullptr && (data_.type[i] == 1 || data_.type[i] == 3);
  }
  /// True when some thruster has an idle_thrust deadband.
  constexpr bool has_idle() const noexcept { return has_idle_; }
  constexpr Saturation saturation() const noexcept { return static_cast<Saturation>(data_.saturation); }
  /// Lower and upper bound of the grid box along axis a (0 = X, 1 = Y, 2 = N).
  constexpr double lower(int a) const noexcept { return axes_[a].lo; }
  constexpr double upper(int a) const noexcept { return axes_[a].hi; }
  /// Box: the largest alpha in (0, 1] with alpha tau_a inside [lower(a), upper(a)] on the first
  /// `axes` axes (1 when tau is inside; tau finite; 0 or -0 when a bound at exactly 0 is crossed).
  constexpr double BoxFactor(const double tau[3], int axes = 3) const noexcept {
    // (Plain comparisons instead of std::fmin, a library call.)
    double alpha = 1.0;
    for (int a = 0; a < axes; ++a) {
      if (tau[a] > axes_[a].hi) {
        const double s = axes_[a].hi / tau[a];
        alpha = s < alpha ? s : alpha;
      }
      if (tau[a] < axes_[a].lo) {
        const double s = axes_[a].lo / tau[a];
        alpha = s < alpha ? s : alpha;
      }
    }
    return alpha;
  }
  /// True when axis a is uniform, so that its cell is found in O(1).
  constexpr bool uniform(int a) const noexcept { return axes_[a].uniform; }
  /// True when axis a is uniform and every node's position maps to its own index exactly, so that
  /// Locate() takes the cell as the integer part, with no comparison against the nodes.
  constexpr bool exact_cells(int a) const noexcept { return axes_[a].exact != Exact::kNo; }

  /// Flat node index of grid node (ix, iy, in), row-major (N fastest).
  constexpr long NodeIndex(int ix, int iy, int in) const noexcept {
    return (static_cast<long>(ix) * data_.size_y + iy) * data_.size_n + in;
  }
  /// Offset in doubles, within T, from a cell's lower corner to its corner k = (bx, by, bn) in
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
    if (ax.exact != Exact::kNo) {
      // Every node's own position maps to its index exactly (checked in MakeAxis), and the map is
      // monotone in v: the cell is the integer part and the fraction the rest, with no search and
      // no load. A node gives exactly 0, the box's upper end exactly 1; a v that rounds onto node
      // k + 1 from below takes that node's value, the limit of cell k (a round-off difference).
      const double f = ax.exact == Exact::kProduct ? (v - ax.lo) * ax.inv_step : (v - ax.lo) / ax.step;
      k = f > 0.0 ? (f < last ? static_cast<int>(f) : last) : 0;  // (a NaN f cannot reach the cast)
      frac = f - k;
    } else if (ax.uniform) {
      const double f = (v - ax.lo) * ax.inv_step;
      k = f > 0.0 ? (f < last ? static_cast<int>(f) : last) : 0;  // (a NaN f cannot reach the cast)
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
  // How a uniform axis maps v to its cell: kProduct when (v_i - lo) * (1 / step) is exactly i at
  // every node, kQuotient when (v_i - lo) / step is, kNo otherwise (then the cell is settled by
  // comparing against the nodes, or searched).
  enum class Exact : unsigned char { kNo, kProduct, kQuotient };

  struct Axis {
    const double* v = nullptr;
    int size = 0;
    double lo = 0.0;
    double hi = 0.0;
    double inv_step = 0.0;
    double step = 0.0;
    bool uniform = false;
    Exact exact = Exact::kNo;
  };

  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

  // *out = a * b; false (and *out unchanged) when the product exceeds the largest long.
  static constexpr bool CheckedProduct(std::size_t a, std::size_t b, std::size_t* out) noexcept {
    constexpr std::size_t kMax = static_cast<std::size_t>(std::numeric_limits<long>::max());
    if (a != 0 && b > kMax / a) return false;
    *out = a * b;
    return true;
  }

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
    // A subnormal step has no finite inverse: such an axis is searched, not computed.
    ax.uniform = std::isfinite(ax.inv_step);
    for (int i = 0; ax.uniform && i < size; ++i) {
      if (!(std::fabs(v[i] - (ax.lo + i * step)) <= kUniformTolerance * span)) {
        ax.uniform = false;
        break;
      }
    }
    ax.step = step;
    if (ax.uniform) {
      bool product = true;
      bool quotient = true;
      for (int i = 0; i < size; ++i) {
        const double d = v[i] - ax.lo;
        product = product && d * ax.inv_step == static_cast<double>(i);
        quotient = quotient && d / step == static_cast<double>(i);
      }
      ax.exact = product ? Exact::kProduct : (quotient ? Exact::kQuotient : Exact::kNo);
    }
    return ax;
  }

  // Box: whether the trilinear blend at tau = 0 is exactly zero (the corners the origin uses, with
  // non-zero weight, all store T~ = 0).
  static bool BlendAtOriginIsZero(const TableView& view) noexcept {
    int cell[3];
    double frac[3];
    for (int a = 0; a < 3; ++a) view.Locate(a, 0.0, &cell[a], &frac[a]);
    const long kM = 2L * view.data_.thrusters;
    const long node = view.NodeIndex(cell[0], cell[1], cell[2]);
    for (int k = 0; k < 8; ++k) {
      const double wx = (k & 4) ? frac[0] : 1.0 - frac[0];
      const double wy = (k & 2) ? frac[1] : 1.0 - frac[1];
      const double wn = (k & 1) ? frac[2] : 1.0 - frac[2];
      if (wx * wy * wn == 0.0) continue;
      const double* t = view.data_.T + node * kM + view.corner_offset_[k];
      for (long j = 0; j < kM; ++j) {
        if (t[j] != 0.0) return false;
      }
    }
    return true;
  }

  TableData data_{};
  Axis axes_[3]{};  // box: X, Y, N; shells: [0] is the face axis
  double inv_scale_[3] = {};
  double inv_first_shell_ = 1.0;
  double inv_bias_reference_ = 0.0;
  bool shells_ = false;
  bool bias_shells_ = false;
  bool capacity_shells_ = false;
  long corner_offset_[8] = {};
  bool valid_ = false;
  bool has_nonoptimal_ = false;
  bool limited_ = false;
  bool has_idle_ = false;
  bool has_tunnel_ = false;
  bool has_fixed_axis_ = false;
  bool zero_at_origin_ = false;
};

}  // namespace thrustlut
