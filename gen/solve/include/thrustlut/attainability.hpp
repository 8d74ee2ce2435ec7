// The exact attainability test of redundancy and capability analysis (docs/capability.md#attainability):
// is a demand tau attainable by a layout's allowed sets (the generator's: sector edges, tunnel
// segments, inscribed thrust polygons; forbidden zones by their convex combinations) when some
// thrusters have failed? One linear programme (COIN-OR Clp, dual simplex, warm-started) per call.
#pragma once

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut {

/// A utilisation up to this much above 1 still counts as attainable (the LP's tolerances act on
/// rows scaled to the largest thrust, so this is relative).
inline constexpr double kAttainabilitySlack = 1e-9;

/// The attainability of demands for one failure configuration of a layout. Not thread-safe (one
/// instance per worker); cheap to call repeatedly: each call changes three row bounds and
/// re-solves from the last optimal basis.
class AttainabilityLp {
 public:
  /// `failed`: thrusters (indices into layout.thrusters) that give no thrust. `thrust_reserve` in
  /// [0, 1): every thrust limit is held back by this fraction. Every thruster must have max_thrust
  /// (InputError otherwise: the attainable set would be unbounded).
  explicit AttainabilityLp(const Layout& layout, const std::vector<int>& failed = {}, double thrust_reserve = 0.0);
  ~AttainabilityLp();
  AttainabilityLp(const AttainabilityLp&) = delete;
  AttainabilityLp& operator=(const AttainabilityLp&) = delete;
  AttainabilityLp(AttainabilityLp&&) noexcept;
  AttainabilityLp& operator=(AttainabilityLp&&) noexcept;

  /// The utilisation of tau: the smallest u >= 0 such that tau is attainable when every thrust limit
  /// is multiplied by u (sector edges and zones unchanged). tau is attainable exactly when u <= 1;
  /// infinity when no u serves (tau outside the span of the remaining thrusters, or out of their
  /// sectors). For a layout with combinations, the smallest over them.
  double Utilisation(const Eigen::Vector3d& tau);
  /// Utilisation(tau) <= 1 + kAttainabilitySlack.
  bool Attainable(const Eigen::Vector3d& tau) { return Utilisation(tau) <= 1.0 + kAttainabilitySlack; }
  /// Thrusters whose limit binds (a positive multiplier) at the last finite Utilisation's optimum,
  /// increasing indices into the layout; empty before the first call or after an infinite one.
  const std::vector<int>& Limiting() const;
  /// Each thruster's thrust at that same optimum over its rating, |T_i| / max_thrust (a tunnel
  /// pushing in reverse: / max_reverse_thrust), indexed like the layout's thrusters, 0 for a failed
  /// one; empty when Limiting() is. Where some limits do not bind the optimum is one of many, so
  /// the fractions of the thrusters that do not limit are one allocation, not the least one.
  const std::vector<double>& ThrustFractions() const;

  /// Rank of the remaining thrusters' force matrix (3 = authority in surge, sway and yaw).
  int rank() const;
  /// Below rank 3, the lost degrees of freedom in words ("yaw", "sway and yaw", ...): the force
  /// directions orthogonal to what the remaining thrusters span, each named by its largest
  /// component of (X, Y, N / L). Empty at rank 3.
  std::string LostAuthority() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thrustlut
