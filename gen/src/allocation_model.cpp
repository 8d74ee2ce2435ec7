#include "thrustlut/allocation_model.hpp"

#include <cmath>
#include <sstream>

namespace thrustlut {
namespace {
constexpr double kHalfPi = 1.57079632679489661923;
}

AllocationModel::AllocationModel(const Layout& layout) {
  BuildAG(layout);
  // One-off SVD on a dynamic matrix (a fixed-size JacobiSVD trips a GCC 12 false warning).
  const Eigen::MatrixXd A = A_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  sigma_ = svd.singularValues().head<3>();
  if (!(sigma_(2) > kRankTolerance * sigma_(0))) {
    std::ostringstream s;
    s.precision(6);
    s << layout.source << ": the allocation matrix A~ has rank < 3 (singular values " << sigma_(0) << ", "
      << sigma_(1) << ", " << sigma_(2) << "; the smallest must exceed " << kRankTolerance
      << " x the largest): the thrusters cannot produce every (X, Y, N), e.g. all sit at one point";
    throw InputError(s.str());
  }
  const Eigen::MatrixXd& U = svd.matrixU();
  const Eigen::MatrixXd& V = svd.matrixV();
  // P = V1 S1^-1 U^T (paper 001 §2.2, eq. (2), first term).
  P_ = V.leftCols(3) * sigma_.cwiseInverse().asDiagonal() * U.transpose();
  V2_ = V.rightCols(null_dim());
  BuildConstraints();
}

AllocationModel::AllocationModel(const Layout& layout, const RowMatrix& P, const RowMatrix& V2) {
  BuildAG(layout);
  const Eigen::MatrixXd A = A_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  sigma_ = svd.singularValues().head<3>();
  if (P.rows() != 2 * n_ || P.cols() != 3 || V2.rows() != 2 * n_ || V2.cols() != null_dim()) {
    throw InputError(layout.source + ": stored P or V2 has the wrong shape for " + std::to_string(n_) + " thrusters");
  }
  P_ = P;
  V2_ = V2;
  BuildConstraints();
}

void AllocationModel::BuildAG(const Layout& layout) {
  n_ = static_cast<int>(layout.thrusters.size());
  A_ = RowMatrix::Zero(3, 2 * n_);
  G_ = RowMatrix::Zero(2 * n_, 2 * n_);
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
    // |theta_i| <= theta_bar_i as two half-planes in the mounting frame (docs/allocation.md#sectors).
    // cos(pi/2) is taken as exactly 0 so that the two rows coincide and one can be dropped.
    const double s = std::sin(t.max_swing);
    const double c = t.max_swing == kHalfPi ? 0.0 : std::cos(t.max_swing);
    G_(2 * i, 2 * i) = -s;
    G_(2 * i, 2 * i + 1) = c;
    G_(2 * i + 1, 2 * i) = -s;
    G_(2 * i + 1, 2 * i + 1) = -c;
  }
}

void AllocationModel::BuildConstraints() {
  g_row_.clear();
  for (int r = 0; r < 2 * n_; ++r) {
    const bool duplicate = (r % 2 == 1) && G_.row(r) == G_.row(r - 1);
    if (!duplicate) g_row_.push_back(r);
  }
  const int rows = static_cast<int>(g_row_.size());
  B_.resize(rows, null_dim());
  D_.resize(rows, 3);
  for (int k = 0; k < rows; ++k) {
    B_.row(k) = G_.row(g_row_[static_cast<size_t>(k)]) * V2_;
    D_.row(k) = -(G_.row(g_row_[static_cast<size_t>(k)]) * P_);
  }
}

Eigen::VectorXd AllocationModel::Thrust(const Eigen::Vector3d& tau, const Eigen::VectorXd& c) const {
  return P_ * tau + V2_ * c;
}

}  // namespace thrustlut
