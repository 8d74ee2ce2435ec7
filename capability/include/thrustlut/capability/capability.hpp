// DP capability analysis (docs/capability.md), quasi-static in the style of DNV-ST-0111 level 1:
// for each direction of the weather, the strongest wind whose total load (wind, current, wave
// drift, times a dynamic allowance) the layout's thrusters can balance, intact and after each
// single failure of a redundancy group; the worst-case single failure (WCSF) is the per-heading
// minimum over the groups. Every speed is decided by the exact attainability LP
// (thrustlut/attainability.hpp) at the generator's allowed sets.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut::capability {

/// A load table: rows (direction the weather comes from, deg clockwise from the bow; X, Y, N in the
/// layout's force units), directions increasing within one turn, interpolated linearly and periodically.
struct LoadTable {
  std::vector<double> deg, x, y, n;
  bool empty() const { return deg.empty(); }
  /// The load at `from_deg` (any angle; periodic).
  Eigen::Vector3d At(double from_deg) const;
};

/// The weather of a capability analysis (docs/capability.md#environment-file).
struct CapabilityEnvironment {
  std::string source;              ///< file read (messages, outputs)
  double dynamic_allowance = 1.25;  ///< every load times this
  double thrust_reserve = 0.0;      ///< fraction of every max_thrust held back, in [0, 1)
  double heading_step_deg = 10.0;   ///< headings 0, step, ..., < 360
  double max_wind_speed = 50.0;     ///< m/s: the search's ceiling (a heading that holds it reports it)
  double resolution = 0.1;          ///< m/s: width of the final bisection bracket
  /// Wind: the load table at reference_speed, scaled by (V / V_ref)^2 ...
  LoadTable wind;
  double wind_reference_speed = 0.0;
  /// ... or, when `wind_from_vessel`, the vessel file's wind model at V, tabulated at load time on a
  /// 1-deg grid at the reference speed 1 m/s (exact: the models are quadratic in V).
  bool wind_from_vessel = false;
  /// Current: the load at its own fixed speed (a table, or the vessel's current model / damping at
  /// current_speed tabulated on a 1-deg grid).
  LoadTable current;
  double current_speed = 0.0;
  /// Mean wave drift: the table at significant wave height reference_hs, scaled by (Hs(V) / Hs_ref)^2,
  /// Hs(V) by a table of (wind speed, Hs) or Pierson-Moskowitz's fully developed sea.
  LoadTable drift;
  double drift_reference_hs = 0.0;
  std::vector<double> hs_wind, hs_value;  ///< the (V, Hs) table; empty with Pierson-Moskowitz
  bool pierson_moskowitz = false;
  std::string vessel;  ///< the vessel file the models came from (empty: tables only)

  /// Significant wave height for wind speed V (m), 0 without wave drift.
  double Hs(double wind_speed) const;
  /// The total load times the dynamic allowance, weather from `from_deg`, wind speed V.
  Eigen::Vector3d Load(double from_deg, double wind_speed) const;
  /// The load path V -> Load is a straight line in V^2 (no drift, or none growing otherwise than
  /// V^2): on a convex attainable set the attainable speeds are then one interval [0, V*], and
  /// plain bisection finds V* (docs/capability.md#search).
  bool QuadraticInSpeed() const;
};

/// Reads and validates an environment file; InputError "file:line: field = value: rule".
CapabilityEnvironment LoadCapabilityEnvironment(const std::string& path);
CapabilityEnvironment ParseCapabilityEnvironment(const std::string& yaml_text, const std::string& source,
                                                 const std::string& base_dir);

/// One configuration's curve: the limiting wind speed per heading and what limits it.
struct Curve {
  std::string name;                 ///< "intact" or the failed group's name
  std::vector<int> failed;          ///< failed thrusters
  std::vector<double> speed;        ///< m/s per heading (max_wind_speed: at least that; 0: not even calm)
  std::vector<std::vector<int>> limiting;  ///< per heading: the thrusters at their limit there
  /// Per heading, per thruster of the layout: its thrust over its rating in the LP's allocation of
  /// the thrust that balances the limiting load (AttainabilityLp::ThrustFractions; at the ceiling
  /// the load at max_wind_speed), 0 for a failed thruster; empty at a heading where not even calm
  /// is held.
  std::vector<std::vector<double>> utilisation;
  int rank = 3;                     ///< authority left (3: surge, sway, yaw)
  std::string lost;                 ///< below rank 3: the lost degrees of freedom
};

struct CapabilityResult {
  std::vector<double> headings_deg;
  Curve intact;
  std::vector<Curve> groups;   ///< one per Layout::FailureGroups(), in its order
  std::vector<double> wcsf;    ///< per heading: the minimum over groups
  std::vector<int> wcsf_group; ///< per heading: index into groups of the minimum (the first on ties)
  long lp_solves = 0;          ///< attainability LPs solved
  bool scanned = false;        ///< the search scanned in 1 m/s steps before bisecting (not quadratic or pieced)
};

/// Runs the analysis. InputError when a thruster lacks max_thrust.
CapabilityResult Analyse(const Layout& layout, const CapabilityEnvironment& env);

/// The lowest of `speed` over headings within +-30 deg of the bow, and over all headings.
double BowMinimum(const std::vector<double>& headings_deg, const std::vector<double>& speed);
double Minimum(const std::vector<double>& speed);

/// "intact 21.3 m/s bow (+-30 deg), 14.2 m/s all round; WCSF 12.0 / 6.1 m/s (without stern-port)".
std::string SummaryText(const CapabilityResult& r);

/// capability.json (docs/capability.md#outputs), capability.csv.
std::string ToJson(const Layout& layout, const CapabilityEnvironment& env, const CapabilityResult& r);
std::string ToCsv(const Layout& layout, const CapabilityResult& r);

}  // namespace thrustlut::capability
