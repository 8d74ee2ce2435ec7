// The least-squares saturation policy's target (docs/allocation.md#least-squares-saturation): the
// attainable force nearest a demand in the weighted norm |M (p - tau)|, M = diag(w_a / F_a), with
// F_a the axis' extent (LeastSquaresMetric) and w_a the layout's dimensionless weights. Stage one of
// the two-stage problem "minimise |M (A~ T~ - tau)|^2 over the allowed sets, then the objective among
// the minimisers"; the node QP at the target is stage two.
//
// The attainable set is a polytope, the Minkowski sum of the thrusters' polygons mapped by A~, so its
// support point in any direction is exact and cheap (each thruster's best vertex:
// AllocationModel::SupportPoint). Wolfe's minimum-norm-point algorithm on it converges in finitely
// many steps to the nearest point, as a convex combination of at most three of the set's vertices.
// The certificate is separate from the algorithm: for a candidate target t with miss
// d = |M (tau - t)| and g = M (tau - t) / d, every attainable p has g . M p <= g . M t + delta, where
// delta = h(g) - g . M t is computed from the exact support function h; then
// dist(tau, set) >= d - delta, so t is within min(delta, d) of the nearest point's miss.
#pragma once

#include <Eigen/Dense>

#include "thrustlut/allocation_model.hpp"

namespace thrustlut {

/// The nearest attainable force and how it was found.
struct NearestForce {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< the nearest attainable force (force units)
  int iterations = 0;                                ///< Wolfe major iterations
  double excess = 0.0;  ///< LeastSquaresExcess at the target (relative; 0 when tau is attainable)
};

/// diag(w_a / F_a): F_a = sum over the thrusters of the largest |a-component| each could give at its
/// full rating in any direction (a tunnel: along its axis, the larger of its two ratings), i.e. the
/// axis' extent with every sector and zone ignored (1 on an axis no thruster reaches); w_a the
/// model's saturation_weights(). Unit-free, and the same for every combination of a pieced layout.
Eigen::Vector3d LeastSquaresMetric(const AllocationModel& model);

/// R = max_a w_a: the size of the attainable set in the metric's units, what excesses are measured in.
double LeastSquaresSize(const AllocationModel& model);

/// The nearest attainable force to tau in the metric. The model's thrusters must all be limited.
/// Throws std::runtime_error, naming the demand, when the algorithm does not settle (it has not on
/// any committed layout).
NearestForce NearestAttainable(const AllocationModel& model, const Eigen::Vector3d& tau);

/// The certified bound on how much target's miss |M (tau - target)| exceeds the nearest attainable
/// force's, in units of the metric's size max_a w_a (see the file comment); target is assumed
/// attainable (the node certificate proves it separately). Independent of how target was found.
double LeastSquaresExcess(const AllocationModel& model, const Eigen::Vector3d& tau, const Eigen::Vector3d& target);

/// A least-squares target is accepted (by the generator) and certified (by `thrustlut check`) when
/// its excess is at most this: one part in 1e9 of the weighted attainable extent.
inline constexpr double kLeastSquaresExcess = 1e-9;
/// Relative back-offs from the nearest point towards the set's interior tried, in order, until the
/// exact QP at the target certifies (the nearest point lies on the boundary).
inline constexpr double kLeastSquaresBackoffs[] = {1e-13, 1e-12, 1e-11, 1e-10};

}  // namespace thrustlut
