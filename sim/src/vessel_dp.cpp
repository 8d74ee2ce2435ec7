// Your own vessel in the DP loop (vessel_dp.hpp; docs/vessels.md#the-loop).
#include "thrustlut/sim/vessel_dp.hpp"

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <random>
#include <cmath>

#include "sim_internal.hpp"
#include "thrustlut/sim/environment_loads.hpp"

namespace thrustlut::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr int kMaxState = 6 + 2 * kMaxThrusters;
using detail::FromEigen;
using detail::ToEigen;

// Plant state: eta (3), nu (3), then the actual thrust T_i and angle theta_i (from the mount) per thruster.
struct State {
  double v[kMaxState] = {};
};

struct Commands {
  double thrust[kMaxThrusters] = {};
  double theta[kMaxThrusters] = {};  // unwrapped next to the present angle
};

class VesselPlant {
 public:
  VesselPlant(const Vessel& v, const Layout& layout) : v_(v), layout_(layout), n_(static_cast<int>(layout.thrusters.size())) {
    minv_ = ToEigen(v.mass).inverse();
  }
  static int T(int i) { return 6 + 2 * i; }
  static int Theta(int i) { return 7 + 2 * i; }
  int size() const { return 6 + 2 * n_; }

  void SetEnvironment(const Environment& e) { env_ = e; }
  /// The wave drift's present magnitude (mean + slow variation), held over a control step.
  void SetDrift(double magnitude) { drift_ = magnitude; }
  const Environment& environment() const { return env_; }

  // The thrusters' force and moment (T_i along mount + theta_i; N = -y X + x Y).
  void Produced(const State& s, double tau[3]) const {
    tau[0] = tau[1] = tau[2] = 0.0;
    for (int i = 0; i < n_; ++i) {
      const Thruster& t = layout_.thrusters[static_cast<size_t>(i)];
      const double d = t.mount_angle + s.v[Theta(i)];
      const double fx = s.v[T(i)] * std::cos(d);
      const double fy = s.v[T(i)] * std::sin(d);
      tau[0] += fx;
      tau[1] += fy;
      tau[2] += -t.y * fx + t.x * fy;
    }
  }

  // Rate of thruster i's angle towards `target` and whether the slew limit holds it.
  double AngleRate(int i, double theta, double target, bool* limited) const {
    const ThrusterDynamics& d = v_.dynamics[static_cast<size_t>(i)];
    double rate = d.azimuth_gain * (target - theta);
    *limited = false;
    if (d.slew_rate > 0.0 && std::fabs(rate) > d.slew_rate) {
      rate = std::copysign(d.slew_rate, rate);
      *limited = true;
    }
    return rate;
  }

  void Derivative(const State& s, const Commands& c, State* d) const {
    const double psi = s.v[2];
    const double cp = std::cos(psi), sp = std::sin(psi);
    d->v[0] = cp * s.v[3] - sp * s.v[4];  // eta' = R(psi) nu
    d->v[1] = sp * s.v[3] + cp * s.v[4];
    d->v[2] = s.v[5];
    // The current: through the damping of the relative velocity, or (with current coefficients)
    // as its own load while the damping acts on the vessel's velocity.
    double uc[2] = {0.0, 0.0}, current[3] = {0.0, 0.0, 0.0};
    if (v_.current.kind == WindModel::Kind::kTable) {
      CurrentLoad(v_, env_.current, psi, current);
    } else {
      CurrentInBody(env_.current, psi, uc);
    }
    const double nur[3] = {s.v[3] - uc[0], s.v[4] - uc[1], s.v[5]};
    double tau[3], wind[3];
    Produced(s, tau);
    WindLoad(v_, env_.wind, psi, s.v[3], s.v[4], wind);
    // Wave drift: along the waves' travel (from + pi) in the earth frame, rotated into the body frame.
    const double travel = env_.drift.from + kPi - psi;
    wind[0] += drift_ * std::cos(travel);
    wind[1] += drift_ * std::sin(travel);
    Eigen::Vector3d rhs;
    for (int a = 0; a < 3; ++a) {
      double damp = v_.quadratic_damping[a] * std::fabs(nur[a]) * nur[a];
      for (int b = 0; b < 3; ++b) damp += v_.damping[a][b] * nur[b];
      rhs(a) = tau[a] + wind[a] + current[a] - damp;
    }
    const Eigen::Vector3d acc = minv_ * rhs;  // M nu' = tau + tau_wind - D nu_r - D_q |nu_r| nu_r
    for (int a = 0; a < 3; ++a) d->v[3 + a] = acc(a);
    for (int i = 0; i < n_; ++i) {
      const Thruster& t = layout_.thrusters[static_cast<size_t>(i)];
      const ThrusterDynamics& dyn = v_.dynamics[static_cast<size_t>(i)];
      // The unit's local control cuts the thrust while it turns: cos of the angle still to go,
      // none beyond 90 deg, so that a slewing unit does not push the wrong way.
      double goal = c.thrust[i];
      if (dyn.reduce_while_turning && !t.fixed_axis()) goal *= std::max(0.0, std::cos(c.theta[i] - s.v[Theta(i)]));
      double rate = (goal - s.v[T(i)]) / dyn.thrust_time_constant;
      if (dyn.thrust_rate > 0.0 && t.limited()) {
        const double cap = dyn.thrust_rate * t.max_thrust;
        rate = std::clamp(rate, -cap, cap);
      }
      d->v[T(i)] = rate;
      bool limited = false;
      d->v[Theta(i)] = t.fixed_axis() ? 0.0 : AngleRate(i, s.v[Theta(i)], c.theta[i], &limited);
    }
  }

  void Rk4(State* s, const Commands& c, double h) const {
    detail::Rk4Step(s, size(), h, [&](const State& x, State* dx) { Derivative(x, c, dx); });
  }

 private:
  const Vessel& v_;
  const Layout& layout_;
  int n_;
  Eigen::Matrix3d minv_;
  Environment env_;
  double drift_ = 0.0;
};

// Standard normal numbers from the standard's mt19937_64 by Box-Muller (written out: the library's
// normal_distribution may differ between implementations, and runs must repeat bit for bit).
class Gaussian {
 public:
  explicit Gaussian(unsigned seed) : rng_(seed) {}
  double operator()() {
    if (have_) {
      have_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;          // [0, 1)
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kPi * u2);
    have_ = true;
    return r * std::cos(2.0 * kPi * u2);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool have_ = false;
};

// How far angle theta (from the mount) is outside thruster t's allowed set, rad (<= 0: inside).
double SectorExcess(const Thruster& t, double theta) {
  if (t.fixed_axis()) return std::fabs(theta);  // its axis is fixed: any angle is outside
  double excess = t.type == ThrusterType::kAzimuth ? std::fabs(theta) - t.max_swing : -kPi;
  const double dir = t.mount_angle + theta;
  for (const ForbiddenZone& z : t.forbidden_zones) {
    // Inside the zone from z.from to z.to (positive sense): depth = distance to the nearer edge.
    const double width = std::fmod(std::fmod(z.to - z.from, kTwoPi) + kTwoPi, kTwoPi);
    const double into = std::fmod(std::fmod(dir - z.from, kTwoPi) + kTwoPi, kTwoPi);
    if (into > 0.0 && into < width) excess = std::max(excess, std::min(into, width - into));
  }
  return excess;
}

double Wrap(double a) { return std::remainder(a, kTwoPi); }

// Whether turning by `delta` (signed, rad) from absolute direction `start` sweeps into a zone of t.
bool SweepsIntoZone(const Thruster& t, double start, double delta) {
  const double s0 = delta >= 0.0 ? start : start + delta;
  const double len = std::fabs(delta);
  for (const ForbiddenZone& z : t.forbidden_zones) {
    const double width = std::fmod(std::fmod(z.to - z.from, kTwoPi) + kTwoPi, kTwoPi);
    const double a = std::fmod(std::fmod(z.from - s0, kTwoPi) + kTwoPi, kTwoPi);  // zone start after the sweep's
    const double b = std::fmod(std::fmod(s0 - z.from, kTwoPi) + kTwoPi, kTwoPi);  // sweep start after the zone's
    if (a < len || b < width) return true;
  }
  return false;
}

// The angle a 360-degree unit turns to for command `target` from `theta` (both from its mount):
// the short way, unless that sweeps through a forbidden zone and the long way does not.
double TurnTarget(const Thruster& t, double theta, double target) {
  const double shorter = Wrap(target - theta);
  if (t.forbidden_zones.empty() || shorter == 0.0) return theta + shorter;
  const double longer = shorter - std::copysign(kTwoPi, shorter);
  const double start = t.mount_angle + theta;
  if (SweepsIntoZone(t, start, shorter) && !SweepsIntoZone(t, start, longer)) return theta + longer;
  return theta + shorter;
}

// Shaft speed giving thrust T: T = k n|n| ahead, k e n|n| in reverse (a tunnel's e).
double ShaftSpeed(const Thruster& t, double thrust) {
  const double k = t.thrust_coefficient * (thrust < 0.0 ? t.reverse_efficiency : 1.0);
  return std::copysign(std::sqrt(std::fabs(thrust) / k), thrust);
}


}  // namespace

PidGains DesignPid(const Vessel& vessel, const ControllerSpec& spec) {
  PidGains g;
  if (spec.gains_given) {
    for (int a = 0; a < 3; ++a) {
      g.kp[a][a] = spec.kp[a];
      g.kd[a][a] = spec.kd[a];
      g.ki[a][a] = spec.ki[a];
    }
    return g;
  }
  // Pole placement per axis as MSS's PIDnonlinearMIMO (Fossen's MIMO nonlinear PID): on the
  // diagonal of M, K_p = M_d Omega^2, K_d = 2 Z Omega M_d, K_i = integral_ratio Omega K_p.
  const Eigen::Matrix3d md = ToEigen(vessel.mass).diagonal().asDiagonal();
  const Eigen::Vector3d w(spec.omega_n[0], spec.omega_n[1], spec.omega_n[2]);
  const Eigen::Vector3d z(spec.zeta[0], spec.zeta[1], spec.zeta[2]);
  const Eigen::Matrix3d kp = md * w.cwiseProduct(w).asDiagonal();
  const Eigen::Matrix3d kd = md * (2.0 * z.cwiseProduct(w)).asDiagonal();
  const Eigen::Matrix3d ki = spec.integral_ratio * kp * w.asDiagonal();
  FromEigen(kp, g.kp);
  FromEigen(kd, g.kd);
  FromEigen(ki, g.ki);
  return g;
}

VesselDpResult RunVesselDp(const Vessel& vessel, const Scenario& sc, const DpPlant& plant, DpAllocator& allocator) {
  const Layout& layout = plant.layout;
  if (layout.thrusters.size() != vessel.layout.thrusters.size()) {
    throw InputError("simulate dp: the table has " + std::to_string(layout.thrusters.size()) + " thrusters but vessel '" +
                     vessel.name + "' (" + vessel.source + ") has " + std::to_string(vessel.layout.thrusters.size()));
  }
  const int n = static_cast<int>(layout.thrusters.size());
  VesselPlant model(vessel, layout);
  model.SetEnvironment(sc.environment);
  const PidGains gains = DesignPid(vessel, sc.controller);
  const Eigen::Matrix3d kp = ToEigen(gains.kp), kd = ToEigen(gains.kd), ki = ToEigen(gains.ki);
  const bool integral = ki.cwiseAbs().maxCoeff() > 0.0;
  const Eigen::Matrix3d ki_inv = integral ? Eigen::Matrix3d(ki.inverse()) : Eigen::Matrix3d::Zero();
  // Back-calculation time constant per axis (docs/vessels.md#anti-windup): 1 / omega_n.
  Eigen::Vector3d aw_rate;
  for (int a = 0; a < 3; ++a) aw_rate(a) = sc.controller.gains_given ? 0.1 : sc.controller.omega_n[a];

  VesselDpResult result;
  VesselMetrics& vm = result.metrics;
  DpMetrics& m = vm.dp;
  vm.vessel = vessel.name;
  vm.scenario = sc.name;
  m.case_id = 0;
  m.allocator = allocator.name();
  m.noise = sc.noise_frequency > 0.0;
  m.azimuth_travel.assign(static_cast<size_t>(n), 0.0);
  m.swing_reversals.assign(static_cast<size_t>(n), 0);
  m.max_shaft_speed.assign(static_cast<size_t>(n), 0.0);
  m.shaft_speed_integral.assign(static_cast<size_t>(n), 0.0);
  for (const Thruster& t : layout.thrusters) m.max_swing.push_back(t.max_swing);
  m.max_angle_excess_commanded = -INFINITY;
  m.max_angle_excess_actual = -INFINITY;
  vm.max_sector_excess_actual = -INFINITY;
  m.max_thrust_excess = layout.limited() ? -INFINITY : NAN;

  detail::FailureTracker failure(sc.failure, layout, &m.failure);

  const long steps = std::lround(sc.duration / sc.control_dt);
  const int substeps = static_cast<int>(std::lround(sc.control_dt / sc.plant_dt));
  const double h = sc.control_dt / substeps;
  result.samples.reserve(static_cast<size_t>(steps + 1));

  State s;
  for (int a = 0; a < 3; ++a) s.v[a] = sc.initial[a];
  double setpoint[3] = {sc.setpoint[0], sc.setpoint[1], sc.setpoint[2]};
  double eta_d[3] = {sc.initial[0], sc.initial[1], sc.initial[2]};  // the reference model starts where the vessel is
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  Commands cmd_in;
  DpCommand cmd;
  size_t next_event = 0;
  double sum_sq[3] = {}, sum_pos_sq = 0.0, sum_force_error[3] = {};
  long samples = 0, saturated_steps = 0;
  double saturated_sum_sq = 0.0, alloc_total = 0.0;
  int last_sign[kMaxThrusters] = {};
  Environment env = sc.environment;
  Gaussian gauss(sc.seed);
  GustSeries gust = env.wind.gusts ? GustSeries(env.wind.speed, sc.seed) : GustSeries();
  double drift_variation = env.drift.spread * gauss();  // stationary start
  const double ref_gain = sc.controller.reference_time_constant > 0.0
                              ? 1.0 - std::exp(-sc.control_dt / sc.controller.reference_time_constant)
                              : 1.0;

  for (long k = 0; k <= steps; ++k) {
    const double t = k * sc.control_dt;
    while (next_event < sc.events.size() && sc.events[next_event].t <= t + 1e-9 * sc.control_dt) {
      const ScenarioEvent& e = sc.events[next_event++];
      for (int a = 0; a < 3; ++a) {
        if (e.has_setpoint[a]) setpoint[a] = e.setpoint[a];
      }
      if (e.has_current) env.current = e.current;
      if (e.has_wind) {
        env.wind = e.wind;
        gust = env.wind.gusts ? GustSeries(env.wind.speed, sc.seed + static_cast<unsigned>(next_event)) : GustSeries();
      }
      if (e.has_drift) env.drift = e.drift;
      model.SetEnvironment(env);
    }
    // The drift's slow variation: first-order Gauss-Markov, exact at the control step.
    if (k > 0) {
      const double a = std::exp(-sc.control_dt / env.drift.time_constant);
      drift_variation = a * drift_variation + env.drift.spread * std::sqrt(1.0 - a * a) * gauss();
    }
    model.SetDrift(env.drift.mean + drift_variation);
    // The wind's gusts along its mean direction, held over the control step.
    if (env.wind.gusts) {
      Environment now = env;
      now.wind.speed = std::max(0.0, env.wind.speed + gust(t));
      model.SetEnvironment(now);
    }
    double meas[3] = {s.v[0], s.v[1], s.v[2]};
    if (sc.noise_frequency > 0.0) {
      const double wave = std::sin(kTwoPi * sc.noise_frequency * t);
      for (int a = 0; a < 3; ++a) meas[a] += sc.noise_amplitude[a] * wave;
    }
    const Eigen::Vector3d e_n(meas[0] - eta_d[0], meas[1] - eta_d[1], Wrap(meas[2] - eta_d[2]));
    const double c = std::cos(meas[2]), sn = std::sin(meas[2]);
    Eigen::Matrix3d rt;  // R(psi)^T
    rt << c, sn, 0.0, -sn, c, 0.0, 0.0, 0.0, 1.0;
    const Eigen::Vector3d nu(s.v[3], s.v[4], s.v[5]);
    Eigen::Vector3d tau = -rt * (kp * e_n + ki * z) - kd * nu;  // tau = -R^T (K_p e + K_i z) - K_d nu
    if (sc.controller.wind_feedforward) {
      double w[3];
      WindLoad(vessel, env.wind, meas[2], 0.0, 0.0, w);
      tau += ThrustToBalance(Eigen::Vector3d(w[0], w[1], w[2]));
    }
    double tau_cmd[3] = {tau(0), tau(1), tau(2)};
    double theta[kMaxThrusters];
    for (int i = 0; i < n; ++i) theta[i] = s.v[VesselPlant::Theta(i)];
    const bool failed_now = failure.Failed(t, sc.control_dt);
    if (failed_now) {
      for (int i : failure.thrusters()) s.v[VesselPlant::T(i)] = 0.0;  // the units trip: no thrust from now on
    }
    failure.Detect(t, sc.control_dt, allocator);
    const auto t0 = std::chrono::steady_clock::now();
    allocator.Allocate(tau_cmd, theta, &cmd);
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    alloc_total += spent;
    vm.allocation_time_max = std::max(vm.allocation_time_max, spent);
    ++m.allocation_status_counts[static_cast<int>(cmd.status)];
    const bool saturated = cmd.status == AllocStatus::kSaturated || cmd.clipped;
    // Integral with back-calculation anti-windup: while the allocator saturates, the integral is
    // pulled so that K_i R^T z moves towards the force the allocator could produce.
    Eigen::Vector3d zdot = e_n;
    if (integral && saturated && sc.controller.anti_windup) {
      const Eigen::Vector3d deficit(tau_cmd[0] - cmd.produced[0], tau_cmd[1] - cmd.produced[1], tau_cmd[2] - cmd.produced[2]);
      zdot += ki_inv * (rt.transpose() * aw_rate.cwiseProduct(deficit));
    }
    z += sc.control_dt * zdot;

    for (int i = 0; i < n; ++i) {
      const Thruster& th = layout.thrusters[static_cast<size_t>(i)];
      cmd_in.thrust[i] = cmd.thruster[i].thrust;
      // A sector unit's command stays in its sector (no wrap); a 360 unit turns the short way.
      double target = cmd.theta_cmd[i];
      if (th.type == ThrusterType::kAzimuth360) target = TurnTarget(th, theta[i], target);
      cmd_in.theta[i] = th.fixed_axis() ? 0.0 : target;
      if (failed_now && failure.IsFailed(i)) {
        cmd_in.thrust[i] = 0.0;  // a failed unit gives nothing and its angle stays where it stopped
        cmd_in.theta[i] = theta[i];
      }
      m.max_angle_excess_commanded = std::max(m.max_angle_excess_commanded, SectorExcess(th, cmd.theta_cmd[i]));
      if (th.limited()) {
        const double over = th.fixed_axis() ? std::max(cmd_in.thrust[i] - th.max_thrust, -cmd_in.thrust[i] - th.max_reverse_thrust)
                                        : cmd_in.thrust[i] - th.max_thrust;
        m.max_thrust_excess = std::max(m.max_thrust_excess, over);
      }
    }
    if (saturated) {
      const double e = std::fabs(e_n(2));
      ++saturated_steps;
      saturated_sum_sq += e * e;
      m.psi_error_max_while_saturated = std::max(m.psi_error_max_while_saturated, e);
    }

    DpSample row;
    row.t = t;
    double prod[3];
    model.Produced(s, prod);
    const double err[3] = {s.v[0] - eta_d[0], s.v[1] - eta_d[1], Wrap(s.v[2] - eta_d[2])};
    for (int a = 0; a < 3; ++a) {
      row.ref[a] = eta_d[a];
      row.eta[a] = s.v[a];
      row.nu[a] = s.v[3 + a];
      row.tau_cmd[a] = tau_cmd[a];
      row.tau_prod[a] = prod[a];
      sum_sq[a] += err[a] * err[a];
      m.max_abs_error[a] = std::max(m.max_abs_error[a], std::fabs(err[a]));
      sum_force_error[a] += std::fabs(tau_cmd[a] - prod[a]);
    }
    const double pos = std::hypot(err[0], err[1]);
    sum_pos_sq += pos * pos;
    vm.position_error_max = std::max(vm.position_error_max, pos);
    vm.heading_error_max = std::max(vm.heading_error_max, std::fabs(err[2]));
    failure.Record(t, sc.control_dt, pos, std::fabs(err[2]), saturated);
    for (int i = 0; i < n; ++i) {
      const Thruster& th = layout.thrusters[static_cast<size_t>(i)];
      const double thrust = s.v[VesselPlant::T(i)];
      row.n[i] = ShaftSpeed(th, thrust);
      row.theta[i] = s.v[VesselPlant::Theta(i)];
      row.theta_cmd[i] = cmd_in.theta[i];
      row.thrust[i] = thrust;
    }
    result.samples.push_back(row);
    ++samples;

    bool finite = true;
    for (int j = 0; j < model.size(); ++j) finite = finite && std::isfinite(s.v[j]);
    if (!finite || pos > 1e3 * std::max(1.0, vessel.length)) {
      m.diverged = true;
      m.diverged_at = t;
      break;
    }
    if (k == steps) break;

    // Reference model: first-order low-pass on each set-point (exact ZOH), heading along the short
    // way; it moves after the step's control (as the controller's integral).
    for (int a = 0; a < 3; ++a) {
      const double diff = a == 2 ? Wrap(setpoint[a] - eta_d[a]) : setpoint[a] - eta_d[a];
      eta_d[a] += ref_gain * diff;
    }
    for (int sub = 0; sub < substeps; ++sub) {
      const State before = s;
      bool slew_limited = false;
      for (int i = 0; i < n; ++i) {
        bool lim = false;
        if (!layout.thrusters[static_cast<size_t>(i)].fixed_axis()) model.AngleRate(i, s.v[VesselPlant::Theta(i)], cmd_in.theta[i], &lim);
        slew_limited = slew_limited || lim;
      }
      if (slew_limited) vm.slew_limited_time += h;
      for (int i = 0; i < n; ++i) {
        const Thruster& th = layout.thrusters[static_cast<size_t>(i)];
        const double floor = 1e-3 * (th.limited() ? th.max_thrust : 1.0);
        if (!th.forbidden_zones.empty() && std::fabs(s.v[VesselPlant::T(i)]) > floor &&
            SectorExcess(th, s.v[VesselPlant::Theta(i)]) > 0.0) {
          vm.zone_thrust_time += h;
          break;
        }
      }
      model.Rk4(&s, cmd_in, h);
      for (int i = 0; i < n; ++i) {
        const Thruster& th = layout.thrusters[static_cast<size_t>(i)];
        const double th0 = before.v[VesselPlant::Theta(i)], th1 = s.v[VesselPlant::Theta(i)];
        m.azimuth_travel[static_cast<size_t>(i)] += std::fabs(th1 - th0);
        const double rate = (th1 - th0) / h;
        if (std::fabs(rate) > 1e-3) {
          const int sign = rate > 0 ? 1 : -1;
          if (last_sign[i] != 0 && sign != last_sign[i]) ++m.swing_reversals[static_cast<size_t>(i)];
          last_sign[i] = sign;
        }
        vm.max_sector_excess_actual = std::max(vm.max_sector_excess_actual, SectorExcess(th, th1));
        m.max_angle_excess_actual = vm.max_sector_excess_actual;
        // Energy proxy k |n|^3 from the actual thrust (trapezoid over the step).
        const double t0v = before.v[VesselPlant::T(i)], t1v = s.v[VesselPlant::T(i)];
        const double n0 = std::fabs(ShaftSpeed(th, t0v)), n1 = std::fabs(ShaftSpeed(th, t1v));
        vm.energy += 0.5 * th.thrust_coefficient * (n0 * n0 * n0 + n1 * n1 * n1) * h;
        m.max_shaft_speed[static_cast<size_t>(i)] = std::max(m.max_shaft_speed[static_cast<size_t>(i)], n1);
        m.shaft_speed_integral[static_cast<size_t>(i)] += 0.5 * (n0 + n1) * h;
      }
    }
  }
  for (int a = 0; a < 3; ++a) {
    m.rms_error[a] = std::sqrt(sum_sq[a] / static_cast<double>(samples));
    m.mean_abs_force_error[a] = sum_force_error[a] / static_cast<double>(samples);
  }
  vm.position_error_rms = std::sqrt(sum_pos_sq / static_cast<double>(samples));
  for (double v : m.azimuth_travel) m.azimuth_travel_total += v;
  m.power_integral = vm.energy;
  m.time_saturated = static_cast<double>(saturated_steps) * sc.control_dt;
  if (saturated_steps > 0) m.psi_error_rms_while_saturated = std::sqrt(saturated_sum_sq / static_cast<double>(saturated_steps));
  vm.allocation_time_mean = alloc_total / static_cast<double>(samples);
  vm.combination_switches = allocator.switches();
  failure.Finish(result.samples.empty() ? 0.0 : result.samples.back().t, sc.control_dt);
  return result;
}

std::string VesselMetricsJson(const VesselMetrics& m) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(MetricsJson(m.dp));
  j["vessel"] = m.vessel;
  j["scenario"] = m.scenario;
  j["energy"] = m.energy;
  j["position_error_max_m"] = m.position_error_max;
  j["position_error_rms_m"] = m.position_error_rms;
  j["heading_error_max_rad"] = m.heading_error_max;
  j["slew_limited_time_s"] = m.slew_limited_time;
  j["allocation_time_per_step_s"] = {{"mean", m.allocation_time_mean}, {"max", m.allocation_time_max}};
  j["max_sector_excess_actual_rad"] = m.max_sector_excess_actual;
  j["zone_thrust_time_s"] = m.zone_thrust_time;
  j["combination_switches"] = m.combination_switches;
  return j.dump(2);
}

}  // namespace thrustlut::sim
