// Your own vessel in the DP loop (docs/vessels.md): the vessel file's 3-DOF model with current and
// wind, thrusters with slew and thrust-rate limits, a PID designed from M and omega_n, zeta per
// axis with a set-point reference model and anti-windup, driven through a DpAllocator.
//
// Plant (body frame, nu_r = nu - nu_c the velocity relative to the water):
//   eta' = R(psi) nu,   M nu' = tau_thrusters + tau_wind - D nu_r - D_q |nu_r| nu_r
//   T_i' = clamp((T_i,cmd - T_i) / T_T, +-r_T T_max),   theta_i' = clamp(K_a (theta_i,cmd - theta_i), +-slew)
// Controller (Fossen's MIMO nonlinear PID, as MSS's PIDnonlinearMIMO; e = eta - eta_d, psi's part wrapped):
//   tau = -R(psi)^T (K_p e + K_i z) - K_d nu,   z' = e (+ the anti-windup term while saturated)
//   K_p = M_d Omega^2, K_d = 2 Z Omega M_d, K_i = integral_ratio Omega K_p (M_d: M's diagonal).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/configuration_allocator.hpp"
#include "thrustlut/failure_set.hpp"
#include "thrustlut/sim/dp.hpp"
#include "thrustlut/sim/scenario.hpp"
#include "thrustlut/sim/vessel.hpp"

namespace thrustlut::sim {

/// Metrics of one vessel run: the paper loop's keys (DpMetrics) plus these.
struct VesselMetrics {
  DpMetrics dp;
  std::string vessel, scenario;
  double energy = 0.0;                ///< sum over thrusters of the integral of k |n|^3 dt (n from the actual thrust)
  double position_error_max = 0.0;    ///< m, max |(x, y) - (x_d, y_d)|
  double heading_error_max = 0.0;     ///< rad, max |psi - psi_d|
  double position_error_rms = 0.0;    ///< m
  double slew_limited_time = 0.0;     ///< s, time some azimuth turned at its slew-rate limit
  double allocation_time_mean = 0.0;  ///< s per control step
  double allocation_time_max = 0.0;   ///< s
  double max_sector_excess_actual = 0.0;  ///< rad, largest angle outside a unit's sector or inside a zone (<= 0: never)
  /// s, time some unit pushed (thrust above 1e-3 of its rating) while inside a forbidden zone: on
  /// its way between two allowed arcs, which no turning direction avoided.
  double zone_thrust_time = 0.0;
  long combination_switches = 0;  ///< a combination set's switches (0 for a single table)
};

struct VesselDpResult {
  VesselMetrics metrics;
  std::vector<DpSample> samples;  ///< ref = the reference model's eta_d
};

/// The controller's gains (docs/vessels.md#controller), 3x3 row-major each.
struct PidGains {
  double kp[3][3] = {}, kd[3][3] = {}, ki[3][3] = {};
};
PidGains DesignPid(const Vessel& vessel, const ControllerSpec& spec);

/// Allocators for a vessel: "lut" (the table), "pinv" (MSS's way: azimuths held at the fixed
/// angles that minimise the configuration matrix's condition number, unweighted pseudoinverse,
/// each unit clipped to its limits), "qp" (the exact online QP each step with thrust limits,
/// sectors and each azimuth's reach in one control step, |theta - theta_now| <= slew dt).
std::unique_ptr<DpAllocator> MakeVesselAllocator(const std::string& name, const DpPlant& plant, const Vessel& vessel,
                                                 double control_dt);

/// "lut" for a combination set (forbidden zones, wide sectors): the runtime's CombinationAllocator
/// with hysteresis `hysteresis` (docs/allocation.md#hysteresis). `data` must outlive the allocator.
std::unique_ptr<DpAllocator> MakeSetAllocator(const TableSetData& data, double hysteresis);

/// "lut" on a failure set (docs/capability.md#failure-in-the-loop): the intact table until the loop
/// reports a failure, then (with `switching`) that group's failure table; with `pinv`, the
/// pseudoinverse of the active configuration's table instead (the paper loop's pinv without the
/// failed columns). `set` and `data` must outlive the allocator.
std::unique_ptr<DpAllocator> MakeFailureAllocator(const FailureSet& set, const ConfigurationData& data, bool switching,
                                                  bool pinv = false);

/// "lut" on a pieced layout's failure set (format 5): the intact combination set until the loop
/// reports a failure, then (with `switching`) that group's set, each with hysteresis `hysteresis`.
/// `set` and `data` must outlive the allocator.
std::unique_ptr<DpAllocator> MakeFailureSetAllocator(const FailureSet& set, const CombinationConfigurationData& data,
                                                     double hysteresis, bool switching);

/// The fixed angles "pinv" holds (rad, relative to each mount; tunnels 0), and the condition
/// number they give.
std::vector<double> FixedPinvAngles(const Layout& layout, double* condition_number);

/// Runs the scenario. Throws InputError when the plant's layout is not the vessel's.
VesselDpResult RunVesselDp(const Vessel& vessel, const Scenario& scenario, const DpPlant& plant, DpAllocator& allocator);

/// metrics.json text: MetricsJson's keys plus the vessel run's.
std::string VesselMetricsJson(const VesselMetrics& m);

}  // namespace thrustlut::sim
