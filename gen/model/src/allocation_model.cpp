#include "thrustlut/allocation_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace thrustlut {
namespace {
constexpr double kHalfPi = 1.57079632679489661923;
}

std::string LostDegreesOfFreedom(const Eigen::Matrix3d& U, int rank) {
  const char* axis[3] = {"surge", "sway", "yaw"};
  bool lost[3] = {false, false, false};
  for (int j = std::max(rank, 0); j < 3; ++j) {
    int a = 0;
    U.col(j).cwiseAbs().maxCoeff(&a);
    lost[a] = true;
  }
  std::string out;
  const int count = static_cast<int>(lost[0]) + static_cast<int>(lost[1]) + static_cast<int>(lost[2]);
  int said = 0;
  for (int a = 0; a < 3; ++a) {
    if (!lost[a]) continue;
    if (said > 0) out += said == count - 1 ? " and " : ", ";
    out += axis[a];
    ++said;
  }
  return out;
}

AllocationModel::AllocationModel(const Layout& layout) {
  BuildAG(layout);
  // Weights (docs/allocation.md#objectives): with Sigma = diag(w_i^-1/2) per thruster, the SVD of
  // A~ Sigma gives P_w, V2_w with sum_i w_i |T~_i|^2 = |P_w tau|^2 + |c|^2 for T~ = Sigma (P_w tau +
  // V2_w c). P = Sigma P_w and V2 = Sigma V2_w keep T~ = P tau + V2 c and the node QP min |c|^2 as
  // they are; with every weight 1, Sigma = I and nothing changes (bit for bit).
  // One-off SVD on a dynamic matrix (a fixed-size JacobiSVD trips a GCC 12 false warning).
  // A tunnel's T~y is not a variable (docs/allocation.md#thruster-types): the SVD is of the columns
  // that are, and P and V2 get exact zero rows at the tunnels' T~y, so that every T~ = P tau + V2 c,
  // every blend of such T~ and the pseudoinverse have T~y = 0 exactly. Without tunnels the reduced
  // matrix is A~ Sigma itself (the same bits as before).
  const Eigen::MatrixXd A = Reduced(A_ * sigma_w_.asDiagonal());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Fewer than three free columns (two tunnels) have fewer singular values: the missing ones are 0.
  sigma_ = Eigen::Vector3d::Zero();
  for (Eigen::Index j = 0; j < std::min<Eigen::Index>(3, svd.singularValues().size()); ++j) sigma_(j) = svd.singularValues()(j);
  if (!(sigma_(2) > kRankTolerance * sigma_(0))) {
    // Which degree of freedom is lost, from the force columns with the yaw row over the largest
    // lever arm (comparable components).
    double lever = 0.0;
    for (const Thruster& t : layout.thrusters) lever = std::max(lever, std::hypot(t.x, t.y));
    Eigen::MatrixXd scaled = A;
    if (lever > 0.0) scaled.row(2) /= lever;
    const Eigen::JacobiSVD<Eigen::MatrixXd> named(scaled, Eigen::ComputeFullU);
    int rank = 0;
    for (Eigen::Index j = 0; j < named.singularValues().size(); ++j) {
      rank += named.singularValues()(j) > kRankTolerance * named.singularValues()(0) ? 1 : 0;
    }
    std::ostringstream s;
    s.precision(6);
    s << layout.source << ": the allocation matrix A~ has rank < 3 (singular values " << sigma_(0) << ", "
      << sigma_(1) << ", " << sigma_(2) << "; the smallest must exceed " << kRankTolerance
      << " x the largest): the thrusters cannot produce " << LostDegreesOfFreedom(named.matrixU(), rank)
      << " (add or turn a thruster so that it can)";
    throw InputError(s.str());
  }
  const Eigen::MatrixXd& U = svd.matrixU();
  const Eigen::MatrixXd& V = svd.matrixV();
  // P = V1 S1^-1 U^T (paper 001 §2.2, eq. (2), first term).
  P_ = sigma_w_.asDiagonal() * Expanded(V.leftCols(3) * sigma_.cwiseInverse().asDiagonal() * U.transpose());
  V2_ = sigma_w_.asDiagonal() * Expanded(V.rightCols(null_dim()));
  BuildConstraints();
}

Eigen::MatrixXd AllocationModel::Reduced(const Eigen::MatrixXd& A) const {
  if (free_.size() == static_cast<size_t>(A.cols())) return A;
  Eigen::MatrixXd out(A.rows(), static_cast<Eigen::Index>(free_.size()));
  for (size_t j = 0; j < free_.size(); ++j) out.col(static_cast<Eigen::Index>(j)) = A.col(free_[j]);
  return out;
}

Eigen::MatrixXd AllocationModel::Expanded(const Eigen::MatrixXd& M) const {
  if (free_.size() == static_cast<size_t>(2 * n_)) return M;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(2 * n_, M.cols());
  if (M.cols() == 0) return out;  // V2 of a null space {0}: no row to copy (a row of no columns has no data)
  for (size_t j = 0; j < free_.size(); ++j) out.row(free_[j]) = M.row(static_cast<Eigen::Index>(j));
  return out;
}

AllocationModel::AllocationModel(const Layout& layout, const RowMatrix& P, const RowMatrix& V2) {
  BuildAG(layout);
  const Eigen::MatrixXd A = Reduced(A_ * sigma_w_.asDiagonal());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  sigma_ = Eigen::Vector3d::Zero();  // as above: fewer than three free columns leave zeros
  for (Eigen::Index j = 0; j < std::min<Eigen::Index>(3, svd.singularValues().size()); ++j) sigma_(j) = svd.singularValues()(j);
  if (P.rows() != 2 * n_ || P.cols() != 3 || V2.rows() != 2 * n_ || V2.cols() != null_dim()) {
    throw InputError(layout.source + ": stored P or V2 has the wrong shape for " + std::to_string(n_) + " thrusters");
  }
  P_ = P;
  V2_ = V2;
  BuildConstraints();
}

int PolygonChords(const Thruster& t, int chords_per_turn) {
  if (!t.limited() || t.fixed_axis()) return 0;  // a tunnel's segment has its two ends as rows 2i, 2i+1
  // Chords over the arc [-theta_bar, theta_bar]: as many as a full turn of `chords_per_turn` has
  // over that arc, at least one. (A tiny tolerance keeps 90 deg at exactly chords/2.)
  const double k = std::ceil(chords_per_turn * (2.0 * t.max_swing) / (4.0 * kHalfPi) - 1e-9);
  return std::max(1, static_cast<int>(k));
}

void AllocationModel::BuildAG(const Layout& layout) {
  // A non-convex allowed set has no single model: each combination of its pieces has one
  // (CombinationLayout, docs/allocation.md#combinations).
  for (const Thruster& t : layout.thrusters) {
    if (t.pieced()) {
      throw InputError(layout.source + ": thruster \"" + t.name +
                       "\" has a non-convex allowed set (forbidden zones or a sector wider than 90 deg): it is "
                       "served by a combination set, one convex model per combination of pieces");
    }
  }
  n_ = static_cast<int>(layout.thrusters.size());
  A_ = RowMatrix::Zero(3, 2 * n_);
  chords_.clear();
  max_swing_.clear();
  max_thrust_.clear();
  max_reverse_.clear();
  types_.clear();
  free_.clear();
  int rows = 2 * n_;
  for (const Thruster& t : layout.thrusters) {
    chords_.push_back(PolygonChords(t, layout.polygon_chords));
    max_swing_.push_back(t.max_swing);
    max_thrust_.push_back(t.max_thrust);
    max_reverse_.push_back(t.fixed_axis() ? t.max_reverse_thrust : 0.0);
    types_.push_back(t.type);
    const int i = static_cast<int>(types_.size()) - 1;
    free_.push_back(2 * i);
    if (!t.fixed_axis()) free_.push_back(2 * i + 1);
    rows += chords_.back();
  }
  null_dim_ = static_cast<int>(free_.size()) - 3;
  limited_ = layout.limited();
  weighted_ = layout.weighted();
  saturation_weights_ = layout.saturation_weights;
  objective_ = layout.objective.kind;
  k_.resize(n_);
  for (int i = 0; i < n_; ++i) k_(i) = layout.thrusters[static_cast<size_t>(i)].thrust_coefficient;
  G_ = RowMatrix::Zero(rows, 2 * n_);
  h_ = Eigen::VectorXd::Zero(rows);
  sigma_w_.resize(2 * n_);
  weight_.resize(2 * n_);
  bias_ = Eigen::VectorXd::Zero(2 * n_);
  g_thruster_.assign(static_cast<size_t>(rows), 0);
  int next = 2 * n_;
  const std::vector<double> component_weights = layout.component_weights();
  for (int j = 0; j < 2 * n_; ++j) {
    weight_(j) = component_weights[static_cast<size_t>(j)];
    sigma_w_(j) = weight_(j) == 1.0 ? 1.0 : 1.0 / std::sqrt(weight_(j));
  }
  for (int i = 0; i < n_; ++i) {
    const Thruster& t = layout.thrusters[static_cast<size_t>(i)];
    // Columns 2i, 2i+1: [1 0; 0 1; -y_i x_i] R(delta_i0) (paper 001 §2.1, eq. (1)).
    Eigen::Matrix<double, 3, 2> arm;
    arm << 1.0, 0.0, 0.0, 1.0, -t.y, t.x;
    Eigen::Matrix2d R;
    const double ca = std::cos(t.mount_angle);
    const double sa = std::sin(t.mount_angle);
    R << ca, -sa, sa, ca;
    A_.block<3, 2>(0, 2 * i) = arm * R;
    g_thruster_[static_cast<size_t>(2 * i)] = i;
    g_thruster_[static_cast<size_t>(2 * i + 1)] = i;
    if (t.fixed_axis()) {
      // The segment -max_reverse <= T~x <= max_thrust (T~y is not a variable): rows 2i, 2i+1.
      G_(2 * i, 2 * i) = 1.0;
      h_(2 * i) = t.max_thrust;
      G_(2 * i + 1, 2 * i) = -1.0;
      h_(2 * i + 1) = t.max_reverse_thrust;
      continue;
    }
    // An azimuth-360 has no sector: rows 2i, 2i+1 stay zero (0 <= 0) and are not constraints; with
    // max_thrust its polygon's chords go round the whole turn (below, max_swing = pi).
    const bool sector = t.type == ThrusterType::kAzimuth;
    // |theta_i| <= theta_bar_i as two half-planes in the mounting frame (docs/allocation.md#sectors).
    // cos(pi/2) is taken as exactly 0 so that the two rows coincide and one can be dropped.
    const double s = std::sin(t.max_swing);
    const double c = t.max_swing == kHalfPi ? 0.0 : std::cos(t.max_swing);
    if (sector) {
      G_(2 * i, 2 * i) = -s;
      G_(2 * i, 2 * i + 1) = c;
      G_(2 * i + 1, 2 * i) = -s;
      G_(2 * i + 1, 2 * i + 1) = -c;
    }
    // Inscribed polygon of the arc |T~_i| = T_max, |theta| <= theta_bar: chord j joins the circle
    // points at -theta_bar + j delta and -theta_bar + (j+1) delta; its half-plane is
    // (cos phi_j, sin phi_j) . T~ <= T_max cos(delta / 2) with phi_j the chord's middle angle.
    // Every point of the polygon (and so every stored command) is inside the true thrust disk.
    const int k = chords_[static_cast<size_t>(i)];
    if (k > 0) {
      const double delta = 2.0 * t.max_swing / k;
      for (int j = 0; j < k; ++j, ++next) {
        const double phi = -t.max_swing + (j + 0.5) * delta;
        G_(next, 2 * i) = std::cos(phi);
        G_(next, 2 * i + 1) = std::sin(phi);
        h_(next) = t.max_thrust * std::cos(0.5 * delta);
        g_thruster_[static_cast<size_t>(next)] = i;
      }
    }
  }
}

std::vector<Eigen::Vector2d> AllocationModel::Vertices(int i) const {
  std::vector<Eigen::Vector2d> v;
  if (fixed_axis(i)) {
    v.emplace_back(0.0, 0.0);
    v.emplace_back(max_thrust_[static_cast<size_t>(i)], 0.0);
    v.emplace_back(-max_reverse_[static_cast<size_t>(i)], 0.0);
    return v;
  }
  const int k = chords_[static_cast<size_t>(i)];
  if (k == 0) return v;
  const double bar = max_swing_[static_cast<size_t>(i)];
  const double r = max_thrust_[static_cast<size_t>(i)];
  v.emplace_back(0.0, 0.0);
  for (int j = 0; j <= k; ++j) {
    const double a = -bar + j * (2.0 * bar / k);
    v.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return v;
}

Eigen::Vector3d AllocationModel::Support(double sign) const {
  // Each axis is a sum over thrusters of a linear function of T~_i, so its extreme over the
  // attainable set is the sum of each thruster's extreme over its own polygon, at a vertex.
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < n_; ++i) {
      double best = 0.0;
      for (const Eigen::Vector2d& v : Vertices(i)) {
        const double value = sign * (A_(a, 2 * i) * v(0) + A_(a, 2 * i + 1) * v(1));
        best = std::max(best, value);
      }
      out(a) += sign * best;
    }
  }
  return out;
}

Eigen::Vector3d AllocationModel::SupportPoint(const Eigen::Vector3d& g) const {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < n_; ++i) {
    const Eigen::Vector2d share(g.dot(A_.col(2 * i)), g.dot(A_.col(2 * i + 1)));
    Eigen::Vector2d best = Eigen::Vector2d::Zero();
    double value = 0.0;
    for (const Eigen::Vector2d& v : Vertices(i)) {
      const double d = share.dot(v);
      if (d > value) {
        value = d;
        best = v;
      }
    }
    p += A_.col(2 * i) * best(0) + A_.col(2 * i + 1) * best(1);
  }
  return p;
}

Eigen::Vector3d AllocationModel::InteriorPoint() const {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < n_; ++i) {
    const std::vector<Eigen::Vector2d> vertices = Vertices(i);
    if (vertices.empty()) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& v : vertices) mean += v;
    mean /= static_cast<double>(vertices.size());
    p += A_.col(2 * i) * mean(0) + A_.col(2 * i + 1) * mean(1);
  }
  return p;
}

Eigen::Vector3d AllocationModel::AttainableMax() const { return Support(1.0); }
Eigen::Vector3d AllocationModel::AttainableMin() const { return Support(-1.0); }

void AllocationModel::BuildConstraints() {
  g_row_.clear();
  for (int r = 0; r < static_cast<int>(G_.rows()); ++r) {
    const bool duplicate = r < 2 * n_ && (r % 2 == 1) && G_.row(r) == G_.row(r - 1);
    // An azimuth-360's rows 2i, 2i+1 are zero (no sector): not constraints.
    const bool empty = r < 2 * n_ && G_.row(r).isZero(0.0);
    if (!duplicate && !empty) g_row_.push_back(r);
  }
  const int rows = static_cast<int>(g_row_.size());
  B_.resize(rows, null_dim());
  D_.resize(rows, 3);
  e_.resize(rows);
  for (int k = 0; k < rows; ++k) {
    const int g = g_row_[static_cast<size_t>(k)];
    B_.row(k) = G_.row(g) * V2_;
    D_.row(k) = -(G_.row(g) * P_);
    // Biased objective: the QP's variable is c of T~ - b B, so each row's offset loses G_r b B.
    e_(k) = h_(g) - G_.row(g).dot(bias_);
  }
}

void AllocationModel::SetBias(const Eigen::VectorXd& bias) {
  if (bias.size() != 2 * n_) throw std::invalid_argument("AllocationModel::SetBias: wrong size");
  bias_ = bias;
  biased_ = bias_.cwiseAbs().maxCoeff() > 0.0;
  BuildConstraints();
}

Eigen::VectorXd AllocationModel::Thrust(const Eigen::Vector3d& tau, const Eigen::VectorXd& c) const {
  Eigen::VectorXd t = P_ * tau + V2_ * c;
  t += bias_;
  // A fixed-axis unit's T~y: the zero rows of P and V2 give +-0; store +0 (docs/allocation.md#thruster-types).
  for (int i = 0; i < n_; ++i) {
    if (fixed_axis(i)) t(2 * i + 1) = 0.0;
  }
  return t;
}

double AllocationModel::Objective(const Eigen::VectorXd& thrust) const {
  if (objective_ == ObjectiveKind::kPower) {
    double f = 0.0;
    for (int i = 0; i < n_; ++i) {
      const double r = std::hypot(thrust(2 * i), thrust(2 * i + 1));
      f += r * std::sqrt(r) / std::sqrt(k_(i));
    }
    return f;
  }
  if (!weighted_ && !biased_) return thrust.squaredNorm();
  return (thrust - bias_).cwiseAbs2().dot(weight_);
}

Eigen::VectorXd AllocationModel::Coefficients(const Eigen::VectorXd& thrust) const {
  // V2^T W V2 = I and V2^T W P = 0 (Sigma^-2 = W), so c = V2^T W (T~ - b B).
  return V2_.transpose() * (weight_.asDiagonal() * (thrust - bias_));
}

}  // namespace thrustlut
