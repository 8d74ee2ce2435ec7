// The runtime relay tuner (issue 5 §1): options, words, rules, switching-instant interpolation and
// cycle measurement on synthetic signals, safety endings, and the model-based estimate against the
// independent matrix-exponential computation of the exact cycle (sim).
#include "thrustlut/relay_tuner.hpp"  // first: the header stands on its own

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "thrustlut/sim/autopilot.hpp"

namespace thrustlut {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Paper 000 prints Kc = 3.3317 and Tc = 31.288 s (5 significant digits): 1e-4 relative (issue 5).
constexpr double kAnalyticTol = 1e-4;
// Closed form vs matrix exponential for the same exact cycle: both near round-off; the inversion
// (dT/dh ~ 2 T/h) and the bisection of the exact half period leave ~1e-12; 1e-8 is far above that
// and far below any modelling error.
constexpr double kRoundTripTol = 1e-8;
// Linear interpolation of a sine crossing over a sample of 0.013 s at 0.2 rad/s: error ~ (w dt)^2/8
// of the sample, ~1e-7 s; the tolerance leaves a factor 100.
constexpr double kCrossingTol = 1e-5;
// Largest sample of a sine vs its amplitude: A (w dt)^2 / 8 = 3.4e-6 A here.
constexpr double kPeakTol = 1e-5;

TEST(RelayTunerOptions, DefaultsAreValid) {
  const char* why = "untouched";
  EXPECT_TRUE(RelayTunerOptions{}.IsValid(&why));
  EXPECT_STREQ(why, "untouched");
}

TEST(RelayTunerOptions, EveryRuleNamesItsField) {
  struct Case {
    const char* field;
    void (*bad)(RelayTunerOptions&);
  };
  const std::vector<Case> cases = {
      {"relay_amplitude", [](RelayTunerOptions& o) { o.relay_amplitude = 0.0; }},
      {"relay_amplitude", [](RelayTunerOptions& o) { o.relay_amplitude = kNaN; }},
      {"hysteresis", [](RelayTunerOptions& o) { o.hysteresis = -0.1; }},
      {"initial_bias", [](RelayTunerOptions& o) { o.initial_bias = std::numeric_limits<double>::infinity(); }},
      {"bias_tolerance", [](RelayTunerOptions& o) { o.bias_tolerance = 0.0; }},
      {"rudder_limit", [](RelayTunerOptions& o) { o.rudder_limit = -1.0; }},
      {"relay_amplitude + |initial_bias|", [](RelayTunerOptions& o) { o.initial_bias = -30.0; }},
      {"error_bound", [](RelayTunerOptions& o) { o.error_bound = o.hysteresis; }},
      {"max_half_period", [](RelayTunerOptions& o) { o.max_half_period = 0.0; }},
      {"discard_cycles", [](RelayTunerOptions& o) { o.discard_cycles = -1; }},
      {"convergence_cycles", [](RelayTunerOptions& o) { o.convergence_cycles = 1; }},
      {"convergence_cycles", [](RelayTunerOptions& o) { o.convergence_cycles = kMaxConvergenceCycles + 1; }},
      {"convergence_tolerance", [](RelayTunerOptions& o) { o.convergence_tolerance = 1.0; }},
      {"max_cycles", [](RelayTunerOptions& o) { o.max_cycles = 4; }},
      {"max_time", [](RelayTunerOptions& o) { o.max_time = kNaN; }},
      {"amplitude_filter_time", [](RelayTunerOptions& o) { o.amplitude_filter_time = -0.1; }},
      {"steering_time_constant", [](RelayTunerOptions& o) { o.steering_time_constant = -3.0; }},
  };
  for (const Case& c : cases) {
    RelayTunerOptions o;
    c.bad(o);
    const char* why = "";
    EXPECT_FALSE(o.IsValid(&why)) << c.field;
    EXPECT_EQ(std::string(why).rfind(c.field, 0), 0u) << "message '" << why << "' should start with " << c.field;
  }
}

TEST(RelayTuner, InvalidOptionsNeverStartTheRelay) {
  RelayTunerOptions o;
  o.relay_amplitude = -10.0;
  RelayTuner tuner(o);
  EXPECT_EQ(tuner.status(), RelayStatus::kAborted);
  EXPECT_EQ(tuner.result().reason, RelayAbortReason::kInvalidOptions);
  EXPECT_EQ(tuner.Update(0.0, 1.0), 0.0);
  EXPECT_EQ(tuner.Update(0.1, -1.0), 0.0);
}

TEST(RelayTuner, StatusWordsAreTheJsonWords) {
  EXPECT_STREQ(ToString(RelayStatus::kConverged), "converged");
  EXPECT_STREQ(ToString(RelayStatus::kNoLimitCycle), "no_limit_cycle");
  EXPECT_STREQ(ToString(RelayStatus::kAborted), "aborted");
  EXPECT_STREQ(ToString(RelayStatus::kNotConverged), "not_converged");
  EXPECT_STREQ(ToString(RelayStatus::kRunning), "running");
  EXPECT_STREQ(ToString(RelayAbortReason::kErrorBound), "error_bound");
  EXPECT_STREQ(ToString(RelayAbortReason::kRudderLimit), "rudder_limit");
  EXPECT_STREQ(ToString(TuningRule::kZieglerNicholsPID), "zn-pid");
  EXPECT_STREQ(ToString(TuningRule::kTyreusLuybenPID), "tyreus-luyben");
}

TEST(UltimatePoint, WakashioMaruAnalytic) {
  const UltimatePoint u = UltimateFromNomoto(7.38, 0.13, 3.36);  // paper 000 Table 2
  EXPECT_NEAR(u.Kc / 3.3317, 1.0, kAnalyticTol);
  EXPECT_NEAR(u.Tc / 31.288, 1.0, kAnalyticTol);
}

TEST(TuningRules, PaperTableThreeAndTyreusLuyben) {
  const double Kc = 3.0, Tc = 30.0;
  const PidGains p = GainsFromRule(TuningRule::kZieglerNicholsP, Kc, Tc);
  EXPECT_DOUBLE_EQ(p.Kp, 1.5);
  EXPECT_EQ(p.Ti, 0.0);
  EXPECT_EQ(p.Td, 0.0);
  const PidGains pi = GainsFromRule(TuningRule::kZieglerNicholsPI, Kc, Tc);
  EXPECT_DOUBLE_EQ(pi.Kp, 0.45 * Kc);
  EXPECT_DOUBLE_EQ(pi.Ti, 0.83 * Tc);
  EXPECT_EQ(pi.Td, 0.0);
  const PidGains pid = GainsFromRule(TuningRule::kZieglerNicholsPID, Kc, Tc);
  EXPECT_DOUBLE_EQ(pid.Kp, 0.6 * Kc);
  EXPECT_DOUBLE_EQ(pid.Ti, 0.5 * Tc);
  EXPECT_DOUBLE_EQ(pid.Td, 0.125 * Tc);
  const PidGains tl = GainsFromRule(TuningRule::kTyreusLuybenPID, Kc, Tc);
  EXPECT_DOUBLE_EQ(tl.Kp, Kc / 2.2);
  EXPECT_DOUBLE_EQ(tl.Ti, 2.2 * Tc);
  EXPECT_DOUBLE_EQ(tl.Td, Tc / 6.3);
  EXPECT_LT(tl.Kp, pid.Kp);  // the conservative rule
  const PidGains tlpi = GainsFromRule(TuningRule::kTyreusLuybenPI, Kc, Tc);
  EXPECT_DOUBLE_EQ(tlpi.Kp, Kc / 3.2);
  EXPECT_DOUBLE_EQ(tlpi.Ti, 2.2 * Tc);
  EXPECT_DOUBLE_EQ(DescribingFunctionGain(10.0, 4.0), 40.0 / (kPi * 4.0));
}

// ---- measurement on a known signal (the tuner's output is ignored: open loop)

// Feeds e(t) = A sin(w t) + c at t = t0 + k dt until the tuner ends.
RelayTunerResult FeedSine(RelayTuner& tuner, double A, double w, double c, double dt, double t0 = 0.37) {
  for (long k = 0; k < 10000000 && !tuner.finished(); ++k) {
    const double t = t0 + k * dt;
    tuner.Update(t, A * std::sin(w * t) + c);
  }
  return tuner.result();
}

TEST(RelayTuner, InterpolatedSwitchingGivesTheExactPeriodAndDurations) {
  const double A = 4.0, w = 0.2, c = 0.7, eps = 0.3, dt = 0.013;
  RelayTunerOptions o;
  o.hysteresis = eps;
  RelayTuner tuner(o);
  const RelayTunerResult r = FeedSine(tuner, A, w, c, dt);
  ASSERT_EQ(r.status, RelayStatus::kConverged);
  EXPECT_NEAR(r.period, 2.0 * kPi / w, kCrossingTol);
  // High from the rising crossing of +eps to the falling crossing of -eps.
  const double up = std::asin((eps - c) / A);
  const double down = kPi + std::asin((eps + c) / A);
  EXPECT_NEAR(r.t1, (down - up) / w, kCrossingTol);
  EXPECT_NEAR(r.t2, 2.0 * kPi / w - (down - up) / w, kCrossingTol);
  EXPECT_NEAR(r.amplitude / A, 1.0, kPeakTol);
  EXPECT_EQ(r.hysteresis, eps);
  EXPECT_DOUBLE_EQ(r.Kc, DescribingFunctionGain(o.relay_amplitude, r.amplitude));
  EXPECT_EQ(r.Tc, r.period);
  EXPECT_EQ(r.averaged_cycles, o.convergence_cycles);
  EXPECT_EQ(r.cycles, o.discard_cycles + o.convergence_cycles);
  EXPECT_FALSE(r.model.valid);  // steering_time_constant = 0: no model-based estimate
}

TEST(RelayTuner, SmoothedChannelMeasuresTheSwitchingLevel) {
  // A clean sine through the amplitude filter: the effective hysteresis read one filter delay after
  // each switch must be the threshold itself, and the peak only the filter's gain lower.
  const double A = 4.0, w = 0.2, eps = 0.2, dt = 0.01, tau = 0.1;
  RelayTunerOptions o;
  o.hysteresis = eps;
  o.amplitude_filter_time = tau;
  RelayTuner tuner(o);
  const RelayTunerResult r = FeedSine(tuner, A, w, 0.0, dt);
  ASSERT_EQ(r.status, RelayStatus::kConverged);
  // Level error: the slope A w times the mismatch of the delay estimate (< 1e-4 s), plus the
  // filter's gain loss (w tau)^2 on eps: < 1e-3 deg.
  EXPECT_NEAR(r.hysteresis, eps, 1e-3);
  EXPECT_NEAR(r.amplitude, A / (1.0 + (w * tau) * (w * tau)), 1e-4);  // |H(jw)| of two lags
}

TEST(RelayTuner, OutputIsBiasPlusMinusM) {
  RelayTunerOptions o;
  o.relay_amplitude = 7.0;
  o.initial_bias = 1.5;
  RelayTuner tuner(o);
  EXPECT_EQ(tuner.Update(0.0, 0.2), 8.5);    // e >= 0: +M
  EXPECT_EQ(tuner.Update(0.1, -0.1), -5.5);  // e < -eps (eps = 0): -M
  EXPECT_EQ(tuner.Update(0.2, -0.05), -5.5);
  EXPECT_EQ(tuner.Update(0.3, 0.05), 8.5);
}

// ---- safety: every experiment ends

TEST(RelayTuner, ErrorBeyondTheBoundAborts) {
  RelayTunerOptions o;
  o.error_bound = 5.0;
  RelayTuner tuner(o);
  double t = 0.0;
  for (; t < 100.0 && !tuner.finished(); t += 0.01) tuner.Update(t, 0.5 * t);
  EXPECT_EQ(tuner.status(), RelayStatus::kAborted);
  EXPECT_EQ(tuner.result().reason, RelayAbortReason::kErrorBound);
  EXPECT_NEAR(tuner.result().end_time, 10.0, 0.02);
  // Finished: the command is the bias only, and nothing changes any more.
  EXPECT_EQ(tuner.Update(t + 1.0, 0.0), tuner.bias());
  EXPECT_EQ(tuner.status(), RelayStatus::kAborted);
}

TEST(RelayTuner, NoSwitchingWithinTheHalfPeriodBoundIsNoLimitCycle) {
  RelayTunerOptions o;
  o.max_half_period = 30.0;
  RelayTuner tuner(o);
  for (double t = 0.0; t < 1000.0 && !tuner.finished(); t += 0.01) tuner.Update(t, -0.02 * t);  // drifting away
  EXPECT_EQ(tuner.status(), RelayStatus::kNoLimitCycle);
  EXPECT_NEAR(tuner.result().end_time, 30.0, 0.02);
}

TEST(RelayTuner, CyclesThatNeverAgreeEndNotConverged) {
  // The period grows by 3 % per cycle: consecutive cycles never agree within 0.2 %.
  RelayTunerOptions o;
  o.max_cycles = 12;
  o.max_time = 1e6;
  RelayTuner tuner(o);
  double phase = 0.0;
  double w = 0.5;
  for (long k = 0; k < 100000000 && !tuner.finished(); ++k) {
    tuner.Update(k * 0.01, std::sin(phase));
    const double before = phase;
    phase += w * 0.01;
    if (std::floor(phase / (2.0 * kPi)) != std::floor(before / (2.0 * kPi))) w /= 1.03;
  }
  EXPECT_EQ(tuner.status(), RelayStatus::kNotConverged);
  EXPECT_EQ(tuner.result().cycles, 12);
  EXPECT_TRUE(std::isnan(tuner.result().Kc));
}

TEST(RelayTuner, TimeCapEndsNotConverged) {
  RelayTunerOptions o;
  o.max_time = 100.0;
  RelayTuner tuner(o);
  const RelayTunerResult r = FeedSine(tuner, 1.0, 2.0 * kPi / 80.0, 0.0, 0.01, 0.0);  // 80 s cycles
  EXPECT_EQ(r.status, RelayStatus::kNotConverged);
  EXPECT_NEAR(r.end_time, 100.0, 0.02);
}

TEST(RelayTuner, UnusableSamplesAbort) {
  {
    RelayTuner tuner;
    tuner.Update(0.0, 0.1);
    tuner.Update(0.1, kNaN);
    EXPECT_EQ(tuner.status(), RelayStatus::kAborted);
    EXPECT_EQ(tuner.result().reason, RelayAbortReason::kInvalidSample);
  }
  {
    RelayTuner tuner;
    tuner.Update(1.0, 0.1);
    tuner.Update(1.0, 0.2);  // time must increase
    EXPECT_EQ(tuner.result().reason, RelayAbortReason::kInvalidSample);
  }
}

TEST(RelayTuner, BiasBeyondTheRudderLimitAborts) {
  // A 2 deg disturbance needs M0 = -2: |M0| + M = 12 > 11.
  sim::RelayExperimentConfig c;
  c.tuner.bias_correction = true;
  c.tuner.rudder_limit = 11.0;
  c.disturbance_deg = 2.0;
  c.record = false;
  const sim::RelayExperiment e = sim::RunRelayExperiment(sim::WakashioMaru(), c);
  EXPECT_EQ(e.result.status, RelayStatus::kAborted);
  EXPECT_EQ(e.result.reason, RelayAbortReason::kRudderLimit);
  EXPECT_EQ(e.result.bias, 0.0);  // never applied
}

// ---- model-based estimate vs the independent exact cycle

struct ModelCase {
  const char* name;
  sim::NomotoShip ship;
  double eps;
};

void PrintTo(const ModelCase& c, std::ostream* os) { *os << c.name; }

class ModelBased : public ::testing::TestWithParam<ModelCase> {};

TEST_P(ModelBased, RecoversTAndKFromTheExactCycle) {
  const ModelCase& c = GetParam();
  const double M = 10.0;
  const sim::ExactRelayCycle exact = sim::ComputeExactRelayCycle(c.ship, M, c.eps);
  const NomotoEstimate est = EstimateNomotoFromRelayCycle(exact.half_period, exact.amplitude, M, c.eps, c.ship.Tr);
  ASSERT_TRUE(est.valid);
  EXPECT_NEAR(est.T / c.ship.T, 1.0, kRoundTripTol);
  EXPECT_NEAR(est.K / c.ship.K, 1.0, kRoundTripTol);
  const UltimatePoint u = UltimateFromNomoto(c.ship.T, c.ship.K, c.ship.Tr);
  EXPECT_NEAR(est.Kc / u.Kc, 1.0, kRoundTripTol);
  EXPECT_NEAR(est.Tc / u.Tc, 1.0, kRoundTripTol);
  EXPECT_LT(est.evaluations, 2000);  // bounded work
}

// Wakashio-maru (paper 000 Table 2) and the two ships of autopilot_test (van Amerongen 1982 via
// Fossen's MSS), plus T = T_r exactly and within round-off of it (the divided differences).
INSTANTIATE_TEST_SUITE_P(
    Ships, ModelBased,
    ::testing::Values(ModelCase{"wakashio", sim::NomotoShip{"w", 7.38, 0.13, 3.36}, 0.0},
                      ModelCase{"wakashio_eps", sim::NomotoShip{"w", 7.38, 0.13, 3.36}, 0.1},
                      ModelCase{"wakashio_eps_large", sim::NomotoShip{"w", 7.38, 0.13, 3.36}, 0.8},
                      ModelCase{"frigate", sim::NomotoShip{"f", 27.0, 0.18, 1.0}, 0.0},
                      ModelCase{"frigate_eps", sim::NomotoShip{"f", 27.0, 0.18, 1.0}, 0.2},
                      ModelCase{"zeefakkel_eps", sim::NomotoShip{"z", 31.0, 0.5, 1.0}, 0.1},
                      ModelCase{"t_equals_tr", sim::NomotoShip{"e", 3.36, 0.13, 3.36}, 0.0},
                      ModelCase{"t_equals_tr_eps", sim::NomotoShip{"e", 3.36, 0.13, 3.36}, 0.1},
                      ModelCase{"t_near_tr", sim::NomotoShip{"n", 3.36 * (1.0 + 1e-9), 0.13, 3.36}, 0.1},
                      ModelCase{"fast_gear", sim::NomotoShip{"g", 50.0, 0.05, 0.3}, 0.0}),
    [](const ::testing::TestParamInfo<ModelCase>& i) { return std::string(i.param.name); });

TEST(ModelBasedClosedForm, MatchesTheMatrixExponentialAtTEqualsTr) {
  // The closed form (K = 1, M = 1) scaled by K M must reproduce the exact cycle computed with the
  // matrix exponential, also where 1/(Tr - T) would be 0/0.
  const sim::NomotoShip ship{"e", 3.36, 0.13, 3.36};
  const double M = 10.0;
  const sim::ExactRelayCycle exact = sim::ComputeExactRelayCycle(ship, M, 0.0);
  const relay_detail::SymmetricCycle c(ship.T, ship.Tr, exact.half_period);
  EXPECT_NEAR(c.r0 * ship.K * M, exact.yaw_rate0, 1e-12);
  EXPECT_NEAR(c.delta0 * M, exact.rudder0, 1e-12);
  for (double t : {0.5, 2.0, exact.peak_time, 0.9 * exact.half_period}) {
    const sim::CycleState s = sim::ExactCycleState(ship, M, exact, 0.0, t);
    EXPECT_NEAR(c.Heading(t) * ship.K * M, s.heading, 1e-11) << t;
    EXPECT_NEAR(c.YawRate(t) * ship.K * M, s.yaw_rate, 1e-12) << t;
  }
  // Continuous across T = Tr: a relative change of 1e-7 in T changes nothing beyond 1e-6.
  const relay_detail::SymmetricCycle below(ship.Tr * (1.0 - 1e-7), ship.Tr, exact.half_period);
  const relay_detail::SymmetricCycle above(ship.Tr * (1.0 + 1e-7), ship.Tr, exact.half_period);
  EXPECT_NEAR(below.Heading(5.0), c.Heading(5.0), 1e-6);
  EXPECT_NEAR(above.Heading(5.0), c.Heading(5.0), 1e-6);
  EXPECT_NEAR(below.r0, c.r0, 1e-6);
  EXPECT_NEAR(above.r0, c.r0, 1e-6);
}

TEST(ModelBasedClosedForm, InconsistentCyclesAreRefusedNotCrashed) {
  EXPECT_FALSE(EstimateNomotoFromRelayCycle(16.0, 0.1, 10.0, 0.2, 3.36).valid);  // X <= eps
  EXPECT_FALSE(EstimateNomotoFromRelayCycle(0.0, 4.0, 10.0, 0.0, 3.36).valid);
  EXPECT_FALSE(EstimateNomotoFromRelayCycle(kNaN, 4.0, 10.0, 0.0, 3.36).valid);
  EXPECT_FALSE(EstimateNomotoFromRelayCycle(16.0, 4.0, 10.0, 0.0, 0.0).valid);
  EXPECT_FALSE(EstimateNomotoFromRelayCycle(16.0, 4.0, -10.0, 0.0, 3.36).valid);
}

}  // namespace
}  // namespace thrustlut
