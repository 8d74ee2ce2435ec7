// thrustlut runtime: step-wise relay (limit-cycle) tuner for a ship's heading autopilot.
//
// docs/autopilot.md#relay-method (paper 000 §4.2, §5). Each sample the tuner takes (t, heading error e) and
// returns the rudder command M0 + M or M0 - M: a relay with optional hysteresis eps (switch to -M when
// e < -eps, to +M when e > +eps). The limit cycle it provokes gives
//   - the describing-function estimate Kc = 4M / (pi X), Tc = period (paper 000 eq. (6));
//   - with the steering-gear constant T_r known, the exact relay oscillation of
//     K / (s (T s + 1) (T_r s + 1)) inverted for T and K, hence Kc and Tc of paper 000 eq. (4), (5)
//     with no describing-function error ("model-based estimate", EstimateNomotoFromRelayCycle()).
// Under a constant disturbance the Hang–Åström bias correction (paper 000 eq. (7)) moves M0 to the mean
// relay output of the last measured cycles, M0 <- M0 + M (T1 - T2) / (T1 + T2); it converges to minus
// the rudder-equivalent disturbance (integrating plant), after which the cycle is symmetric again.
// The correction is applied to a stationary (converged) lopsided cycle, averaged over the convergence
// window, never to the growing start-up cycles: there the mean output is not yet -d (the yaw rate and
// rudder still drift from cycle to cycle) and an early update over-corrects. Cycles are discarded after
// every bias change; the measurement then starts again.
//
// Cycle bookkeeping. A cycle runs from one switch to +M to the next. Switching instants are linearly
// interpolated inside the sample in which the error crossed the threshold (the command itself changes
// at that sample). Per cycle: period, T1 (time at +M), T2 (time at -M), amplitude X = (max e - min e)/2
// and the effective hysteresis (the levels the error really had at the switches: with sensor noise
// the relay switches early, on the first noisy sample past the threshold; see MeasureLevel()).
// The first `discard_cycles` cycles, and as many after every bias change, are not used. The cycle is
// stationary when `convergence_cycles` consecutive used cycles agree within `convergence_tolerance`
// (relative spread of period and amplitude); if it is also symmetric (bias correction off, or
// |M (T1 - T2)/(T1 + T2)| <= bias_tolerance M) the experiment has converged and the results are the
// means over those cycles.
//
// Safety: the experiment ends (and Update() then returns M0 only) when |e| exceeds `error_bound`
// (aborted), when a bias update would need |M0| + M > `rudder_limit` (aborted), when no switching
// happens for `max_half_period` (no_limit_cycle: e.g. a disturbance larger than M), or after
// `max_cycles` cycles or `max_time` seconds without convergence (not_converged). It never runs on.
//
// Standard library only, C++17, no heap, no exceptions, no I/O, no globals. Every function here
// never throws and does not allocate.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace thrustlut {

/// What a relay experiment concluded. The words of ToString() are the JSON `relay.status` values.
enum class RelayStatus : std::int8_t {
  kRunning = 0,       ///< still oscillating, not yet converged
  kConverged = 1,     ///< consecutive cycles agree: results are valid
  kNoLimitCycle = 2,  ///< no switching within max_half_period (e.g. disturbance larger than M)
  kAborted = 3,       ///< a safety bound was hit or the input was unusable; see RelayAbortReason
  kNotConverged = 4,  ///< max_cycles or max_time reached without agreeing cycles
};

/// Status as the word used in JSON and CSV outputs. Never throws, does not allocate.
constexpr const char* ToString(RelayStatus s) noexcept {
  switch (s) {
    case RelayStatus::kRunning: return "running";
    case RelayStatus::kConverged: return "converged";
    case RelayStatus::kNoLimitCycle: return "no_limit_cycle";
    case RelayStatus::kAborted: return "aborted";
    case RelayStatus::kNotConverged: return "not_converged";
  }
  return "unknown";
}

/// Why an experiment was aborted (kNone unless status is kAborted).
enum class RelayAbortReason : std::int8_t {
  kNone = 0,
  kErrorBound = 1,      ///< |heading error| exceeded error_bound
  kRudderLimit = 2,     ///< a bias update would have needed |M0| + M > rudder_limit
  kInvalidOptions = 3,  ///< the options failed IsValid(); the relay never started (output 0)
  kInvalidSample = 4,   ///< non-finite t or error, or t not increasing
};

/// Reason as a word for outputs. Never throws, does not allocate.
constexpr const char* ToString(RelayAbortReason r) noexcept {
  switch (r) {
    case RelayAbortReason::kNone: return "none";
    case RelayAbortReason::kErrorBound: return "error_bound";
    case RelayAbortReason::kRudderLimit: return "rudder_limit";
    case RelayAbortReason::kInvalidOptions: return "invalid_options";
    case RelayAbortReason::kInvalidSample: return "invalid_sample";
  }
  return "unknown";
}

/// Largest convergence window (consecutive cycles compared); sizes the tuner's state.
inline constexpr int kMaxConvergenceCycles = 16;

/// Options of a RelayTuner. Angles in the unit of the error and the rudder (degrees in thrustlut),
/// times in seconds (the unit of t passed to Update()).
struct RelayTunerOptions {
  double relay_amplitude = 10.0;  ///< M, rudder units: the safe rudder angle chosen in advance, > 0
  double hysteresis = 0.0;        ///< eps, error units, >= 0 (needed against sensor noise)
  bool bias_correction = false;   ///< Hang–Åström bias correction of M0 (paper 000 eq. (7))
  double initial_bias = 0.0;      ///< M0 at start, rudder units
  /// A stationary cycle with |M (T1 - T2)/(T1 + T2)| <= bias_tolerance * M (means over the window)
  /// counts as symmetric and updates no bias; dimensionless, in (0, 1).
  double bias_tolerance = 0.002;
  double rudder_limit = 35.0;       ///< |M0| + M must stay <= this, rudder units
  double error_bound = 45.0;        ///< |e| above this aborts, error units, > hysteresis
  double max_half_period = 60.0;    ///< s without a switching -> no_limit_cycle, > 0
  int discard_cycles = 2;           ///< cycles ignored at start and after every bias change, >= 0
  int convergence_cycles = 3;       ///< consecutive cycles that must agree, in [2, 16]
  double convergence_tolerance = 0.002;  ///< relative spread (max - min)/mean allowed, in (0, 1)
  int max_cycles = 40;              ///< completed cycles before not_converged
  double max_time = 1800.0;         ///< s after the first sample before not_converged, > 0
  /// Time constant of two cascaded first-order lags applied to the error for the measurements only
  /// (peaks, and the effective switching level read one filter delay after each switch), s; 0 = off.
  /// Against sensor noise; the relay itself always switches on the raw error.
  double amplitude_filter_time = 0.0;
  /// T_r of the steering gear, s. > 0 enables the model-based estimate at convergence; 0 = off.
  double steering_time_constant = 0.0;

  /// Checks every field; on failure *why names the field and its rule. Never throws.
  constexpr bool IsValid(const char** why = nullptr) const noexcept {
    auto fail = [why](const char* rule) {
      if (why != nullptr) *why = rule;
      return false;
    };
    auto finite = [](double v) { return v == v && v - v == 0.0; };  // constexpr isfinite
    auto abs = [](double v) { return v < 0.0 ? -v : v; };
    if (!(finite(relay_amplitude) && relay_amplitude > 0.0)) return fail("relay_amplitude must be finite and > 0");
    if (!(finite(hysteresis) && hysteresis >= 0.0)) return fail("hysteresis must be finite and >= 0");
    if (!finite(initial_bias)) return fail("initial_bias must be finite");
    if (!(finite(bias_tolerance) && bias_tolerance > 0.0 && bias_tolerance < 1.0)) {
      return fail("bias_tolerance must be in (0, 1)");
    }
    if (!(finite(rudder_limit) && rudder_limit > 0.0)) return fail("rudder_limit must be finite and > 0");
    if (!(relay_amplitude + abs(initial_bias) <= rudder_limit)) {
      return fail("relay_amplitude + |initial_bias| must be <= rudder_limit");
    }
    if (!(finite(error_bound) && error_bound > hysteresis)) return fail("error_bound must be finite and > hysteresis");
    if (!(finite(max_half_period) && max_half_period > 0.0)) return fail("max_half_period must be finite and > 0");
    if (!(discard_cycles >= 0 && discard_cycles <= 1000)) return fail("discard_cycles must be in [0, 1000]");
    if (!(convergence_cycles >= 2 && convergence_cycles <= kMaxConvergenceCycles)) {
      return fail("convergence_cycles must be in [2, 16]");
    }
    if (!(finite(convergence_tolerance) && convergence_tolerance > 0.0 && convergence_tolerance < 1.0)) {
      return fail("convergence_tolerance must be in (0, 1)");
    }
    if (!(max_cycles >= discard_cycles + convergence_cycles && max_cycles <= 100000)) {
      return fail("max_cycles must be in [discard_cycles + convergence_cycles, 100000]");
    }
    if (!(finite(max_time) && max_time > 0.0)) return fail("max_time must be finite and > 0");
    if (!(finite(amplitude_filter_time) && amplitude_filter_time >= 0.0)) {
      return fail("amplitude_filter_time must be finite and >= 0");
    }
    if (!(finite(steering_time_constant) && steering_time_constant >= 0.0)) {
      return fail("steering_time_constant must be finite and >= 0");
    }
    return true;
  }
};

/// Ultimate gain and period of the proportional loop.
struct UltimatePoint {
  double Kc = 0.0;  ///< ultimate (critical) gain, rudder per heading (deg/deg)
  double Tc = 0.0;  ///< ultimate period, s
};

/// Kc, Tc of K/(s (T s + 1)(T_r s + 1)) under proportional control: paper 000 eq. (4), (5).
/// T, K, Tr must be > 0. Never throws, does not allocate.
inline UltimatePoint UltimateFromNomoto(double T, double K, double Tr) noexcept {
  UltimatePoint u;
  u.Kc = (T + Tr) / (T * K * Tr);                                // paper 000 eq. (5)
  u.Tc = 2.0 * 3.14159265358979323846 * std::sqrt(T * Tr);       // paper 000 eq. (4)
  return u;
}

/// Describing-function gain of an ideal relay of amplitude M at input amplitude X: paper 000 eq. (6).
constexpr double DescribingFunctionGain(double M, double X) noexcept {
  return 4.0 * M / (3.14159265358979323846 * X);  // paper 000 eq. (6): N(X) = 4M / (pi X)
}

/// Nomoto model identified from a symmetric relay cycle with T_r known, and the Kc, Tc it implies.
struct NomotoEstimate {
  bool valid = false;  ///< false if the cycle is inconsistent with the model (no root, X <= eps, ...)
  double T = 0.0;      ///< ship time constant, s
  double K = 0.0;      ///< Nomoto gain, 1/s
  double Kc = 0.0;     ///< (T + T_r)/(T K T_r), paper 000 eq. (5)
  double Tc = 0.0;     ///< 2 pi sqrt(T T_r), s, paper 000 eq. (4)
  int evaluations = 0; ///< evaluations of the half-period relation (bounded)
};

namespace relay_detail {

/// expm1(z)/z, continuous at z = 0.
inline double Phi1(double z) noexcept { return z == 0.0 ? 1.0 : std::expm1(z) / z; }

/// D(t) = (1/T) \int_0^t e^{-(t-s)/T} e^{-s/Tr} ds: yaw rate (K = 1) driven by a unit initial rudder
/// offset that decays with Tr. Written so that T ~= Tr loses nothing: for |t a| < 1/2, with
/// a = 1/T - 1/Tr, D = e^{-t/T} (t/T) expm1(t a)/(t a); otherwise the plain difference of exponentials.
inline double DecayResponse(double t, double T, double Tr) noexcept {
  const double a = (Tr - T) / (T * Tr);
  const double z = t * a;
  if (std::fabs(z) < 0.5) return std::exp(-t / T) * (t / T) * Phi1(z);
  return (std::exp(-t / Tr) - std::exp(-t / T)) / (a * T);
}

/// E(t) = \int_0^t D: from T D' + D = e^{-t/Tr}, E = Tr (1 - e^{-t/Tr}) - T D(t).
inline double DecayResponseIntegral(double t, double T, double Tr) noexcept {
  return -Tr * std::expm1(-t / Tr) - T * DecayResponse(t, T, Tr);
}

/// The symmetric relay cycle of 1/(s (T s + 1)(Tr s + 1)) (K = 1, relay +-1), given its half period
/// h: state just after the switch to +1 and the heading relative to the heading at that switch.
/// Closed-form piecewise solution with input +1 on [0, h]:
///   delta(t) = 1 + (delta0 - 1) e^{-t/Tr}
///   r(t)     = 1 + (r0 - 1) e^{-t/T} + (delta0 - 1) D(t)
///   p(t)     = t + (r0 - 1) T (1 - e^{-t/T}) + (delta0 - 1) E(t)        (heading minus heading(0))
/// and symmetry (delta, r)(h) = -(delta0, r0) gives delta0 = -tanh(h/(2 Tr)),
/// r0 = -tanh(h/(2T)) - (delta0 - 1) D(h) / (1 + e^{-h/T}).
struct SymmetricCycle {
  double T = 0.0;
  double Tr = 0.0;
  double h = 0.0;
  double delta0 = 0.0;
  double r0 = 0.0;

  SymmetricCycle(double T_in, double Tr_in, double h_in) noexcept : T(T_in), Tr(Tr_in), h(h_in) {
    delta0 = -std::tanh(h / (2.0 * Tr));
    r0 = -std::tanh(h / (2.0 * T)) - (delta0 - 1.0) * DecayResponse(h, T, Tr) / (1.0 + std::exp(-h / T));
  }
  double YawRate(double t) const noexcept {
    return 1.0 + (r0 - 1.0) * std::exp(-t / T) + (delta0 - 1.0) * DecayResponse(t, T, Tr);
  }
  double Heading(double t) const noexcept {
    return t - (r0 - 1.0) * T * std::expm1(-t / T) + (delta0 - 1.0) * DecayResponseIntegral(t, T, Tr);
  }
};

/// Root of f in the bracket [a, b] (f(a), f(b) of opposite signs, or one zero) by the Illinois variant
/// of false position with bisection as fallback; at most max_iter evaluations of f. Returns false if
/// the bracket is invalid or the width did not shrink below xtol.
template <class F>
bool BracketedRoot(F& f, double a, double b, double fa, double fb, double xtol, int max_iter, double* root,
                   int* evaluations) noexcept {
  if (fa == 0.0) {
    *root = a;
    return true;
  }
  if (fb == 0.0) {
    *root = b;
    return true;
  }
  if (!((fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0))) return false;
  int side = 0;
  for (int it = 0; it < max_iter; ++it) {
    double x = (a * fb - b * fa) / (fb - fa);
    const double lo = a < b ? a : b;
    const double hi = a < b ? b : a;
    if (!(x > lo && x < hi)) x = 0.5 * (a + b);
    const double fx = f(x);
    ++*evaluations;
    if (!(fx == fx)) return false;  // NaN: give up
    if (fx == 0.0) {
      *root = x;
      return true;
    }
    if ((fx > 0.0) == (fb > 0.0)) {
      b = x;
      fb = fx;
      if (side == 1) fa *= 0.5;  // the retained end a kept twice in a row: Illinois step
      side = 1;
    } else {
      a = x;
      fa = fx;
      if (side == -1) fb *= 0.5;
      side = -1;
    }
    if (std::fabs(b - a) <= xtol) {
      *root = std::fabs(fa) < std::fabs(fb) ? a : b;
      return true;
    }
  }
  return false;
}

}  // namespace relay_detail

/// Model-based estimate (beyond the paper, docs/autopilot.md#model-based-estimate): from a symmetric
/// relay cycle of half period `half_period` (s) and heading-error amplitude `amplitude` X (half
/// peak-to-peak) produced by a relay of amplitude M with hysteresis eps, on K/(s (T s + 1)(Tr s + 1))
/// with Tr known.
/// The exact cycle (relay_detail::SymmetricCycle, scaled by K M) switches at heading -eps and +eps, so
///   K M p(h; T) = 2 eps          (half-period relation)
///   K M q(h; T) = X - eps        (amplitude relation, q = -min_t p(t))
/// Eliminating K M: F(T) = p(h; T)(X - eps) - 2 eps q(h; T) = 0 (for eps = 0 simply p(h; T) = 0 and the
/// half period depends on T alone). F is solved for T by a bracketed 1-D root search starting from the
/// describing-function guess T = (h/pi)^2 / Tr (bounded expansions and iterations), then
/// K = (X - eps)/(M q), Kc and Tc by paper 000 eq. (4), (5). Never throws, does not allocate.
inline NomotoEstimate EstimateNomotoFromRelayCycle(double half_period, double amplitude, double relay_amplitude,
                                                   double hysteresis, double steering_time_constant) noexcept {
  using relay_detail::SymmetricCycle;
  NomotoEstimate est;
  const double h = half_period;
  const double X = amplitude;
  const double M = relay_amplitude;
  const double eps = hysteresis;
  const double Tr = steering_time_constant;
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(h) && finite(X) && finite(M) && finite(eps) && finite(Tr))) return est;
  if (!(h > 0.0 && M > 0.0 && eps >= 0.0 && Tr > 0.0 && X > eps)) return est;

  constexpr int kInnerIterations = 100;
  constexpr int kOuterIterations = 100;
  constexpr int kExpansions = 60;
  // -min p(t) over the half period, at the single zero of the yaw rate (r(0) = r0 < 0 < r(h) = -r0).
  auto depth = [&](const SymmetricCycle& c, bool* ok) {
    if (!(c.r0 < 0.0)) {
      *ok = false;
      return 0.0;
    }
    auto rate = [&c](double t) { return c.YawRate(t); };
    double t_min = 0.0;
    int n = 0;
    if (!relay_detail::BracketedRoot(rate, 0.0, c.h, c.r0, c.YawRate(c.h), 1e-13 * c.h, kInnerIterations, &t_min, &n)) {
      *ok = false;
    }
    est.evaluations += n;
    return -c.Heading(t_min);
  };
  bool ok = true;
  auto residual = [&](double T) {
    const SymmetricCycle c(T, Tr, h);
    ++est.evaluations;
    const double p = c.Heading(h);
    if (eps == 0.0) return p;
    return p * (X - eps) - 2.0 * eps * depth(c, &ok);
  };

  // Bracket: DF guess, then factors of 2 in the direction the residual's sign asks for (the natural
  // half period grows with T, so p(h; T) falls with T).
  const double kPi = 3.14159265358979323846;
  double T0 = (h / kPi) * (h / kPi) / Tr;
  double f0 = residual(T0);
  if (!ok || !(f0 == f0)) return est;
  double T1 = T0;
  double f1 = f0;
  const double factor = f0 > 0.0 ? 2.0 : 0.5;
  int k = 0;
  for (; k < kExpansions && (f1 > 0.0) == (f0 > 0.0) && f1 != 0.0; ++k) {
    T0 = T1;
    f0 = f1;
    T1 = T1 * factor;
    f1 = residual(T1);
    if (!ok || !(f1 == f1)) return est;
  }
  if (k == kExpansions) return est;
  double T = 0.0;
  if (!relay_detail::BracketedRoot(residual, T0, T1, f0, f1, 1e-13 * (T0 > T1 ? T0 : T1), kOuterIterations, &T,
                                   &est.evaluations) ||
      !ok) {
    return est;
  }
  const SymmetricCycle c(T, Tr, h);
  const double q = depth(c, &ok);
  if (!ok || !(q > 0.0)) return est;
  est.T = T;
  est.K = (X - eps) / (M * q);
  const UltimatePoint u = UltimateFromNomoto(est.T, est.K, Tr);
  est.Kc = u.Kc;
  est.Tc = u.Tc;
  est.valid = finite(est.T) && finite(est.K) && est.T > 0.0 && est.K > 0.0;
  return est;
}

/// PID gains in the ideal (ISA) form u = Kp (e + (1/Ti) \int e + Td de/dt). Ti = 0 means no integral
/// action, Td = 0 no derivative action.
struct PidGains {
  double Kp = 0.0;  ///< rudder per heading error (deg/deg)
  double Ti = 0.0;  ///< integral time, s (0: none)
  double Td = 0.0;  ///< derivative time, s (0: none)
};

/// Tuning rules from the ultimate point.
enum class TuningRule : std::int8_t {
  kZieglerNicholsP = 0,    ///< Kp = 0.5 Kc (paper 000 Table 3)
  kZieglerNicholsPI = 1,   ///< Kp = 0.45 Kc, Ti = 0.83 Tc (paper 000 Table 3)
  kZieglerNicholsPID = 2,  ///< Kp = 0.6 Kc, Ti = 0.5 Tc, Td = 0.125 Tc (paper 000 Table 3)
  kTyreusLuybenPI = 3,     ///< Kp = Kc/3.2, Ti = 2.2 Tc (Tyreus & Luyben 1992), more conservative
  kTyreusLuybenPID = 4,    ///< Kp = Kc/2.2, Ti = 2.2 Tc, Td = Tc/6.3 (Tyreus & Luyben 1992)
};

/// Rule as the word used on the command line. Never throws, does not allocate.
constexpr const char* ToString(TuningRule r) noexcept {
  switch (r) {
    case TuningRule::kZieglerNicholsP: return "zn-p";
    case TuningRule::kZieglerNicholsPI: return "zn-pi";
    case TuningRule::kZieglerNicholsPID: return "zn-pid";
    case TuningRule::kTyreusLuybenPI: return "tyreus-luyben-pi";
    case TuningRule::kTyreusLuybenPID: return "tyreus-luyben";
  }
  return "unknown";
}

/// Gains of a rule from Kc and Tc. Never throws, does not allocate.
constexpr PidGains GainsFromRule(TuningRule rule, double Kc, double Tc) noexcept {
  PidGains g;
  switch (rule) {
    case TuningRule::kZieglerNicholsP:  // paper 000 Table 3, P
      g.Kp = 0.5 * Kc;
      break;
    case TuningRule::kZieglerNicholsPI:  // paper 000 Table 3, PI
      g.Kp = 0.45 * Kc;
      g.Ti = 0.83 * Tc;
      break;
    case TuningRule::kZieglerNicholsPID:  // paper 000 Table 3, PID
      g.Kp = 0.6 * Kc;
      g.Ti = 0.5 * Tc;
      g.Td = 0.125 * Tc;
      break;
    case TuningRule::kTyreusLuybenPI:
      g.Kp = Kc / 3.2;
      g.Ti = 2.2 * Tc;
      break;
    case TuningRule::kTyreusLuybenPID:
      g.Kp = Kc / 2.2;
      g.Ti = 2.2 * Tc;
      g.Td = Tc / 6.3;
      break;
  }
  return g;
}

/// Measurements of one completed relay cycle.
struct RelayCycle {
  double start = 0.0;      ///< s, interpolated instant of the switch to +M that began it
  double period = 0.0;     ///< s
  double t1 = 0.0;         ///< s at +M
  double t2 = 0.0;         ///< s at -M
  double amplitude = 0.0;  ///< X = (max e - min e)/2, error units
  double hysteresis = 0.0; ///< effective eps: half the gap between the levels it switched at, error units
};

/// What the experiment produced. Fields that need a converged experiment are NaN until then.
struct RelayTunerResult {
  RelayStatus status = RelayStatus::kRunning;
  RelayAbortReason reason = RelayAbortReason::kNone;
  double amplitude = std::numeric_limits<double>::quiet_NaN();  ///< X, error units (mean of the window)
  double period = std::numeric_limits<double>::quiet_NaN();     ///< s
  double t1 = std::numeric_limits<double>::quiet_NaN();         ///< s at +M (mean of the window)
  double t2 = std::numeric_limits<double>::quiet_NaN();         ///< s at -M
  /// Effective hysteresis (mean of the window): eps without the amplitude filter, else measured.
  double hysteresis = std::numeric_limits<double>::quiet_NaN();
  double bias = 0.0;              ///< M0 at the end, rudder units
  int cycles = 0;                 ///< completed cycles, discarded ones included
  int averaged_cycles = 0;        ///< cycles averaged into the results
  int bias_updates = 0;           ///< number of bias corrections applied
  double correction_start = std::numeric_limits<double>::quiet_NaN();  ///< s, first bias update
  double end_time = std::numeric_limits<double>::quiet_NaN();          ///< s, when the experiment ended
  double Kc = std::numeric_limits<double>::quiet_NaN();  ///< 4M/(pi X), paper 000 eq. (6)
  double Tc = std::numeric_limits<double>::quiet_NaN();  ///< = period, s
  NomotoEstimate model;  ///< model-based estimate (valid only if converged and T_r > 0)
};

/// The step-wise relay tuner. Trivially copyable, fixed size; every member function never throws
/// and does not allocate. One tuner serves one experiment; make a new one to repeat it.
class RelayTuner {
 public:
  /// A tuner with default options.
  RelayTuner() noexcept : RelayTuner(RelayTunerOptions{}) {}

  /// A tuner with `options`. Invalid options (see RelayTunerOptions::IsValid) leave the tuner
  /// aborted with reason kInvalidOptions: Update() then commands 0 and never runs a relay.
  explicit RelayTuner(const RelayTunerOptions& options) noexcept : options_(options) {
    result_.bias = options.initial_bias;
    if (!options_.IsValid()) {
      result_.bias = 0.0;
      Finish(RelayStatus::kAborted, RelayAbortReason::kInvalidOptions, 0.0);
    }
  }

  /// One sample: time t (s, strictly increasing) and heading error e = reference - measured heading.
  /// Returns the rudder command M0 +- M while running, M0 once the experiment has ended.
  double Update(double t, double error) noexcept {
    if (result_.status != RelayStatus::kRunning) return result_.bias;
    if (!std::isfinite(t) || !std::isfinite(error) || (started_ && !(t > prev_t_))) {
      return Finish(RelayStatus::kAborted, RelayAbortReason::kInvalidSample, started_ ? prev_t_ : t);
    }
    if (!started_) {
      started_ = true;
      start_time_ = t;
      last_switch_ = t;
      high_ = error >= 0.0;
      filter1_ = filter2_ = error;
      cycle_max_ = cycle_min_ = error;
      prev_t_ = t;
      prev_e_ = error;
      prev_f_ = error;
      if (std::fabs(error) > options_.error_bound) return Finish(RelayStatus::kAborted, RelayAbortReason::kErrorBound, t);
      return Output();
    }
    if (std::fabs(error) > options_.error_bound) return Finish(RelayStatus::kAborted, RelayAbortReason::kErrorBound, t);

    // Amplitude channel: the raw error, or two cascaded lags discretised exactly for this sample.
    const double dt = t - prev_t_;
    const bool filtered = options_.amplitude_filter_time > 0.0;
    double e_amp = error;
    if (filtered) {
      const double alpha = -std::expm1(-dt / options_.amplitude_filter_time);
      filter1_ += alpha * (error - filter1_);
      filter2_ += alpha * (filter1_ - filter2_);
      e_amp = filter2_;
    }
    if (e_amp > cycle_max_) cycle_max_ = e_amp;
    if (e_amp < cycle_min_) cycle_min_ = e_amp;
    // Effective switching level: the smoothed error one filter delay after the switch.
    if (pending_ != kNoLevel && t >= pending_time_) {
      double f = (pending_time_ - prev_t_) / dt;
      f = f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
      Level(pending_) = prev_f_ + f * (e_amp - prev_f_);
      pending_ = kNoLevel;
    }

    const double eps = options_.hysteresis;
    if (high_ && error < -eps) {
      high_ = false;
      down_time_ = Crossing(t, error, -eps);
      have_down_ = have_start_;
      last_switch_ = down_time_;
      MeasureLevel(kDownLevel, -eps, down_time_, dt);
    } else if (!high_ && error > eps) {
      high_ = true;
      const double s = Crossing(t, error, eps);
      last_switch_ = s;
      if (pending_ == kDownLevel) {  // the filter delay exceeded the half period: use the nominal level
        level_down_ = -eps;
        pending_ = kNoLevel;
      }
      if (have_start_ && have_down_) {
        RelayCycle c;
        c.start = cycle_start_;
        c.period = s - cycle_start_;
        c.t1 = down_time_ - cycle_start_;
        c.t2 = s - down_time_;
        c.amplitude = 0.5 * (cycle_max_ - cycle_min_);
        c.hysteresis = 0.5 * (level_start_ - level_down_);
        OnCycle(c, t);
      }
      have_start_ = true;
      have_down_ = false;
      cycle_start_ = s;
      cycle_max_ = cycle_min_ = e_amp;
      MeasureLevel(kStartLevel, eps, s, dt);
    }
    prev_t_ = t;
    prev_e_ = error;
    prev_f_ = e_amp;
    if (result_.status != RelayStatus::kRunning) return result_.bias;
    if (t - last_switch_ > options_.max_half_period) {
      return Finish(RelayStatus::kNoLimitCycle, RelayAbortReason::kNone, t);
    }
    if (t - start_time_ > options_.max_time) return Finish(RelayStatus::kNotConverged, RelayAbortReason::kNone, t);
    return Output();
  }

  constexpr RelayStatus status() const noexcept { return result_.status; }
  constexpr bool finished() const noexcept { return result_.status != RelayStatus::kRunning; }
  /// The results so far (complete once finished()).
  constexpr const RelayTunerResult& result() const noexcept { return result_; }
  constexpr const RelayTunerOptions& options() const noexcept { return options_; }
  /// Present bias M0, rudder units.
  constexpr double bias() const noexcept { return result_.bias; }
  /// True while the relay is at +M.
  constexpr bool relay_high() const noexcept { return high_; }
  /// Completed cycles so far.
  constexpr int cycles() const noexcept { return result_.cycles; }
  /// The last completed cycle (all zero before the first).
  constexpr const RelayCycle& last_cycle() const noexcept { return last_cycle_; }

 private:
  double Output() const noexcept {
    return result_.bias + (high_ ? options_.relay_amplitude : -options_.relay_amplitude);
  }

  // Instant inside (prev_t_, t] at which the error crossed `level`, by linear interpolation.
  double Crossing(double t, double e, double level) const noexcept {
    const double de = e - prev_e_;
    double f = de != 0.0 ? (level - prev_e_) / de : 1.0;
    f = f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
    return prev_t_ + f * (t - prev_t_);
  }

  enum LevelSlot : std::int8_t { kNoLevel = 0, kStartLevel = 1, kDownLevel = 2 };
  double& Level(LevelSlot slot) noexcept { return slot == kStartLevel ? level_start_ : level_down_; }

  // The error the relay switched on, as the true heading saw it. Without the amplitude filter it is
  // the threshold itself (the crossing is interpolated). With it, the switch was triggered by the
  // first noisy sample past the threshold, usually before the true error got there, so the effective
  // hysteresis is smaller than eps: it is read from the smoothed error one filter delay later. The
  // delay of one exactly discretised lag over samples dt apart is dt / expm1(dt / tau); two in cascade.
  void MeasureLevel(LevelSlot slot, double nominal, double at, double dt) noexcept {
    if (options_.amplitude_filter_time <= 0.0) {
      Level(slot) = nominal;
      return;
    }
    if (pending_ != kNoLevel) Level(pending_) = pending_ == kStartLevel ? options_.hysteresis : -options_.hysteresis;
    Level(slot) = nominal;
    pending_ = slot;
    pending_time_ = at + 2.0 * dt / std::expm1(dt / options_.amplitude_filter_time);
  }

  double Finish(RelayStatus s, RelayAbortReason r, double t) noexcept {
    result_.status = s;
    result_.reason = r;
    result_.end_time = t;
    return result_.bias;
  }

  void OnCycle(const RelayCycle& c, double t) noexcept {
    last_cycle_ = c;
    ++result_.cycles;
    if (discard_left_ > 0) {
      --discard_left_;
    } else {
      window_[window_next_] = c;
      window_next_ = (window_next_ + 1) % options_.convergence_cycles;
      if (window_count_ < options_.convergence_cycles) ++window_count_;
      if (window_count_ == options_.convergence_cycles && WindowAgrees()) {
        // A stationary cycle. Its mean relay output is M0 + M (T1 - T2)/(T1 + T2) (paper 000 eq. (7)
        // over the window); with the correction on, a lopsided one moves M0 there (Hang–Åström,
        // accumulated) and the measurement starts again; a symmetric one is the result.
        double t1 = 0.0, t2 = 0.0;
        for (int i = 0; i < options_.convergence_cycles; ++i) {
          t1 += window_[i].t1;
          t2 += window_[i].t2;
        }
        const double M = options_.relay_amplitude;
        const double asym = M * (t1 - t2) / (t1 + t2);  // paper 000 eq. (7)
        if (!options_.bias_correction || std::fabs(asym) <= options_.bias_tolerance * M) {
          Converge(t);
          return;
        }
        const double next = result_.bias + asym;
        if (std::fabs(next) + M > options_.rudder_limit) {
          Finish(RelayStatus::kAborted, RelayAbortReason::kRudderLimit, t);
          return;
        }
        result_.bias = next;
        if (result_.bias_updates == 0) result_.correction_start = c.start + c.period;
        ++result_.bias_updates;
        discard_left_ = options_.discard_cycles;
        window_count_ = 0;
        window_next_ = 0;
      }
    }
    if (result_.cycles >= options_.max_cycles) Finish(RelayStatus::kNotConverged, RelayAbortReason::kNone, t);
  }

  bool WindowAgrees() const noexcept {
    const int n = options_.convergence_cycles;
    double pmin = window_[0].period, pmax = pmin, psum = 0.0;
    double amin = window_[0].amplitude, amax = amin, asum = 0.0;
    for (int i = 0; i < n; ++i) {
      const RelayCycle& c = window_[i];
      pmin = std::fmin(pmin, c.period);
      pmax = std::fmax(pmax, c.period);
      amin = std::fmin(amin, c.amplitude);
      amax = std::fmax(amax, c.amplitude);
      psum += c.period;
      asum += c.amplitude;
    }
    const double tol = options_.convergence_tolerance;
    return asum > 0.0 && (pmax - pmin) <= tol * psum / n && (amax - amin) <= tol * asum / n;
  }

  void Converge(double t) noexcept {
    const int n = options_.convergence_cycles;
    double p = 0.0, a = 0.0, t1 = 0.0, t2 = 0.0, eps = 0.0;
    for (int i = 0; i < n; ++i) {
      p += window_[i].period;
      a += window_[i].amplitude;
      t1 += window_[i].t1;
      t2 += window_[i].t2;
      eps += window_[i].hysteresis;
    }
    result_.hysteresis = eps / n > 0.0 ? eps / n : 0.0;
    result_.period = p / n;
    result_.amplitude = a / n;
    result_.t1 = t1 / n;
    result_.t2 = t2 / n;
    result_.averaged_cycles = n;
    result_.Kc = DescribingFunctionGain(options_.relay_amplitude, result_.amplitude);
    result_.Tc = result_.period;
    if (options_.steering_time_constant > 0.0) {
      result_.model = EstimateNomotoFromRelayCycle(0.5 * result_.period, result_.amplitude, options_.relay_amplitude,
                                                   result_.hysteresis, options_.steering_time_constant);
    }
    Finish(RelayStatus::kConverged, RelayAbortReason::kNone, t);
  }

  RelayTunerOptions options_{};
  RelayTunerResult result_{};
  RelayCycle last_cycle_{};
  RelayCycle window_[kMaxConvergenceCycles] = {};
  int window_next_ = 0;
  int window_count_ = 0;
  int discard_left_ = options_.discard_cycles;
  bool started_ = false;
  bool high_ = true;
  bool have_start_ = false;
  bool have_down_ = false;
  double start_time_ = 0.0;
  double prev_t_ = 0.0;
  double prev_e_ = 0.0;
  double last_switch_ = 0.0;
  double cycle_start_ = 0.0;
  double down_time_ = 0.0;
  double cycle_max_ = 0.0;
  double cycle_min_ = 0.0;
  double filter1_ = 0.0;
  double filter2_ = 0.0;
  double prev_f_ = 0.0;
  double level_start_ = 0.0;
  double level_down_ = 0.0;
  double pending_time_ = 0.0;
  LevelSlot pending_ = kNoLevel;
};

}  // namespace thrustlut
