// thrustlut sim: the relay-tuned ship autopilot of paper 000 (docs/autopilot.md, issue 5).
//
// Plant: Nomoto first-order ship T r' + r = K (delta + d), psi' = r, with a first-order steering gear
// T_r delta' + delta = delta_cmd and a constant rudder-equivalent disturbance d (degrees of rudder).
// Angles in degrees, times in seconds. Discretised by default as the paper does, eq. (2): each lag by
// Y = T/(T+dt) Y' + K dt/(T+dt) X (backward Euler with the input held over the step) and the heading
// integrator by psi = psi' + dt r, the same scheme's limit for 1/s.
//
// The study (RunAutopilotStudy) compares, for one ship:
//   - the analytic ultimate point Kc, Tc (paper 000 eq. (4), (5));
//   - an exact computation of the ideal-relay limit cycle (ComputeExactRelayCycle: piecewise-exact
//     solution through the matrix exponential, independent of the runtime tuner's closed form);
//   - the relay experiment run through thrustlut::RelayTuner (describing-function and model-based
//     estimates, bias correction, hysteresis, seeded sensor noise);
//   - PID gains by a tuning rule from each Kc, Tc, and the course change each gives.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "thrustlut/relay_tuner.hpp"

namespace thrustlut::sim {

/// A ship: Nomoto first-order model and steering gear (docs/autopilot.md#ship-model).
struct NomotoShip {
  std::string name = "wakashio-maru";
  double T = 7.38;   ///< ship time constant, s
  double K = 0.13;   ///< Nomoto gain, 1/s
  double Tr = 3.36;  ///< steering-gear time constant, s
};

/// Training ship Wakashio-maru, paper 000 Table 2.
NomotoShip WakashioMaru();
/// The ship of a `--ship` name ("wakashio-maru"). Throws InputError naming the value and the choices.
NomotoShip ShipByName(const std::string& name);
/// Throws InputError unless T, K, Tr are finite and > 0 (names the field, value and rule).
void ValidateShip(const NomotoShip& ship);

/// How the plant is advanced over one sample.
enum class Discretisation : std::int8_t {
  kPaperEq2 = 0,  ///< paper 000 eq. (2) for each lag, psi = psi' + dt r (default)
  kExactZoh = 1,  ///< exact discretisation with the inputs held over the sample (matrix exponential)
};

/// Ship + steering gear, advanced one sample at a time.
class NomotoPlant {
 public:
  /// dt > 0 (s). Throws InputError for a bad ship or dt.
  NomotoPlant(const NomotoShip& ship, double dt, Discretisation discretisation = Discretisation::kPaperEq2);
  /// Sets the state: heading (deg), yaw rate (deg/s), rudder angle (deg).
  void Reset(double heading, double yaw_rate, double rudder);
  /// Advances by dt with the rudder command (deg) and the rudder-equivalent disturbance (deg) held.
  void Step(double rudder_command, double disturbance);
  double heading() const { return x_[0]; }
  double yaw_rate() const { return x_[1]; }
  double rudder() const { return x_[2]; }
  double dt() const { return dt_; }

 private:
  NomotoShip ship_;
  double dt_;
  Discretisation discretisation_;
  double x_[3] = {0.0, 0.0, 0.0};
  double phi_[3][3] = {};   // exact ZOH: x <- phi x + gu u + gd d
  double gu_[3] = {};
  double gd_[3] = {};
};

/// Seeded standard normal numbers, the same on every platform: SplitMix64 (Steele, Lea, Flood 2014)
/// feeding the Box–Muller transform (both values of each pair are used). Only libm's log, sqrt, cos,
/// sin may differ in the last bit between C libraries.
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : state_(seed) {}
  /// Next N(0, 1) sample.
  double Next();
  /// Next raw 64-bit SplitMix64 output.
  std::uint64_t NextU64();

 private:
  std::uint64_t state_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

/// The symmetric limit cycle of an ideal relay +-M with hysteresis eps on the undisturbed plant
/// (K / (s (T s + 1)(T_r s + 1))), computed exactly: over a half period h with input +M the state
/// is x(t) = e^{A t} x0 + (\int_0^t e^{A s} ds) B M (one 4 x 4 matrix exponential of the plant
/// augmented with the held input); symmetry x(h) = -x0 with heading(0) = -eps fixes the yaw rate and
/// rudder at the switch by a 2 x 2 solve, and h is the first root of heading(h) = +eps, bracketed on
/// a grid and refined by bisection. The amplitude is -heading at the zero of the yaw rate inside the
/// half period (also bracketed and bisected). Independent of the tuner's closed-form code path.
struct ExactRelayCycle {
  double half_period = 0.0;  ///< s
  double period = 0.0;       ///< s
  double amplitude = 0.0;    ///< X, deg: max |heading| on the cycle
  double yaw_rate0 = 0.0;    ///< deg/s just after the switch to +M (heading = -eps there)
  double rudder0 = 0.0;      ///< deg just after the switch to +M
  double peak_time = 0.0;    ///< s after the switch at which |heading| = X
};

/// Throws InputError (bad ship, M <= 0, eps < 0) or std::runtime_error (no cycle found).
ExactRelayCycle ComputeExactRelayCycle(const NomotoShip& ship, double relay_amplitude_deg, double hysteresis_deg);

/// Heading, yaw rate and rudder on the exact cycle at time t in [0, period) after the switch to +M.
struct CycleState {
  double heading = 0.0;
  double yaw_rate = 0.0;
  double rudder = 0.0;
};
CycleState ExactCycleState(const NomotoShip& ship, double relay_amplitude_deg, const ExactRelayCycle& cycle,
                           double hysteresis_deg, double t);

/// One sample of the relay experiment.
struct RelaySample {
  double t = 0.0;        ///< s
  double heading = 0.0;  ///< deg, true heading
  double error = 0.0;    ///< deg, reference minus measured (noisy) heading: what the tuner sees
  double command = 0.0;  ///< deg, rudder command from the tuner
  double rudder = 0.0;   ///< deg, rudder angle
  double bias = 0.0;     ///< deg, the tuner's M0 when the command was computed
};

/// The relay experiment.
struct RelayExperimentConfig {
  RelayTunerOptions tuner;       ///< the tuner as the ship's controller would run it
  double disturbance_deg = 0.0;  ///< constant rudder-equivalent disturbance d
  double noise_deg = 0.0;        ///< standard deviation of white heading-sensor noise, per sample
  std::uint64_t seed = 1;        ///< noise seed
  double dt = 0.01;              ///< s, sample time of both the plant and the tuner
  Discretisation discretisation = Discretisation::kPaperEq2;
  bool record = true;            ///< keep samples in RelayExperiment::samples
  int record_every = 1;          ///< keep every n-th sample (and the last), n >= 1
};

struct RelayExperiment {
  RelayTunerResult result;
  std::vector<RelaySample> samples;
  double duration = 0.0;  ///< s simulated
};

/// Runs the experiment from steady course keeping (heading 0, yaw rate 0, rudder -d, reference 0)
/// until the tuner ends. Throws InputError for invalid options.
RelayExperiment RunRelayExperiment(const NomotoShip& ship, const RelayExperimentConfig& config);

/// The PID autopilot of the course changes. Ideal form with the derivative on the measured heading
/// (no kick at a course step), filtered with Td/N, the output clamped to +-rudder_limit and the
/// integrator protected by back-calculation with tracking time Tt = sqrt(Ti Td) (Ti without D):
///   u = Kp (e + (1/Ti) \int e dt) - Kp Td s/(1 + s Td/N) y,   clamped.
struct PidOptions {
  double rudder_limit_deg = 35.0;  ///< command limit, deg (a usual hard-over angle)
  double derivative_filter_n = 10.0;  ///< N of the derivative filter Td/N, dimensionless
};

class PidAutopilot {
 public:
  /// dt in s; `measurement` the first heading (deg), `integral` the initial integral term (deg).
  PidAutopilot(const PidGains& gains, const PidOptions& options, double dt, double measurement, double integral);
  /// Command (deg) for reference and measured heading (deg).
  double Update(double reference, double measurement);

 private:
  PidGains g_;
  PidOptions o_;
  double dt_;
  double y_prev_;
  double integral_;
  double derivative_ = 0.0;
};

struct CourseSample {
  double t = 0.0;          ///< s
  double reference = 0.0;  ///< deg
  double heading = 0.0;    ///< deg, true heading
  double error = 0.0;      ///< deg, reference minus true heading
  double command = 0.0;    ///< deg
  double rudder = 0.0;     ///< deg
};

struct CourseChangeMetrics {
  double overshoot_deg = 0.0;    ///< largest heading beyond the new course, in the step's direction, >= 0
  double settling_time_s = 0.0;  ///< from the step until the heading stays within 2 % of the step; NaN if never
  bool settled = false;
  double max_rudder_deg = 0.0;   ///< largest |rudder angle|
  double iae = 0.0;              ///< \int |reference - heading| dt, deg s
};

struct CourseChangeConfig {
  double step_deg = 10.0;        ///< course change at t = 0, deg (non-zero)
  double duration_s = 300.0;     ///< s simulated after the step
  double dt = 0.01;
  Discretisation discretisation = Discretisation::kPaperEq2;
  double disturbance_deg = 0.0;  ///< as in the relay experiment
  double noise_deg = 0.0;        ///< on the measured heading the PID sees (metrics use the true one)
  std::uint64_t seed = 2;
  PidOptions pid;
  bool record = true;
  int record_every = 1;          ///< keep every n-th sample (and the last), n >= 1
};

struct CourseChange {
  CourseChangeMetrics metrics;
  std::vector<CourseSample> samples;
};

/// Course change from steady course keeping (heading 0, rudder -d, the integrator holding -d).
CourseChange SimulateCourseChange(const NomotoShip& ship, const PidGains& gains, const CourseChangeConfig& config);

/// Everything `thrustlut simulate autopilot` takes.
struct AutopilotConfig {
  NomotoShip ship = NomotoShip{};
  double relay_amplitude_deg = 10.0;
  double hysteresis_deg = 0.0;
  double disturbance_deg = 0.0;
  bool bias_correction = false;
  double noise_deg = 0.0;
  std::uint64_t seed = 1;
  double dt = 0.01;
  double course_change_deg = 10.0;
  TuningRule rule = TuningRule::kZieglerNicholsPID;
  Discretisation discretisation = Discretisation::kPaperEq2;
  PidOptions pid;
  /// Samples kept in the report's time series: every n-th (and the last). The command keeps about
  /// one per 0.05 s (CsvEvery), so that a small --dt does not fill the memory.
  int record_every = 1;
  /// Tuner options for a clean heading signal; relay amplitude, hysteresis, bias correction and the
  /// steering time constant (T_r of the ship) are set from the fields above by TunerOptionsFor().
  RelayTunerOptions tuner;
  /// What TunerOptionsFor() changes when noise_deg > 0. Noise makes every cycle differ by a few per
  /// cent (the switching instants jitter), so the convergence test is widened and averages more
  /// cycles, the slow start-up is discarded longer, and the measurements are smoothed (which also
  /// gives the effective hysteresis, see RelayTunerOptions::amplitude_filter_time).
  struct NoisyTuning {
    double amplitude_filter_s = 0.1;     ///< two lags of 0.1 s: noise / 6 at a 100 Hz sample rate
    int convergence_cycles = 6;          ///< cycles averaged
    double convergence_tolerance = 0.04; ///< cycle-to-cycle spread seen with 0.05 deg noise is 2-4 %
    int discard_cycles = 6;              ///< the limit cycle grows from rest over ~5 cycles (T >> T_r)
    int max_cycles = 60;
    double max_time = 3000.0;            ///< s
  } noisy;
};

/// Throws InputError naming the field (its command-line option), the value and the rule.
void ValidateAutopilotConfig(const AutopilotConfig& config);
/// The tuner options the study runs with: the config's tuner, the relay settings, T_r of the ship,
/// the time bounds widened for slow ships (max_half_period >= 1.5 Tc, max_time >= 40 Tc with Tc of
/// eq. (4)), and the NoisyTuning changes when noise_deg > 0.
RelayTunerOptions TunerOptionsFor(const AutopilotConfig& config);
/// "zn-pid", "zn-pi", "zn-p", "tyreus-luyben". Throws InputError otherwise.
TuningRule ParseTuningRule(const std::string& name);

struct AutopilotReport {
  AutopilotConfig config;
  UltimatePoint analytic;        ///< paper 000 eq. (4), (5)
  ExactRelayCycle exact;         ///< undisturbed ideal relay with the configured eps
  UltimatePoint exact_df;        ///< 4M/(pi X_exact), period_exact: the describing function's own answer
  RelayExperiment relay;
  bool relay_ok = false;         ///< tuner converged
  bool model_ok = false;         ///< model-based estimate valid
  PidGains gains_analytic, gains_relay, gains_model;
  CourseChange course_analytic, course_relay, course_model;  ///< relay/model only if *_ok
};

/// Runs the whole study. Throws InputError for a bad configuration.
AutopilotReport RunAutopilotStudy(const AutopilotConfig& config);

/// metrics.json text (keys of issue 5 plus extras; NaN written as null; doubles round-trip).
std::string MetricsJson(const AutopilotReport& report);
/// timeseries.csv: t_s, heading_deg, heading_error_deg, rudder_command_deg, rudder_deg, bias_deg; every
/// `every`-th recorded sample (and the last).
std::string RelayCsv(const RelayExperiment& relay, int every);
/// timeseries_course_*.csv: t_s, heading_ref_deg, heading_deg, heading_error_deg, rudder_command_deg, rudder_deg.
std::string CourseCsv(const CourseChange& course, int every);
/// The comparison table printed by the command.
std::string ComparisonText(const AutopilotReport& report);
/// Decimation giving about 0.05 s between CSV rows (1 for dt >= 0.05 s).
int CsvEvery(double dt);
/// Shortest text that reads back to the same double ("nan", "inf" for non-finite).
std::string FormatDouble(double v);

}  // namespace thrustlut::sim
