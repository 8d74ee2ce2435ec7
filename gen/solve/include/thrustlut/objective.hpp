// The objectives of the node problem beyond the paper's quadratic one (docs/allocation.md#objectives):
// the bias allocation B of a biased objective, computed from the layout or given in it.
#pragma once

#include <Eigen/Dense>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/table.hpp"

#include <vector>

namespace thrustlut {

/// A bias allocation and how well it meets its definition.
struct BiasAllocation {
  Eigen::VectorXd B;              ///< [2n] mounting-frame components, largest thrust exactly 1
  double force_residual = 0.0;    ///< |A~ B|_inf (produces no force and no moment)
  double sector_violation = 0.0;  ///< max(0, max over sector rows of G B): inside every sector
  bool computed = false;          ///< true: from the layout (no objective.pattern given)
};

/// Bias-shell tables of a layout with bias 0 (off by default, set at run time): the reference
/// level b_ref is this fraction of the largest grid scale.
inline constexpr double kDefaultBiasReference = 0.05;

/// A~ B = 0 holds to this (B has largest thrust 1; A~ has entries ~ the lever arms).
inline constexpr double kBiasForceTolerance = 1e-12;
/// An explicit pattern may produce this much force relative to |A~|_inf before it is refused; below
/// it is projected onto the null space of A~ (typed decimals such as 0.866 are not exact).
inline constexpr double kBiasPatternTolerance = 1e-6;

/// The bias allocation of a biased layout: objective.pattern if given (checked, projected onto the
/// null space of A~ and normalised), otherwise the allocation closest to "every unit pushes with
/// thrust 1 along its mount direction" among those that produce no force and stay inside every
/// sector: min |T~ - U|^2 subject to A~ T~ = 0, |theta_i| <= theta_bar_i, solved exactly by the
/// node QP machinery, then normalised to a largest thrust of 1. Thrust limits play no part (B is a
/// direction; the level b scales it). Throws InputError naming the layout when no such allocation
/// exists (every null-space allocation leaves some sector) or the given pattern produces force or
/// leaves a sector.
BiasAllocation ComputeBiasAllocation(const Layout& layout);

/// The node models of a table: one per bias level (a bias-shell table: one per level kappa; a
/// biased box table: one at the layout's level), each `base` with SetBias(b B); otherwise just
/// `base`. Node k uses BiasLevelOf(t, k).
std::vector<AllocationModel> BiasLevelModels(const Table& t, const AllocationModel& base);
/// Index into BiasLevelModels of node k.
inline size_t BiasLevelOf(const Table& t, long k) {
  return t.is_bias_shells() ? static_cast<size_t>(k % static_cast<long>(t.shells.size())) : 0;
}

}  // namespace thrustlut
