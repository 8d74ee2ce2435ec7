// An owning allocation table: what the generator builds and the HDF5 loader returns. It exposes a
// runtime TableData/TableView over its own arrays (format: docs/formats.md, HDF5 format v2; v1
// files are converted when loaded).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/table_view.hpp"

namespace thrustlut {

/// Version of this build (project VERSION in the top-level CMakeLists.txt), written into tables and headers.
const char* Version();

/// SHA-256 (hex) of the canonical serialisation of a layout (docs/formats.md, format v2): names,
/// positions, angles in rad, coefficients, thrust limits and deadbands as exact little-endian
/// doubles, then the polygon chords and the saturation policy (and, only when some thruster is not an
/// azimuth, the types and the tunnels' reverse values). The layout name, description and
/// grid are not part of it; reformatting the YAML does not change it. The domain string differs
/// from v1's, so a v1 hash never matches a v2 layout.
std::string LayoutSha256(const Layout& layout);
/// The format-v1 hash (thrusters' geometry and coefficients only), to verify v1 files.
std::string LayoutSha256V1(const Layout& layout);

/// The per-node arrays of one slice of a table (box: one X-slice, [ny][nn]; shells: one face,
/// [M][M][K]), laid out as the table's arrays are. Generation streams a table slice by slice.
struct TableSlice {
  std::vector<double> T;              ///< [slice nodes][2n]
  std::vector<std::int8_t> status;    ///< [slice nodes]
  std::vector<std::int8_t> path;
  std::vector<std::int32_t> iterations;
  std::vector<double> objective, max_violation, kkt_residual, scale;
  std::vector<double> target;         ///< [slice nodes][3]
  /// Sizes every array for `nodes` nodes of a layout with `thrusters` thrusters.
  void Resize(long nodes, int thrusters);
};

struct Table {
  Layout layout;              ///< thrusters and grid (grid points as in the axes below)
  std::string generator;      ///< "thrustlut <version>"
  std::string solver;         ///< solver that produced the non-continuation nodes
  std::string layout_sha256;  ///< LayoutSha256(layout)
  RowMatrix A, P, V2, G;      ///< [3][2n], [2n][3], [2n][2n-3], [R][2n] (R = sector + chord rows)
  Eigen::VectorXd h;          ///< [R]: G T~ <= h
  std::vector<int> chords;    ///< [n] polygon chords per thruster (0 = unlimited)
  std::vector<double> axis_x, axis_y, axis_n;  ///< box: the node values; shells: {min, max} per axis
  /// Shells (layout.grid.kind): face coordinates [M], shell levels [K], axis scales S [3].
  std::vector<double> face_axis, shells;
  double scale_axes[3] = {1.0, 1.0, 1.0};
  /// Capacity shells (grid.radial capacity-fraction): c(p) per face node [6][M][M], the direction
  /// policy's largest attainable cube norm along p; `shells` then holds the fractions rho_k (last 1).
  std::vector<double> capacity;
  std::vector<double> T;              ///< [nodes][2n] mounting-frame forces (the payload)
  std::vector<double> c;              ///< [nx][ny][nn][m] null-space coefficients V2^T T~ (not stored in v2)
  std::vector<std::int8_t> status;    ///< [nx][ny][nn] NodeStatus
  std::vector<std::int8_t> path;      ///< [nx][ny][nn] NodePath
  std::vector<std::int32_t> iterations;
  std::vector<double> objective, max_violation, kkt_residual;  ///< |T~|^2, max (G T~ - h)_+, KKT
  std::vector<double> scale;          ///< [nx][ny][nn] saturation factor (1 unless saturated)
  std::vector<double> target;         ///< [nx][ny][nn][3] the force A~ T~ the node produces
  /// Per-thruster arrays in the order of layout.thrusters (kept for the runtime view).
  std::vector<double> mount_angle, max_swing, thrust_coefficient, max_thrust, idle_thrust, weight,
      swing_weight;
  /// Thruster types (ThrusterType codes), tunnels' reverse ratings and efficiencies; filled only
  /// when some thruster is not an azimuth (layout.typed()), empty otherwise (the runtime's default).
  std::vector<std::int8_t> type;
  std::vector<double> max_reverse_thrust, reverse_efficiency;
  /// Biased objective: the bias allocation B [2n] (largest thrust 1); empty otherwise.
  std::vector<double> bias_pattern;
  /// Bias-shell tables: the reference level b_ref (force units) of the levels kappa in `shells`
  /// (docs/allocation.md#biased-tables); 0 otherwise.
  double bias_reference = 0.0;
  int loaded_version = 0;  ///< format version of the file it was loaded from (0: built in memory)

  int thrusters() const { return static_cast<int>(layout.thrusters.size()); }
  int null_dim() const { return layout.null_dim(); }
  bool is_shells() const { return layout.grid.kind == GridKind::kShells; }
  /// A shell table of a biased objective without thrust limits: `shells` holds the levels kappa
  /// in [0, 2] of the (|tau| : b) ratio (kappa = |tau|_c / b_ref at b = b_ref up to 1, then
  /// 2 - b / b_ref at |tau|_c = 1).
  bool is_bias_shells() const {
    return is_shells() && layout.objective.kind == ObjectiveKind::kBiased && !layout.limited();
  }
  /// Shells whose levels are fractions of each direction's capacity (grid kind 3 at run time).
  bool is_capacity_shells() const { return is_shells() && layout.grid.radial == Radial::kCapacityFraction; }
  /// Capacity shells: flat index of face node (face, i, j) in `capacity`.
  long FaceIndex(int face, int i, int j) const {
    const long m = static_cast<long>(face_axis.size());
    return (static_cast<long>(face) * m + i) * m + j;
  }
  long nodes() const {
    return is_shells() ? 6L * static_cast<long>(face_axis.size() * face_axis.size() * shells.size())
                       : static_cast<long>(axis_x.size() * axis_y.size() * axis_n.size());
  }
  /// Shells: flat node index of (face, i, j, shell k).
  long ShellIndex(int face, int i, int j, int k) const {
    const long m = static_cast<long>(face_axis.size());
    return ((static_cast<long>(face) * m + i) * m + j) * static_cast<long>(shells.size()) + k;
  }
  /// Shells: the unit-cube direction p of face f at face indices (i, j) (exact: +-1 and face values).
  Eigen::Vector3d FaceDirection(int face, int i, int j) const;
  /// Flat node index of (ix, iy, in), row-major.
  long Index(int ix, int iy, int in) const {
    return (static_cast<long>(ix) * static_cast<long>(axis_y.size()) + iy) * static_cast<long>(axis_n.size()) + in;
  }

  /// Slices a table is generated and written in: box: X points; shells: 6 faces.
  long slices() const { return is_shells() ? 6L : static_cast<long>(axis_x.size()); }
  /// Nodes per slice; slice s holds the flat node indices [s * slice_nodes(), (s + 1) * slice_nodes()).
  long slice_nodes() const { return slices() > 0 ? nodes() / slices() : 0; }
  /// Copies slice s of the per-node arrays into *out (the arrays must be filled).
  void CopySlice(long s, TableSlice* out) const;
  /// Copies `slice` into slice s of the per-node arrays (sized for nodes() on first use).
  void StoreSlice(long s, const TableSlice& slice);

  /// Grid node tau of flat index k.
  Eigen::Vector3d TauAt(long k) const;
  /// Fills the per-thruster arrays from layout.
  void SyncThrusterArrays();
  /// The bias level b of node k's problem (force units; 0 unless the objective is biased).
  double BiasAt(long k) const;
  /// Recomputes c = V2^T W (T~ - b B) from T (V2^T W V2 = I, V2^T W P = 0; docs/allocation.md#objectives).
  void SyncCoefficients();
  /// Runtime description pointing into this object (valid while it lives and is not resized).
  TableData Data() const;
};

}  // namespace thrustlut
