// The power objective (docs/allocation.md#power-objective): the node problem
//
//     minimise f(c) = sum_i |T~_i|^(3/2) / sqrt(k_i),   T~ = P tau + V2 c,   subject to   B c <= d
//
// (shaft power ~ k n^3 with T = k n^2, so power ~ T^(3/2) / sqrt(k)). Convex, not a QP. Ipopt
// solves it from the quadratic optimum; the certificate is an exact Newton polish on the active set
// (a primal active-set method: Newton steps on the affine set of the active rows, a ratio test
// that adds a blocking row, least-squares multipliers that drop a negative one) and the full KKT
// conditions with named tolerances. NLopt's SLSQP is the second, independent solver (tests).
#pragma once

#include <Eigen/Dense>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/qp.hpp"

namespace thrustlut::power {

/// Tolerances of the power certificate.
struct Tolerance {
  /// Largest allowed (B c - d)_i relative to the node's thrust scale, as for the QP.
  static constexpr double kPrimal = 1e-12;
  /// |grad f + B_W^T lambda|_inf relative to |grad f|_inf (issue 12: KKT residual <= 1e-10 relative).
  static constexpr double kStationarity = 1e-10;
  /// Multipliers may be this far below 0, relative to |grad f|_inf.
  static constexpr double kMultiplier = 1e-10;
  /// A thruster held at zero thrust may have its multiplier this far outside the polar cone of its
  /// sector, relative to |grad f|_inf. Releasing it would gain at most ~ excess^3 of the objective
  /// (its own cost grows as |T~_i|^(3/2) while the gain is linear: the best |T~_i| is ~ excess^2),
  /// i.e. nothing at 1e-6; the least-squares multipliers of such a point carry round-off far above 1e-10.
  static constexpr double kZeroMultiplier = 1e-6;
};

/// The KKT conditions of the power problem at a point for an active set.
struct Certificate {
  double max_violation = 0.0;    ///< max(0, max_i (B c - d)_i)
  double stationarity = 0.0;     ///< |grad f + B_W^T lambda|_inf / |grad f|_inf, lambda least squares
  double complementarity = 0.0;  ///< max over active rows of |B_i c - d_i|
  double min_multiplier = 0.0;   ///< smallest lambda_i / |grad f|_inf over active rows
  /// Largest excess of a zero-thrust thruster's multiplier over the polar cone of its sector,
  /// relative to |grad f|_inf (<= kZeroMultiplier: holding it at zero is optimal).
  double max_polar_excess = 0.0;
  bool zero_ok = true;
  bool ok = false;
};

struct Result {
  qp::Outcome outcome = qp::Outcome::kFailed;
  qp::VarVector c;
  qp::ActiveSet active;
  int iterations = 0;  ///< Newton steps
  Certificate certificate;
  double objective = 0.0;  ///< f(c)
};

/// The power objective of the model's problem at target tau.
class Problem {
 public:
  Problem(const AllocationModel& model, const Eigen::Vector3d& tau);
  const qp::Problem& qp() const { return qp_; }
  const Eigen::Vector3d& tau() const { return tau_; }
  int vars() const { return qp_.vars(); }
  /// f(c); with `grad` and `hess` (may be null) its gradient and Hessian in c.
  double Evaluate(const qp::VarVector& c, qp::VarVector* grad, Eigen::MatrixXd* hess) const;
  Eigen::VectorXd Thrust(const qp::VarVector& c) const;
  const AllocationModel& model() const { return model_; }

 private:
  const AllocationModel& model_;
  qp::Problem qp_;
  Eigen::Vector3d tau_;
  Eigen::VectorXd base_;    // [2n] P tau (+ b B)
  Eigen::VectorXd weight_;  // [n] 1 / sqrt(k_i)
};

/// The KKT certificate of c for the active set W; thrusters at (numerically) zero thrust are held
/// at T~_i = 0, their multiplier checked against the polar cone of their sector.
Certificate Certify(const Problem& p, const qp::VarVector& c, qp::ActiveSet active);

/// From a feasible start (B c <= d, e.g. the quadratic optimum) and a guessed active set: the
/// primal active-set Newton method. kOptimal only with a passing certificate.
Result Polish(const Problem& p, const qp::VarVector& start, qp::ActiveSet guess, int max_iterations = 200);

/// Ipopt on the power problem from `start` (interior point, exact Hessian), then Polish from its
/// answer. kFailed when Ipopt gives no usable point or the polish cannot certify it.
Result SolveIpopt(const Problem& p, const qp::VarVector& start);

/// NLopt SLSQP on the power problem from `start`, unpolished (the independent cross-check).
qp::VarVector SolveNlopt(const Problem& p, const qp::VarVector& start);

}  // namespace thrustlut::power
