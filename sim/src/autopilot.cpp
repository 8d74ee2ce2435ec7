// The relay-tuned autopilot study (paper 000, docs/autopilot.md): plant, noise, exact relay cycle,
// relay experiment, PID course change.
#include "thrustlut/sim/autopilot.hpp"

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "thrustlut/layout.hpp"

namespace thrustlut::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Text(double v) { return FormatDouble(v); }

void RequirePositive(double v, const std::string& field, const std::string& unit) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw InputError(field + " = " + Text(v) + unit + ": must be finite and > 0");
  }
}

// Continuous plant with the held input(s): state (psi, r, delta), inputs (delta_cmd, d).
Eigen::Matrix<double, 5, 5> AugmentedPlant(const NomotoShip& s) {
  Eigen::Matrix<double, 5, 5> a = Eigen::Matrix<double, 5, 5>::Zero();
  a(0, 1) = 1.0;              // psi' = r
  a(1, 1) = -1.0 / s.T;       // T r' + r = K (delta + d)
  a(1, 2) = s.K / s.T;
  a(1, 4) = s.K / s.T;
  a(2, 2) = -1.0 / s.Tr;      // Tr delta' + delta = delta_cmd
  a(2, 3) = 1.0 / s.Tr;
  return a;
}

// The exact cycle's half-period problem: x(t) = E(t) [x0; M] with E the exponential of the plant
// augmented with the held command (the disturbance is absent: the cycle is the undisturbed one).
class CycleProblem {
 public:
  CycleProblem(const NomotoShip& ship, double M, double eps) : M_(M), eps_(eps) {
    a_ = AugmentedPlant(ship).topLeftCorner<4, 4>();
  }
  Eigen::Matrix4d Exp(double t) const { return (a_ * t).exp(); }

  // Initial state just after the switch to +M for half period h: heading -eps, (r0, delta0) from the
  // symmetry rows x(h)_{r,delta} = -(r0, delta0).
  Eigen::Vector4d Start(double h) const {
    const Eigen::Matrix4d e = Exp(h);
    const Eigen::Matrix2d s = e.block<2, 2>(1, 1) + Eigen::Matrix2d::Identity();
    const Eigen::Vector2d rhs = -e.block<2, 1>(1, 3) * M_ - e.block<2, 1>(1, 0) * (-eps_);
    const Eigen::Vector2d z = s.fullPivLu().solve(rhs);
    return Eigen::Vector4d(-eps_, z(0), z(1), M_);
  }
  // heading(h) - eps on the symmetric trajectory of half period h: zero at the cycle.
  double Residual(double h) const { return (Exp(h) * Start(h))(0) - eps_; }
  Eigen::Vector4d At(const Eigen::Vector4d& x0, double t) const { return Exp(t) * x0; }

 private:
  Eigen::Matrix4d a_;
  double M_;
  double eps_;
};

// Bisection of a sign change of f on [lo, hi] (f(lo) < 0 < f(hi)) down to round-off.
template <class F>
double Bisect(F f, double lo, double hi) {
  for (int it = 0; it < 200 && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (f(mid) < 0.0) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip
  return std::string(buf, r.ptr);
}

NomotoShip WakashioMaru() { return NomotoShip{"wakashio-maru", 7.38, 0.13, 3.36}; }

NomotoShip ShipByName(const std::string& name) {
  if (name == "wakashio-maru") return WakashioMaru();
  throw InputError("--ship = '" + name + "': unknown ship (known: wakashio-maru; or give --T, --K and --Tr)");
}

void ValidateShip(const NomotoShip& ship) {
  RequirePositive(ship.T, "--T (ship time constant T)", " s");
  RequirePositive(ship.K, "--K (Nomoto gain K)", " 1/s");
  RequirePositive(ship.Tr, "--Tr (steering-gear time constant T_r)", " s");
}

// ---------------------------------------------------------------------------------------------
NomotoPlant::NomotoPlant(const NomotoShip& ship, double dt, Discretisation discretisation)
    : ship_(ship), dt_(dt), discretisation_(discretisation) {
  ValidateShip(ship);
  RequirePositive(dt, "--dt", " s");
  if (discretisation_ == Discretisation::kExactZoh) {
    const Eigen::Matrix<double, 5, 5> e = (AugmentedPlant(ship) * dt).exp();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) phi_[i][j] = e(i, j);
      gu_[i] = e(i, 3);
      gd_[i] = e(i, 4);
    }
  }
}

void NomotoPlant::Reset(double heading, double yaw_rate, double rudder) {
  x_[0] = heading;
  x_[1] = yaw_rate;
  x_[2] = rudder;
}

void NomotoPlant::Step(double rudder_command, double disturbance) {
  if (discretisation_ == Discretisation::kPaperEq2) {
    const double T = ship_.T, K = ship_.K, Tr = ship_.Tr;
    // paper 000 eq. (2), steering gear: delta = Tr/(Tr+dt) delta' + dt/(Tr+dt) delta_cmd
    x_[2] = Tr / (Tr + dt_) * x_[2] + dt_ / (Tr + dt_) * rudder_command;
    // paper 000 eq. (2), Nomoto ship (eq. (1)): r = T/(T+dt) r' + K dt/(T+dt) (delta + d)
    x_[1] = T / (T + dt_) * x_[1] + K * dt_ / (T + dt_) * (x_[2] + disturbance);
    // integrator 1/s in the same scheme: psi = psi' + dt r
    x_[0] = x_[0] + dt_ * x_[1];
    return;
  }
  double next[3];
  for (int i = 0; i < 3; ++i) {
    next[i] = phi_[i][0] * x_[0] + phi_[i][1] * x_[1] + phi_[i][2] * x_[2] + gu_[i] * rudder_command +
              gd_[i] * disturbance;
  }
  for (int i = 0; i < 3; ++i) x_[i] = next[i];
}

// ---------------------------------------------------------------------------------------------
std::uint64_t GaussianNoise::NextU64() {
  // SplitMix64 (Steele, Lea & Flood 2014; the constants of Vigna's reference implementation).
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double GaussianNoise::Next() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  // Uniforms in (0, 1] from the top 53 bits, so log() never sees 0.
  const double u1 = (static_cast<double>(NextU64() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = (static_cast<double>(NextU64() >> 11) + 1.0) * 0x1.0p-53;
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * kPi * u2;
  spare_ = radius * std::sin(angle);
  have_spare_ = true;
  return radius * std::cos(angle);
}

// ---------------------------------------------------------------------------------------------
ExactRelayCycle ComputeExactRelayCycle(const NomotoShip& ship, double relay_amplitude_deg, double hysteresis_deg) {
  ValidateShip(ship);
  RequirePositive(relay_amplitude_deg, "--relay-amplitude-deg", " deg");
  if (!(std::isfinite(hysteresis_deg) && hysteresis_deg >= 0.0)) {
    throw InputError("--hysteresis-deg = " + Text(hysteresis_deg) + " deg: must be finite and >= 0");
  }
  const double M = relay_amplitude_deg;
  const double eps = hysteresis_deg;
  const CycleProblem problem(ship, M, eps);

  // Scan the half period on a geometric grid around the describing-function value pi sqrt(T Tr)
  // for the first sign change of the residual from - to + with a valid switch (yaw rate <= 0 there).
  const double h_df = kPi * std::sqrt(ship.T * ship.Tr);
  constexpr int kGrid = 600;
  const double h_lo = 0.02 * h_df;
  const double h_hi = 50.0 * h_df;
  const double ratio = std::pow(h_hi / h_lo, 1.0 / kGrid);
  double h_prev = h_lo;
  double f_prev = problem.Residual(h_prev);
  double h = kNaN;
  for (int i = 1; i <= kGrid; ++i) {
    const double h_next = h_lo * std::pow(ratio, i);
    const double f_next = problem.Residual(h_next);
    if (f_prev < 0.0 && f_next >= 0.0) {
      const double root = Bisect([&](double x) { return problem.Residual(x); }, h_prev, h_next);
      if (problem.Start(root)(1) <= 0.0) {
        h = root;
        break;
      }
    }
    h_prev = h_next;
    f_prev = f_next;
  }
  if (!std::isfinite(h)) {
    std::ostringstream s;
    s << "no symmetric relay cycle found for T = " << ship.T << " s, K = " << ship.K << " 1/s, Tr = " << ship.Tr
      << " s, M = " << M << " deg, eps = " << eps << " deg";
    throw std::runtime_error(s.str());
  }

  const Eigen::Vector4d x0 = problem.Start(h);
  // The heading falls after the switch until the yaw rate crosses zero, then rises to +eps at h.
  constexpr int kSub = 400;
  double t_lo = 0.0;
  double r_lo = x0(1);
  double t_peak = kNaN;
  for (int i = 1; i <= kSub; ++i) {
    const double t = h * i / kSub;
    const double r = problem.At(x0, t)(1);
    if (r_lo < 0.0 && r >= 0.0) {
      t_peak = Bisect([&](double x) { return problem.At(x0, x)(1); }, t_lo, t);
      break;
    }
    t_lo = t;
    r_lo = r;
  }
  if (!std::isfinite(t_peak)) t_peak = 0.0;  // yaw rate already zero at the switch
  ExactRelayCycle c;
  c.half_period = h;
  c.period = 2.0 * h;
  c.amplitude = -problem.At(x0, t_peak)(0);
  c.yaw_rate0 = x0(1);
  c.rudder0 = x0(2);
  c.peak_time = t_peak;
  return c;
}

CycleState ExactCycleState(const NomotoShip& ship, double relay_amplitude_deg, const ExactRelayCycle& cycle,
                           double hysteresis_deg, double t) {
  const CycleProblem problem(ship, relay_amplitude_deg, hysteresis_deg);
  Eigen::Vector4d x0(-hysteresis_deg, cycle.yaw_rate0, cycle.rudder0, relay_amplitude_deg);
  double sign = 1.0;
  double tau = std::fmod(t, cycle.period);
  if (tau < 0.0) tau += cycle.period;
  if (tau >= cycle.half_period) {  // second half: the mirror image of the first
    tau -= cycle.half_period;
    sign = -1.0;
  }
  const Eigen::Vector4d x = problem.At(x0, tau);
  return CycleState{sign * x(0), sign * x(1), sign * x(2)};
}

// ---------------------------------------------------------------------------------------------
RelayExperiment RunRelayExperiment(const NomotoShip& ship, const RelayExperimentConfig& config) {
  const char* why = "";
  if (!config.tuner.IsValid(&why)) throw InputError(std::string("relay tuner options: ") + why);
  RequirePositive(config.dt, "--dt", " s");
  NomotoPlant plant(ship, config.dt, config.discretisation);
  const double d = config.disturbance_deg;
  plant.Reset(0.0, 0.0, 0.0 - d);  // 0.0 - d: no negative zero in the outputs
  RelayTuner tuner(config.tuner);
  GaussianNoise noise(config.seed);
  RelayExperiment out;
  // The tuner ends by max_time (or earlier); the cap only guards against a broken tuner.
  const long cap = static_cast<long>(std::ceil((config.tuner.max_time + config.tuner.max_half_period) / config.dt)) + 10;
  if (!(config.record_every >= 1)) throw InputError("record_every must be >= 1");
  if (config.record) {
    out.samples.reserve(static_cast<size_t>(std::min<long>(cap / config.record_every + 2, 4000000)));
  }
  long k = 0;
  for (; k <= cap; ++k) {
    const double t = k * config.dt;
    const double measured = plant.heading() + (config.noise_deg > 0.0 ? config.noise_deg * noise.Next() : 0.0);
    const double error = 0.0 - measured;
    const double bias = tuner.bias();
    const double command = tuner.Update(t, error);
    if (config.record && (k % config.record_every == 0 || tuner.finished())) {
      out.samples.push_back(RelaySample{t, plant.heading(), error, command, plant.rudder(), bias});
    }
    if (tuner.finished()) break;
    plant.Step(command, d);
  }
  if (!tuner.finished()) throw std::logic_error("relay tuner did not end within max_time");
  out.result = tuner.result();
  out.duration = k * config.dt;
  return out;
}

// ---------------------------------------------------------------------------------------------
PidAutopilot::PidAutopilot(const PidGains& gains, const PidOptions& options, double dt, double measurement,
                           double integral)
    : g_(gains), o_(options), dt_(dt), y_prev_(measurement), integral_(integral) {}

double PidAutopilot::Update(double reference, double measurement) {
  const double e = reference - measurement;
  if (g_.Td > 0.0) {
    // Kp Td s / (1 + s Td/N) on -y, backward difference (Åström & Hägglund, Advanced PID Control §13).
    const double tf = g_.Td / o_.derivative_filter_n;
    derivative_ = (tf * derivative_ - g_.Kp * g_.Td * (measurement - y_prev_)) / (tf + dt_);
  }
  y_prev_ = measurement;
  const double v = g_.Kp * e + (g_.Ti > 0.0 ? integral_ : 0.0) + derivative_;
  const double lim = o_.rudder_limit_deg;
  const double u = v > lim ? lim : (v < -lim ? -lim : v);
  if (g_.Ti > 0.0) {
    const double tt = g_.Td > 0.0 ? std::sqrt(g_.Ti * g_.Td) : g_.Ti;
    integral_ += g_.Kp * dt_ / g_.Ti * e + dt_ / tt * (u - v);  // back-calculation anti-windup
  }
  return u;
}

CourseChange SimulateCourseChange(const NomotoShip& ship, const PidGains& gains, const CourseChangeConfig& config) {
  RequirePositive(config.dt, "--dt", " s");
  RequirePositive(config.duration_s, "course change duration", " s");
  if (!(std::isfinite(config.step_deg) && config.step_deg != 0.0)) {
    throw InputError("--course-change-deg = " + Text(config.step_deg) + " deg: must be finite and non-zero");
  }
  NomotoPlant plant(ship, config.dt, config.discretisation);
  const double d = config.disturbance_deg;
  plant.Reset(0.0, 0.0, 0.0 - d);  // 0.0 - d: no negative zero in the outputs
  GaussianNoise noise(config.seed);
  auto measure = [&] { return plant.heading() + (config.noise_deg > 0.0 ? config.noise_deg * noise.Next() : 0.0); };
  // Steady course keeping before the step: the integrator already holds -d (P control has none).
  const double first = measure();
  PidAutopilot pid(gains, config.pid, config.dt, first, gains.Ti > 0.0 ? 0.0 - d : 0.0);
  const double ref = config.step_deg;
  const double band = 0.02 * std::fabs(ref);
  const double dir = ref > 0.0 ? 1.0 : -1.0;
  CourseChange out;
  CourseChangeMetrics& m = out.metrics;
  const long steps = static_cast<long>(std::llround(config.duration_s / config.dt));
  if (!(config.record_every >= 1)) throw InputError("record_every must be >= 1");
  if (config.record) out.samples.reserve(static_cast<size_t>(steps / config.record_every + 2));
  long last_outside = 0;
  bool outside_at_end = false;
  double overshoot = 0.0;
  for (long k = 0; k <= steps; ++k) {
    const double t = k * config.dt;
    const double command = pid.Update(ref, k == 0 ? first : measure());
    const double heading = plant.heading();
    const double error = ref - heading;
    if (config.record && (k % config.record_every == 0 || k == steps)) {
      out.samples.push_back(CourseSample{t, ref, heading, error, command, plant.rudder()});
    }
    overshoot = std::fmax(overshoot, dir * (heading - ref));
    m.max_rudder_deg = std::fmax(m.max_rudder_deg, std::fabs(plant.rudder()));
    if (k < steps) m.iae += std::fabs(error) * config.dt;
    outside_at_end = std::fabs(error) > band;
    if (outside_at_end) last_outside = k;
    if (k < steps) plant.Step(command, d);
  }
  m.overshoot_deg = overshoot;
  m.settled = !outside_at_end;
  m.settling_time_s = m.settled ? static_cast<double>(last_outside + 1) * config.dt : kNaN;
  return out;
}

// ---------------------------------------------------------------------------------------------
TuningRule ParseTuningRule(const std::string& name) {
  if (name == "zn-pid") return TuningRule::kZieglerNicholsPID;
  if (name == "zn-pi") return TuningRule::kZieglerNicholsPI;
  if (name == "zn-p") return TuningRule::kZieglerNicholsP;
  if (name == "tyreus-luyben") return TuningRule::kTyreusLuybenPID;
  throw InputError("--rule = '" + name + "': unknown rule (known: zn-pid, zn-pi, zn-p, tyreus-luyben)");
}

void ValidateAutopilotConfig(const AutopilotConfig& c) {
  ValidateShip(c.ship);
  RequirePositive(c.relay_amplitude_deg, "--relay-amplitude-deg (relay amplitude M)", " deg");
  if (!(std::isfinite(c.hysteresis_deg) && c.hysteresis_deg >= 0.0)) {
    throw InputError("--hysteresis-deg = " + Text(c.hysteresis_deg) + " deg: must be finite and >= 0");
  }
  if (!std::isfinite(c.disturbance_deg)) {
    throw InputError("--disturbance-deg = " + Text(c.disturbance_deg) + " deg: must be finite");
  }
  if (!(std::isfinite(c.noise_deg) && c.noise_deg >= 0.0)) {
    throw InputError("--noise-deg = " + Text(c.noise_deg) + " deg: must be finite and >= 0");
  }
  if (!(std::isfinite(c.dt) && c.dt > 0.0 && c.dt < c.ship.Tr)) {
    throw InputError("--dt = " + Text(c.dt) + " s: must be finite, > 0 and < T_r = " + Text(c.ship.Tr) + " s");
  }
  if (c.dt < 1e-5) {  // a run of up to max_time / dt samples must end in reasonable time
    throw InputError("--dt = " + Text(c.dt) + " s: must be >= 1e-05 s (at most 100000 samples per second)");
  }
  if (!(c.record_every >= 1)) throw InputError("record_every = " + std::to_string(c.record_every) + ": must be >= 1");
  if (!(std::isfinite(c.course_change_deg) && c.course_change_deg != 0.0 && std::fabs(c.course_change_deg) <= 180.0)) {
    throw InputError("--course-change-deg = " + Text(c.course_change_deg) +
                     " deg: must be finite, non-zero and within [-180, 180]");
  }
  const RelayTunerOptions o = TunerOptionsFor(c);
  if (!(c.relay_amplitude_deg + std::fabs(o.initial_bias) <= o.rudder_limit)) {
    throw InputError("--relay-amplitude-deg = " + Text(c.relay_amplitude_deg) + " deg: the relay must stay within the " +
                     "rudder limit of " + Text(o.rudder_limit) + " deg");
  }
  const char* why = "";
  if (!o.IsValid(&why)) {
    std::ostringstream s;
    s << "relay tuner options (--relay-amplitude-deg = " << Text(c.relay_amplitude_deg) << ", --hysteresis-deg = "
      << Text(c.hysteresis_deg) << "): " << why;
    throw InputError(s.str());
  }
}

RelayTunerOptions TunerOptionsFor(const AutopilotConfig& c) {
  RelayTunerOptions o = c.tuner;
  o.relay_amplitude = c.relay_amplitude_deg;
  o.hysteresis = c.hysteresis_deg;
  o.bias_correction = c.bias_correction;
  o.steering_time_constant = c.ship.Tr;
  // Safety bounds in time follow the ship: a slow ship's half period may exceed the 60 s default.
  // The rough size of its cycle is known beforehand (eq. (4) with approximate T, T_r).
  const double tc = UltimateFromNomoto(c.ship.T, c.ship.K, c.ship.Tr).Tc;
  o.max_half_period = std::fmax(o.max_half_period, 1.5 * tc);
  o.max_time = std::fmax(o.max_time, 40.0 * tc);
  if (c.noise_deg > 0.0) {
    o.amplitude_filter_time = c.noisy.amplitude_filter_s;
    o.convergence_cycles = c.noisy.convergence_cycles;
    o.convergence_tolerance = c.noisy.convergence_tolerance;
    o.discard_cycles = c.noisy.discard_cycles;
    o.max_cycles = c.noisy.max_cycles;
    o.max_time = std::fmax(c.noisy.max_time, 60.0 * tc);
  }
  return o;
}

AutopilotReport RunAutopilotStudy(const AutopilotConfig& config) {
  ValidateAutopilotConfig(config);
  AutopilotReport r;
  r.config = config;
  const NomotoShip& ship = config.ship;
  r.analytic = UltimateFromNomoto(ship.T, ship.K, ship.Tr);
  r.exact = ComputeExactRelayCycle(ship, config.relay_amplitude_deg, config.hysteresis_deg);
  r.exact_df.Kc = DescribingFunctionGain(config.relay_amplitude_deg, r.exact.amplitude);
  r.exact_df.Tc = r.exact.period;

  RelayExperimentConfig rc;
  rc.tuner = TunerOptionsFor(config);
  rc.disturbance_deg = config.disturbance_deg;
  rc.noise_deg = config.noise_deg;
  rc.seed = config.seed;
  rc.dt = config.dt;
  rc.discretisation = config.discretisation;
  rc.record_every = config.record_every;
  r.relay = RunRelayExperiment(ship, rc);
  r.relay_ok = r.relay.result.status == RelayStatus::kConverged;
  r.model_ok = r.relay_ok && r.relay.result.model.valid;

  r.gains_analytic = GainsFromRule(config.rule, r.analytic.Kc, r.analytic.Tc);
  CourseChangeConfig cc;
  cc.step_deg = config.course_change_deg;
  cc.duration_s = std::fmax(300.0, 10.0 * r.analytic.Tc);
  cc.dt = config.dt;
  cc.discretisation = config.discretisation;
  cc.disturbance_deg = config.disturbance_deg;
  cc.noise_deg = config.noise_deg;
  cc.pid = config.pid;
  cc.record_every = config.record_every;
  // Each course change sees its own noise stream, all derived from the one seed.
  cc.seed = config.seed + 1;
  r.course_analytic = SimulateCourseChange(ship, r.gains_analytic, cc);
  if (r.relay_ok) {
    r.gains_relay = GainsFromRule(config.rule, r.relay.result.Kc, r.relay.result.Tc);
    cc.seed = config.seed + 2;
    r.course_relay = SimulateCourseChange(ship, r.gains_relay, cc);
  }
  if (r.model_ok) {
    r.gains_model = GainsFromRule(config.rule, r.relay.result.model.Kc, r.relay.result.model.Tc);
    cc.seed = config.seed + 3;
    r.course_model = SimulateCourseChange(ship, r.gains_model, cc);
  }
  return r;
}

}  // namespace thrustlut::sim
