// The saturation policy's target for a demand beyond the attainable set (docs/allocation.md#saturation):
// the factor by one linear programme (warm-started from the previous node's basis), the target's
// optimum by one certified QP; the exact bisection as the fallback.
#pragma once

#include <Eigen/Dense>

#include <memory>
#include <string>

#include "thrustlut/qp.hpp"

namespace thrustlut {

/// The saturation policy's answer for a demand.
struct SaturationResult {
  bool attainable = true;   ///< tau itself is attainable (target = tau, scale = 1)
  bool reachable = true;    ///< false: no multiple s > 0 of tau's direction is attainable at all
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double scale = 1.0;       ///< the factor found (s, or the (X, Y) factor of yaw-first)
  /// An upper estimate of the largest attainable factor: the LP's optimum (not proved; `thrustlut
  /// check` proves scale + 1e-9 unattainable), or, after the bisection fallback, the smallest factor
  /// proved unattainable (scale < this <= scale + 1e-13).
  double infeasible_above = 1.0;
  int solves = 0;           ///< exact QP solves spent
  int lp_solves = 0;        ///< linear programmes solved
  bool bisected = false;    ///< the LP's factor could not be certified: the bisection decided
  /// The exact dual active-set result at the target (certified optimum), when not attainable.
  qp::Result at_target;
};

/// The largest factor f in [0, 1] with B c - f g <= r feasible for some c: one LP (COIN-OR Clp's dual
/// simplex) on rows divided by the node's thrust scale, so the simplex's absolute tolerances act
/// relative to it. Keeps the last optimal basis and starts the next solve from it (nodes of one slice
/// are neighbours, so their bases mostly agree). Keeps a reference to the model's B: the model must
/// outlive it. Not thread-safe; one instance per worker.
class FactorLp {
 public:
  explicit FactorLp(const AllocationModel& model);
  ~FactorLp();
  FactorLp(const FactorLp&) = delete;
  FactorLp& operator=(const FactorLp&) = delete;

  struct Answer {
    bool feasible = false;  ///< some c satisfies B c <= r (f = 0 feasible)
    double factor = 0.0;    ///< the LP's optimum f*, in [0, 1]
    qp::ActiveSet tight;    ///< rows at their bound in the optimal basis (a QP active-set guess)
  };
  /// `scale` > 0 is the thrust scale the rows are divided by.
  Answer Solve(const Eigen::VectorXd& g, const Eigen::VectorXd& r, double scale);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Finds the policy's target for tau: direction, the largest s <= 1 with s tau attainable (one LP);
/// yaw-first, N kept and the (X, Y) part shrunk when (0, 0, N) is attainable (decided by the exact
/// QP; then a second LP), else as direction. The target is the LP's factor backed off by a few round-offs (relative 4e-13, then
/// 1e-11, 1e-10) until the exact QP there certifies; should none, the exact bisection decides (each
/// step a certified optimum or a proof of infeasibility, bracket kSaturationBracket). `lp` may be
/// null (a temporary one is made). Throws std::runtime_error when the exact method fails, naming
/// the demand.
SaturationResult Saturate(const AllocationModel& model, const Eigen::Vector3d& tau, SaturationPolicy policy,
                          FactorLp* lp = nullptr);

/// The least-squares policy's target for a tau proved unattainable (docs/allocation.md#least-squares-saturation):
/// the nearest attainable force (NearestAttainable), backed off towards the set's interior by
/// kLeastSquaresBackoffs until the exact QP there certifies and its excess stays within
/// kLeastSquaresExcess; fills target, at_target, scale = 1. Throws std::runtime_error naming the demand.
void LeastSquaresTarget(const AllocationModel& model, const Eigen::Vector3d& tau, SaturationResult* out);

/// The same policy by exact bisection alone (each of about 45 steps a certified optimum or a proof
/// of infeasibility): the reference the LP path is tested and benchmarked against.
SaturationResult SaturateByBisection(const AllocationModel& model, const Eigen::Vector3d& tau, SaturationPolicy policy);

/// "(X, Y, N) = (x, y, n)" with 17 digits: how error messages name a demand.
std::string TauText(const Eigen::Vector3d& tau);

/// Width of the final bisection bracket on the saturation factor (which lies in [0, 1]).
inline constexpr double kSaturationBracket = 1e-13;
/// A saturation factor below this means tau's direction is not attainable at all (sector-infeasible).
inline constexpr double kMinSaturationScale = 1e-12;
/// Relative back-offs from the LP's factor tried, in order, for a certified target.
inline constexpr double kLpBackoffs[] = {4e-13, 1e-11, 1e-10};

}  // namespace thrustlut
