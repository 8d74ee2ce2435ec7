// The node QP of docs/allocation.md#node-qp in null-space coordinates, solved exactly:
//
//     minimise ||c||^2   subject to   B c <= d,   d = D tau        (B c <= d(t) in paper 001 §2.2)
//
// with B = G_r V2 and D = -G_r P from AllocationModel. Everything here is exact linear algebra on
// an active set W: the KKT solution of the equality-constrained problem on W, and a certificate that
// checks a point against the full KKT conditions (primal feasibility, stationarity, complementarity,
// multiplier signs) with named tolerances. Interior-point or SQP answers are turned into certified
// points by Polish(); Goldfarb–Idnani's dual active-set method solves from scratch (and proves
// infeasibility) when no guess is available.
#pragma once

#include <Eigen/Dense>

#include <cstdint>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/table_view.hpp"

namespace thrustlut::qp {

inline constexpr int kMaxRows = 2 * kMaxThrusters;  // constraint rows (<= 32, one bit each)
inline constexpr int kMaxVars = kMaxNullDim;        // null-space dimension

using VarVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVars, 1>;
using RowVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
/// Active set: bit r set means constraint row r holds with equality.
using ActiveSet = std::uint32_t;

/// Acceptance tolerances of the certificate. Forces are scaled by max(1, |tau|).
struct Tolerance {
  /// Largest allowed (B c - d)_i, and |B_i c - d_i| on active rows: round-off of exact KKT solves
  /// is ~1e-16; 1e-12 leaves room for the condition of B_W and keeps nodes exactly feasible.
  static constexpr double kPrimal = 1e-12;
  /// Largest allowed |2c + B_W^T lambda|_inf (stationarity), relative as above.
  static constexpr double kStationarity = 1e-10;
  /// Multipliers may be this far below 0 (degenerate rows carry +-1e-17 noise), relative as above.
  static constexpr double kMultiplier = 1e-12;
};

/// One node problem: B from the model, d = D tau.
struct Problem {
  Problem(const AllocationModel& model, const Eigen::Vector3d& tau);
  const RowMatrix* B;
  RowVector d;
  double scale;  ///< max(1, |tau|)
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

/// Exact solution of min ||c||^2 s.t. B_W c = d_W (minimum-norm, by Householder QR of B_W^T).
/// Returns false when B_W is rank deficient.
bool SolveEquality(const Problem& p, ActiveSet active, VarVector* c);

enum class Outcome : std::int8_t { kOptimal = 0, kInfeasible = 1, kFailed = 2 };

struct Result {
  Outcome outcome = Outcome::kFailed;
  VarVector c;
  ActiveSet active = 0;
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
