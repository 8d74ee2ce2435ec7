// thrustlut runtime: the first half of the command conversion (docs/allocation.md#thruster-command):
// mounting-frame forces -> thrust, angle, and each force that is not its unit's to command brought
// into its allowed set, so that the commands give what `produced` reports.
//
// On a feasible table the blend leaves a force outside its sector or rating by round-off only
// (docs/allocation.md: at most ~1e-13 of the rating); such a force is kept as the table gave it, bit
// for bit. Beyond round-off (an infeasible node's least-violation forces, or an external answer) a
// force is projected onto the clamped direction and a thrust cut to its rating.
//
// Standard library only, C++17, no heap, no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <limits>

#include "thrustlut/table_view.hpp"

namespace thrustlut {
namespace command {

/// Relative to the largest thrust of the call: a sector clamp that moves a force by less is
/// round-off; so is an idle-held thrust below it (Allocator drops it without changing the status).
inline constexpr double kRoundOff = 1e-13;
/// Relative to a thruster's rating: a thrust above it by less is round-off, not a violation.
inline constexpr double kLimitRoundOff = 1e-12;
/// Relative to the largest thrust of the call, or to the largest rating if that is larger (a limited
/// table's certificate is absolute on that scale): a projection that moves a force by less is within
/// the tolerance the generator certifies stored nodes to (docs/allocation.md#scales: 1e-12 of the
/// node's thrust scale, blended over a cell), so the status stays what the table said; only a
/// larger move (an infeasible node's least violation, an external answer) makes it `infeasible`.
inline constexpr double kCertifiedMove = 1e-11;
/// Project's result when it changed a force beyond the certified tolerance.
inline constexpr int kProjected = 2;


/// sqrt(x^2 + y^2); std::hypot only where the squares could overflow or underflow.
inline double Norm(double x, double y) noexcept {
  const double ax = std::fabs(x);
  const double ay = std::fabs(y);
  if (ax < 1e150 && ay < 1e150 && (ax > 1e-150 || ay > 1e-150 || (ax == 0.0 && ay == 0.0))) {
    return std::sqrt(x * x + y * y);
  }
  return std::hypot(x, y);
}

/// Forces t (2N entries) of `view`'s thrusters -> fx, fy, thrust (|T~|) and theta (with `sector`
/// the angle clamped into [-theta_bar, theta_bar], else atan2's in (-pi, pi]; 0 for a tunnel or a
/// zero force). With `sector`, a force the clamp moves by more than kRoundOff of the largest thrust
/// is projected onto the clamped direction (thrust cos(dtheta), 0 when negative: the nearest force
/// of that direction), and a thrust beyond its rating by more than kLimitRoundOff is cut to it (a
/// tunnel's T~x to [-max_reverse_thrust, max_thrust], a fixed unit's to [0, max_thrust]). Returns
/// kProjected when it changed a force beyond kCertifiedMove (a smaller move still changes the
/// force, so that the commands give what `produced` reports, but keeps the status).
template <int N>
int Project(const TableView& view, const double* t, bool sector, double* fx, double* fy, double* thrust,
            double* theta) noexcept {
  const TableData& d = view.data();
  double raw_largest = 0.0;
  for (int i = 0; i < N; ++i) {
    fx[i] = t[2 * i];
    fy[i] = t[2 * i + 1];
    thrust[i] = Norm(fx[i], fy[i]);
    raw_largest = thrust[i] > raw_largest ? thrust[i] : raw_largest;
  }
  int result = 0;
  const double moved = kRoundOff * raw_largest;
  // The certified tolerance is absolute on a limited table (1e-12 of the node's thrust scale, which
  // is at least the largest rating there), relative to the demand's thrust on an unlimited one.
  double scale = raw_largest;
  for (int i = 0; d.max_thrust != nullptr && i < N; ++i) {
    const double r = d.max_thrust[i];
    scale = r > scale && r < std::numeric_limits<double>::infinity() ? r : scale;
  }
  const double certified = kCertifiedMove * scale;
  for (int i = 0; i < N; ++i) {
    const bool tunnel = view.has_fixed_axis() && view.fixed_axis(i);  // a fixed unit's reverse rating is 0
    theta[i] = thrust[i] > 0.0 && !tunnel ? std::atan2(fy[i], fx[i]) : 0.0;
    if (!sector) continue;
    const double rating = d.max_thrust != nullptr ? d.max_thrust[i] : std::numeric_limits<double>::infinity();
    if (tunnel) {
      const double reverse = d.max_reverse_thrust[i];
      if (fx[i] > rating * (1.0 + kLimitRoundOff) || -fx[i] > reverse * (1.0 + kLimitRoundOff)) {
        const double cut = fx[i] > 0.0 ? rating : -reverse;
        if (std::fabs(fx[i] - cut) > certified) result |= kProjected;
        fx[i] = cut;
        thrust[i] = std::fabs(fx[i]);
      }
      continue;
    }
    // On a feasible table theta is inside [-theta_bar, theta_bar] up to round-off; the clamp
    // removes that round-off.
    const double bar = d.max_swing[i];
    const double clamped = theta[i] > bar ? bar : (theta[i] < -bar ? -bar : theta[i]);
    const double move = thrust[i] * std::fabs(theta[i] - clamped);
    if (move > moved) {
      const double c = std::cos(clamped), s = std::sin(clamped);
      const double along = fx[i] * c + fy[i] * s;
      const double p = along > 0.0 ? along : 0.0;
      fx[i] = p * c;
      fy[i] = p * s;
      thrust[i] = p;
      if (move > certified) result |= kProjected;
    }
    theta[i] = clamped;
    if (thrust[i] > rating * (1.0 + kLimitRoundOff)) {
      if (thrust[i] - rating > certified) result |= kProjected;
      const double f = rating / thrust[i];
      fx[i] *= f;
      fy[i] *= f;
      thrust[i] = rating;
    }
  }
  return result;
}

}  // namespace command
}  // namespace thrustlut
