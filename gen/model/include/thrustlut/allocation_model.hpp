// The allocation model (docs/allocation.md; paper 001 §2.1–2.2): A~, its SVD, P, V2, and the
// half-planes G T~ <= h of every thruster's allowed set: the two sector edges, and for a thruster
// with max_thrust the chords of its inscribed thrust polygon (docs/allocation.md#thrust-limits).
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The degrees of freedom a force matrix cannot give, in words ("yaw", "sway and yaw"): the left
/// singular vectors u_j, j >= rank, each named by its largest component. `U` is the 3x3 left
/// singular basis of the force columns with the yaw row divided by a lever arm (so that the three
/// components are comparable), `rank` how many singular values count.
std::string LostDegreesOfFreedom(const Eigen::Matrix3d& U, int rank);

/// A~ = U [S1 0] [V1 V2]^T and everything derived from it, for one layout.
class AllocationModel {
 public:
  /// Computes A~, its SVD, P = V1 S1^-1 U^T, V2 and G from the layout. Throws InputError when A~ has
  /// rank < 3 (the message gives the singular values).
  explicit AllocationModel(const Layout& layout);

  /// Same A~ and G, but with P and V2 as stored in a table (docs/allocation.md#facts, fact 3: a table
  /// is meaningful only with the V2 it was made with). Sizes must match; the caller checks the values.
  AllocationModel(const Layout& layout, const RowMatrix& P, const RowMatrix& V2);

  int thrusters() const { return n_; }
  /// m = 2n - 3 - tunnels: a tunnel's T~y is not a variable (docs/allocation.md#thruster-types).
  int null_dim() const { return null_dim_; }
  /// Type of thruster i.
  ThrusterType type(int i) const { return types_[static_cast<size_t>(i)]; }
  /// A tunnel or a fixed unit: its thrust is T~x on the mount axis (T~y is not a variable).
  bool fixed_axis(int i) const { return type(i) == ThrusterType::kTunnel || type(i) == ThrusterType::kFixed; }
  /// Tunnel i's largest reverse thrust (0 for the other types).
  double max_reverse_thrust(int i) const { return max_reverse_[static_cast<size_t>(i)]; }
  /// Components of T~ that are variables (all but the tunnels' T~y), in order.
  const std::vector<int>& free_components() const { return free_; }

  const RowMatrix& A() const { return A_; }    ///< [3][2n]
  /// [2n][3] the weighted pseudoinverse Sigma (A~ Sigma)^+ (the pseudoinverse with unit weights).
  const RowMatrix& P() const { return P_; }
  /// [2n][2n-3] Sigma times an orthonormal basis of the null space of A~ Sigma (Sigma =
  /// diag(w^-1/2)): A~ V2 = 0 and V2^T W V2 = I; orthonormal with unit weights.
  const RowMatrix& V2() const { return V2_; }
  /// [R][2n]: rows 2i, 2i+1 are thruster i's sector edges (R >= 2n) — a tunnel's segment ends
  /// T~x <= max_thrust, -T~x <= max_reverse_thrust; zero rows for an azimuth-360 — then the polygon
  /// chords of every limited thruster, thruster by thruster. G T~ <= h.
  const RowMatrix& G() const { return G_; }
  const Eigen::VectorXd& h() const { return h_; }  ///< [R]: 0 for sector rows, T_max cos(pi/k') for chords
  /// Thruster of row r of G.
  int thruster_of_g_row(int r) const { return g_thruster_[static_cast<size_t>(r)]; }
  /// Chords of thruster i's polygon (0 for an unlimited thruster).
  int chords(int i) const { return chords_[static_cast<size_t>(i)]; }
  /// Vertices of thruster i's allowed set in its mounting frame (origin, then the polygon's corners
  /// on the circle of radius max_thrust); empty for an unlimited thruster.
  std::vector<Eigen::Vector2d> Vertices(int i) const;
  /// Largest and smallest attainable X, Y, N each on its own (the attainable set's bounding box);
  /// only meaningful when every thruster is limited.
  Eigen::Vector3d AttainableMax() const;
  Eigen::Vector3d AttainableMin() const;
  bool limited() const { return limited_; }
  /// Singular values of A~ Sigma (of A~ with unit weights).
  const Eigen::Vector3d& singular_values() const { return sigma_; }

  /// The constraints in c-space, G_r (P tau + V2 c) <= h_r written as B c <= D tau + e, one row per
  /// distinct half-plane (for theta_bar = pi/2 the two rows of a thruster coincide; only one is kept,
  /// since a duplicated active row makes the KKT system singular).
  const RowMatrix& B() const { return B_; }  ///< [rows][2n-3]
  const RowMatrix& D() const { return D_; }  ///< [rows][3]
  const Eigen::VectorXd& e() const { return e_; }  ///< [rows]: h of the row
  int rows() const { return static_cast<int>(B_.rows()); }
  /// Row of G that constraint row r comes from.
  int g_row(int r) const { return g_row_[static_cast<size_t>(r)]; }
  /// Thruster of constraint row r.
  int thruster_of_row(int r) const { return g_thruster_[static_cast<size_t>(g_row_[static_cast<size_t>(r)])]; }

  /// T~ = P tau + V2 c + b B (paper 001 eq. (2); b B = 0 unless SetBias was called).
  Eigen::VectorXd Thrust(const Eigen::Vector3d& tau, const Eigen::VectorXd& c) const;
  /// The c of an allocation: V2^T W (T~ - b B) (= V2^T T~ without weights and bias).
  Eigen::VectorXd Coefficients(const Eigen::VectorXd& thrust) const;

  /// Biased objective (docs/allocation.md#objectives): min sum_i w_i |T~_i - b B_i|^2. Sets b B
  /// ([2n], produces no force: A~ b B = 0) and shifts the constraint offsets: the QP variable
  /// becomes the c of T~ - b B, so the node QP keeps its form min |c|^2, B c <= D tau + e.
  void SetBias(const Eigen::VectorXd& bias);
  const Eigen::VectorXd& bias() const { return bias_; }  ///< [2n] b B (zero without bias)
  /// The node problem's objective of an allocation: sum_i w_i |T~_i - b B_i|^2 (|T~|^2 without
  /// weights and bias), or sum_i |T~_i|^(3/2) / sqrt(k_i) for the power objective.
  double Objective(const Eigen::VectorXd& thrust) const;
  /// T_max of thruster i (force units; infinity for an unlimited thruster).
  double max_thrust(int i) const { return max_thrust_[static_cast<size_t>(i)]; }
  /// Thruster i has a max_thrust.
  bool limited_thruster(int i) const { return std::isfinite(max_thrust_[static_cast<size_t>(i)]); }
  /// theta_bar of thruster i, rad.
  double max_swing(int i) const { return max_swing_[static_cast<size_t>(i)]; }
  /// [n] k_i of T = k n|n| (the power objective weighs thrust i by 1 / sqrt(k_i)).
  const Eigen::VectorXd& thrust_coefficients() const { return k_; }
  /// The layout's objective kind.
  ObjectiveKind objective() const { return objective_; }
  /// [2n] w_i per component (1 without weights): the objective is sum w |T~ - b B|^2.
  const Eigen::VectorXd& weights() const { return weight_; }

  /// Vertices of the attainable set's face that `g` supports: the p in the set maximising g . p, as a
  /// sum of each thruster's vertex that maximises its share (the set is the thrusters' polygons'
  /// Minkowski sum mapped by A~); only meaningful when every thruster is limited.
  Eigen::Vector3d SupportPoint(const Eigen::Vector3d& g) const;
  /// A point of the attainable set's relative interior: A~ applied to each polygon's vertex mean.
  Eigen::Vector3d InteriorPoint() const;
  /// The layout's least-squares saturation weights (w_X, w_Y, w_N).
  const std::array<double, 3>& saturation_weights() const { return saturation_weights_; }

  /// Singular values below this fraction of the largest count as zero (rank test).
  static constexpr double kRankTolerance = 1e-9;

 private:
  void BuildAG(const Layout& layout);
  void BuildConstraints();

  Eigen::Vector3d Support(double sign) const;
  // The columns of A (3 x 2n) of the free components; M (free x k) with zero rows put back at the
  // tunnels' T~y (2n x k). Both the identity without tunnels.
  Eigen::MatrixXd Reduced(const Eigen::MatrixXd& A) const;
  Eigen::MatrixXd Expanded(const Eigen::MatrixXd& M) const;

  int n_ = 0;
  RowMatrix A_, P_, V2_, G_, B_, D_;
  Eigen::VectorXd h_, e_;
  Eigen::VectorXd sigma_w_, weight_, bias_;  // [2n] w^-1/2, w, b B
  Eigen::VectorXd k_;                         // [n] thrust coefficients
  ObjectiveKind objective_ = ObjectiveKind::kQuadratic;
  Eigen::Vector3d sigma_ = Eigen::Vector3d::Zero();
  std::vector<int> g_row_, g_thruster_, chords_;
  std::vector<double> max_swing_, max_thrust_, max_reverse_;
  std::vector<ThrusterType> types_;
  std::vector<int> free_;
  int null_dim_ = 0;
  bool limited_ = false;
  bool weighted_ = false;
  bool biased_ = false;
  std::array<double, 3> saturation_weights_{{1.0, 1.0, 1.0}};
};

}  // namespace thrustlut
