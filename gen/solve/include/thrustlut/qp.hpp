// The node QP of docs/allocation.md#node-qp in null-space coordinates, solved exactly:
//
//     minimise ||c||^2   subject to   B c <= d,   d = D tau + e    (B c <= d(t) in paper 001 §2.2)
//
// with B = G_r V2, D = -G_r P and e = h_r from AllocationModel (e = 0 for sector rows, the chord
// offsets of the thrust polygons otherwise). Everything here is exact linear algebra on
// an active set W: the KKT solution of the equality-constrained problem on W, and a certificate that
// checks a point against the full KKT conditions (primal feasibility, stationarity, complementarity,
// multiplier signs) with named tolerances. Interior-point or SQP answers are turned into certified
// points by Polish(); Goldfarb–Idnani's dual active-set method solves from scratch (and proves
// infeasibility) when no guess is available.
#pragma once

#include <Eigen/Dense>

#include <cstdint>
#include <ostream>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/table_view.hpp"

namespace thrustlut::qp {

inline constexpr int kMaxVars = kMaxNullDim;  // null-space dimension

using VarVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVars, 1>;
/// One entry per constraint row; with thrust polygons a node has hundreds of rows.
using RowVector = Eigen::VectorXd;

/// Active set: the constraint rows that hold with equality, as a short sorted list of row indices.
/// A certified set has linearly independent rows, so at most kMaxVars of them, whatever the number
/// of rows: the set is a fixed-size value, cheap to copy as a continuation guess.
class ActiveSet {
 public:
  constexpr ActiveSet() = default;
  int size() const { return count_; }
  bool empty() const { return count_ == 0; }
  int operator[](int k) const { return rows_[k]; }
  bool Has(int r) const {
    for (int k = 0; k < count_; ++k) {
      if (rows_[k] == r) return true;
    }
    return false;
  }
  /// Inserts row r (kept sorted); false when the set is full (more rows than variables).
  bool Add(int r) {
    if (Has(r)) return true;
    if (count_ >= kMaxVars) return false;
    int k = count_++;
    for (; k > 0 && rows_[k - 1] > r; --k) rows_[k] = rows_[k - 1];
    rows_[k] = static_cast<std::int16_t>(r);
    return true;
  }
  void Remove(int r) {
    int k = 0;
    while (k < count_ && rows_[k] != r) ++k;
    if (k == count_) return;
    for (; k + 1 < count_; ++k) rows_[k] = rows_[k + 1];
    --count_;
  }
  /// Rows below `rows` only (a guess from a problem with more rows).
  ActiveSet Below(int rows) const {
    ActiveSet out;
    for (int k = 0; k < count_; ++k) {
      if (rows_[k] < rows) out.rows_[out.count_++] = rows_[k];
    }
    return out;
  }
  bool operator==(const ActiveSet& o) const {
    if (count_ != o.count_) return false;
    for (int k = 0; k < count_; ++k) {
      if (rows_[k] != o.rows_[k]) return false;
    }
    return true;
  }
  bool operator!=(const ActiveSet& o) const { return !(*this == o); }
  /// The rows r < 64 whose bit is set (for tests and messages); stops when full.
  static ActiveSet FromMask(std::uint64_t mask) {
    ActiveSet out;
    for (int r = 0; r < 64; ++r) {
      if (((mask >> r) & 1u) != 0 && !out.Add(r)) break;
    }
    return out;
  }
  /// Rows as a bit mask (rows >= 64 are left out).
  std::uint64_t Mask() const {
    std::uint64_t m = 0;
    for (int k = 0; k < count_; ++k) {
      if (rows_[k] < 64) m |= std::uint64_t{1} << rows_[k];
    }
    return m;
  }

 private:
  std::int16_t count_ = 0;
  std::int16_t rows_[kMaxVars] = {};
};

/// Prints "{r1, r2, ...}".
inline std::ostream& operator<<(std::ostream& out, const ActiveSet& w) {
  out << "{";
  for (int k = 0; k < w.size(); ++k) out << (k ? ", " : "") << w[k];
  return out << "}";
}

/// Acceptance tolerances of the certificate, relative to the node problem's thrust scale
/// Problem::scale = max(|P tau|_inf, largest row offset |e_r|) (docs/allocation.md#scales): the rows of
/// B c <= d are thrust-valued, so the verdicts do not depend on the layout's units.
struct Tolerance {
  /// Largest allowed (B c - d)_i, and |B_i c - d_i| on active rows: round-off of exact KKT solves
  /// is ~1e-16; 1e-12 leaves room for the condition of B_W and keeps nodes exactly feasible.
  static constexpr double kPrimal = 1e-12;
  /// Largest allowed |2c + B_W^T lambda|_inf (stationarity), relative as above.
  static constexpr double kStationarity = 1e-10;
  /// Multipliers may be this far below 0 (degenerate rows carry +-1e-17 noise), relative as above.
  static constexpr double kMultiplier = 1e-12;
};

/// One node problem: B from the model, d = D tau + e.
struct Problem {
  Problem(const AllocationModel& model, const Eigen::Vector3d& tau);
  /// The same rows for the force s * tau (d = s D tau + e), without copying B.
  void SetTau(const AllocationModel& model, const Eigen::Vector3d& tau);
  const RowMatrix* B;
  RowVector d;
  double scale;  ///< the thrust scale NodeThrustScale(model, tau), > 0
  int rows() const { return static_cast<int>(B->rows()); }
  int vars() const { return static_cast<int>(B->cols()); }
};

/// The KKT conditions evaluated at a point for a given active set.
struct Certificate {
  double max_violation = 0.0;    ///< max(0, max_i (B c - d)_i)
  double stationarity = 0.0;     ///< |2c + B_W^T lambda|_inf, lambda the least-squares multipliers
  double complementarity = 0.0;  ///< max over active rows of |B_i c - d_i|
  double min_multiplier = 0.0;   ///< smallest lambda_i over active rows (0 when W is empty)
  bool full_rank = true;         ///< rows of B_W linearly independent
  bool ok = false;               ///< all of the above within Tolerance
  double kkt_residual() const { return stationarity > complementarity ? stationarity : complementarity; }
};

/// Multipliers lambda (one per row, 0 off the active set) of min ||c||^2 + lambda^T (B c - d).
Certificate Certify(const Problem& p, const VarVector& c, ActiveSet active, RowVector* lambda = nullptr);

/// Rows whose slack is below this (relative to the thrust scale) count as touching in CertifyDegenerate.
inline constexpr double kTouchingSlack = 1e-12;

/// The KKT conditions at c without an active set: where more rows touch than are independent (a
/// node on a thin sector's boundary, where the feasible set is almost a point), least-squares
/// multipliers are not unique and Certify's rank test fails. Here the multipliers are the
/// non-negative least-squares ones (Lawson–Hanson) over every row whose slack is below
/// kTouchingSlack: c is a certified optimum when they leave stationarity within tolerance (signs
/// hold by construction), the rows carrying them hold with equality and no row is violated.
/// `carrying` (optional) receives the rows with a positive multiplier (Lawson–Hanson keeps them
/// independent, so at most vars of them).
Certificate CertifyDegenerate(const Problem& p, const VarVector& c, ActiveSet* carrying = nullptr);

/// Exact solution of min ||c||^2 s.t. B_W c = d_W (minimum-norm, by Householder QR of B_W^T).
/// Returns false when B_W is rank deficient.
bool SolveEquality(const Problem& p, ActiveSet active, VarVector* c);

enum class Outcome : std::int8_t { kOptimal = 0, kInfeasible = 1, kFailed = 2 };

struct Result {
  Outcome outcome = Outcome::kFailed;
  VarVector c;
  ActiveSet active;
  int iterations = 0;
  Certificate certificate;
  double objective() const { return c.squaredNorm(); }
};

/// Starting from the active set `guess`, solves the KKT system exactly and fixes the set (drops the
/// most negative multiplier, adds the most violated row) until the certificate holds or
/// `max_iterations` systems were solved. kOptimal only with a passing certificate.
Result SolveFromActiveSet(const Problem& p, ActiveSet guess, int max_iterations);

/// Active set read off an approximate solution: with multipliers (interior point), rows whose
/// multiplier exceeds their slack; without, rows whose slack is below 1e-9 * scale.
ActiveSet ActiveSetOf(const Problem& p, const VarVector& c, const RowVector* multipliers);

/// Polish (issue 2, §3): the solver's active set, solved exactly, fixed until certified; then, if
/// that fails, the exact dual method from scratch. kOptimal only with a passing certificate.
Result Polish(const Problem& p, const VarVector& approximate, const RowVector* multipliers);

/// Goldfarb–Idnani dual active-set method from c = 0 (the unconstrained minimum): exact in a finite
/// number of steps; kInfeasible when no c satisfies B c <= d (proved by a dependent violated row with
/// no droppable multiplier). The final point is re-solved on its active set and certified.
Result SolveDual(const Problem& p);

/// For an infeasible node: the c minimising sum_i max(0, (B c - d)_i)^2 + 1e-6 |c|^2 (least squared
/// violation, a tiny norm term making it unique). `max_violation` is reported in *violation.
VarVector LeastViolation(const Problem& p, double* violation);

}  // namespace thrustlut::qp
