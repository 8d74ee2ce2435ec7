// Solving the node QP (docs/allocation.md#node-qp) with Ipopt or NLopt, then polishing to a certified
// exact optimum; or by warm-started active sets (continuation) when a neighbour's answer is known.
#pragma once

#include <memory>
#include <string>

#include "thrustlut/qp.hpp"
#include "thrustlut/saturation.hpp"

namespace thrustlut {

enum class SolverKind : std::int8_t {
  kIpopt = 0,      ///< Ipopt 3.11 interior point (TNLP, exact Hessian, constant Jacobian)
  kNlopt = 1,      ///< NLopt SLSQP
  kActiveSet = 2,  ///< the exact dual active-set method alone (qp::SolveDual)
};
const char* ToString(SolverKind kind);
/// "ipopt", "nlopt", "activeset"; throws InputError otherwise.
SolverKind ParseSolverKind(const std::string& name);

/// How a stored node was produced (HDF5 `/table/path`).
enum class NodePath : std::int8_t {
  kContinuation = 0,   ///< a neighbour's active set, solved exactly and certified
  kSolver = 1,         ///< the chosen solver, then polished from its active set
  kExactFallback = 2,  ///< the solver's answer could not be polished; exact dual active set
  /// A saturated node's target, on the attainable set's boundary: the exact active-set solution
  /// at the saturation factor (saturation.hpp). There the feasible set has (almost) no
  /// interior, so an interior-point method has nothing to work in; the certificate is the same.
  kBoundary = 3,
  /// A node of a layout with thrust limits that no continuation guess certified: the saturation
  /// test's exact dual active-set solve found it attainable, and that certified optimum is stored
  /// (no solver needed; its certificate is the same).
  kExact = 4,
};
const char* ToString(NodePath path);

/// Everything recorded for one node.
struct NodeSolution {
  NodeStatus status = NodeStatus::kOptimal;
  NodePath path = NodePath::kSolver;
  int iterations = 0;           ///< solver iterations (or active-set systems solved)
  double objective = 0.0;       ///< |c|^2
  double max_violation = 0.0;   ///< max_i (G T~)_i, clipped at 0
  double kkt_residual = 0.0;    ///< max(stationarity, complementarity)
  qp::VarVector c;
  qp::ActiveSet active;         ///< certified active set (empty for infeasible nodes)
  /// The force the stored allocation produces: tau for optimal nodes, the saturation policy's
  /// target for saturated ones (tau itself, unreachable, for infeasible ones).
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  /// Saturated nodes: s of the direction policy, or the (X, Y) factor of yaw-first; 1 otherwise.
  double scale = 1.0;
};

/// Solves node problems for one model with one solver. Holds the solver's reusable state (an
/// IpoptApplication, an NLopt optimizer), so one instance serves a sequence of nodes. Not
/// thread-safe; Ipopt 3.11 here is not thread-safe even across instances: use processes.
class NodeSolver {
 public:
  NodeSolver(const AllocationModel& model, SolverKind kind,
             SaturationPolicy policy = SaturationPolicy::kDirection);
  ~NodeSolver();
  NodeSolver(const NodeSolver&) = delete;
  NodeSolver& operator=(const NodeSolver&) = delete;

  /// From scratch: the chosen solver, then qp::Polish. A node beyond the attainable set of a layout
  /// with thrust limits is saturated by the policy (Saturate) and the stored optimum is that of the
  /// target (status kSaturated). An infeasible node (proved by the exact dual method; sectors that
  /// cannot produce tau's direction) gets status kInfeasible and the least-violation c. Throws
  /// std::runtime_error if no certified answer can be found.
  NodeSolution Solve(const Eigen::Vector3d& tau);

  /// Continuation: tries each guessed active set (exact KKT, a few fixes, full certificate); the
  /// first certified one wins (path kContinuation). If none certifies, Solve(tau).
  NodeSolution SolveWarm(const Eigen::Vector3d& tau, const qp::ActiveSet* guesses, int count);

  /// The optimum for a tau known to be attainable: guesses first, then the chosen solver.
  NodeSolution SolveAttainable(const Eigen::Vector3d& tau, const qp::ActiveSet* guesses, int count);

  /// Active-set fixes allowed per continuation guess before giving up on it.
  static constexpr int kContinuationFixes = 6;

 private:
  struct Impl;
  NodeSolution SolveWith(const Eigen::Vector3d& tau, const qp::ActiveSet* guesses, int count, bool known_attainable);
  NodeSolution SolveQuadratic(const Eigen::Vector3d& tau, const qp::ActiveSet* guesses, int count, bool known_attainable);
  NodeSolution SolverPath(const qp::Problem& p, const Eigen::Vector3d& tau);
  // An infeasible node: status kInfeasible, tau as its target, the least-violation c.
  static NodeSolution Infeasible(const qp::Problem& p, const Eigen::Vector3d& tau);

  const AllocationModel& model_;
  SolverKind kind_;
  SaturationPolicy policy_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thrustlut
