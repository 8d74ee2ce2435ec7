// The relay-tuned autopilot (issue 5 §2 and its acceptance list): exact cycle vs simulation,
// describing-function error, model-based estimate, bias correction, safety endings, other ships,
// course changes, and the `thrustlut simulate autopilot` command.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/sim/autopilot.hpp"

namespace thrustlut {
namespace {

using sim::AutopilotConfig;
using sim::AutopilotReport;
using sim::NomotoShip;

// ---- tolerances (each from the acceptance list of issue 5 or with its reason)
constexpr double kAnalyticTol = 1e-4;        // paper 000 prints 5 significant digits
constexpr double kFineStepTol = 1e-4;        // exact cycle vs dt = 1e-4 simulation (issue 5)
constexpr double kPeriodTol = 0.002;         // dt = 0.01 simulation vs exact cycle, period (issue 5)
constexpr double kAmplitudeTol = 0.005;      // same, amplitude (issue 5)
constexpr double kModelTol = 0.005;          // model-based Kc, Tc vs analytic (issue 5)
constexpr double kNoisyModelTol = 0.02;      // same with 0.05 deg noise and 0.2 deg hysteresis (issue 5)
constexpr double kBiasTol = 0.05;            // deg, bias vs minus the disturbance (issue 5)
constexpr double kCorrectedCycleTol = 0.005; // corrected vs undisturbed cycle (issue 5)
// Relay (DF) error minus the exact cycle's own DF error: what the dt = 0.01 simulation adds, at
// most kAmplitudeTol in X (so in Kc) and kPeriodTol in the period, in percentage points.
constexpr double kDfMatchKcPp = 100.0 * kAmplitudeTol;
constexpr double kDfMatchTcPp = 100.0 * kPeriodTol;
// Zero-mean heading drift over a stationary cycle forces (T1 - T2)/(T1 + T2) = -d/M; the sampled
// switching (dt = 0.01 s in a 32 s cycle) leaves ~3e-4.
constexpr double kLopsidedTol = 0.002;

// Wakashio-maru: paper 000 Table 2. The other two are published Nomoto models (linear part of the
// Norrbin models of J. van Amerongen, "Adaptive steering of ships", PhD thesis, TU Delft 1982, as
// tabulated in T. I. Fossen's Marine Systems Simulator, github.com/cybergalactic/MSS,
// VESSELS/models/frigate.m and zeefakkel.m):
//   frigate (L = 100 m) at U = 9 m/s: K = 0.18 1/s, T = 27 s, rudder time constant T_delta = 1 s;
//   Zeefakkel (L = 45 m) at U = 5 m/s: K = 0.50 1/s, T = 31 s, rudder dynamics delta' = delta_c - delta
//   (T_r = 1 s).
struct ShipCase {
  const char* id;
  NomotoShip ship;
};
const ShipCase kShips[] = {
    {"wakashio_maru", NomotoShip{"wakashio-maru", 7.38, 0.13, 3.36}},
    {"frigate_9ms", NomotoShip{"custom", 27.0, 0.18, 1.0}},
    {"zeefakkel_5ms", NomotoShip{"custom", 31.0, 0.50, 1.0}},
};

AutopilotReport Study(const NomotoShip& ship, const std::function<void(AutopilotConfig&)>& edit = {}) {
  AutopilotConfig c;
  c.ship = ship;
  if (edit) edit(c);
  return sim::RunAutopilotStudy(c);
}

double Rel(double value, double reference) { return value / reference - 1.0; }

void PrintTo(const ShipCase& c, std::ostream* os) { *os << c.id; }

class EveryShip : public ::testing::TestWithParam<ShipCase> {};
INSTANTIATE_TEST_SUITE_P(Ships, EveryShip, ::testing::ValuesIn(kShips),
                         [](const ::testing::TestParamInfo<ShipCase>& i) { return std::string(i.param.id); });

// ---- analytic values

TEST(Analytic, WakashioMaruKcTc) {
  const AutopilotReport r = Study(sim::WakashioMaru());
  EXPECT_NEAR(r.analytic.Kc / 3.3317, 1.0, kAnalyticTol);
  EXPECT_NEAR(r.analytic.Tc / 31.288, 1.0, kAnalyticTol);
}

// ---- exact cycle vs simulation

TEST_P(EveryShip, ExactCycleMatchesFineStepSimulation) {
  const NomotoShip& ship = GetParam().ship;
  for (double eps : {0.0, 0.1}) {
    const sim::ExactRelayCycle exact = sim::ComputeExactRelayCycle(ship, 10.0, eps);
    sim::RelayExperimentConfig c;
    c.dt = 1e-4;
    c.tuner.hysteresis = eps;
    c.tuner.convergence_tolerance = 1e-6;  // the cycle itself, not the convergence test, is compared
    c.tuner.max_cycles = 100;
    c.tuner.max_time = 5000.0;
    c.record = false;
    const sim::RelayExperiment e = sim::RunRelayExperiment(ship, c);
    ASSERT_EQ(e.result.status, RelayStatus::kConverged) << "eps " << eps;
    EXPECT_NEAR(Rel(e.result.period, exact.period), 0.0, kFineStepTol) << "eps " << eps;
    EXPECT_NEAR(Rel(e.result.amplitude, exact.amplitude), 0.0, kFineStepTol) << "eps " << eps;
    EXPECT_NEAR(Rel(e.result.t1, exact.half_period), 0.0, kFineStepTol) << "eps " << eps;
  }
}

TEST_P(EveryShip, DefaultSimulationMatchesExactCycle) {
  for (double eps : {0.0, 0.1}) {
    const AutopilotReport r = Study(GetParam().ship, [&](AutopilotConfig& c) { c.hysteresis_deg = eps; });
    ASSERT_TRUE(r.relay_ok) << ToString(r.relay.result.status);
    EXPECT_NEAR(Rel(r.relay.result.period, r.exact.period), 0.0, kPeriodTol) << "eps " << eps;
    EXPECT_NEAR(Rel(r.relay.result.amplitude, r.exact.amplitude), 0.0, kAmplitudeTol) << "eps " << eps;
  }
}

TEST(ExactCycle, IsAPeriodicSymmetricSolution) {
  // Certificate: from the state at the switch (heading -eps), half a period at +M, stepped exactly,
  // ends in the mirrored state (heading +eps, yaw rate and rudder negated).
  const NomotoShip ship = sim::WakashioMaru();
  for (double eps : {0.0, 0.2}) {
    const sim::ExactRelayCycle c = sim::ComputeExactRelayCycle(ship, 10.0, eps);
    const long n = 4000;
    sim::NomotoPlant plant(ship, c.half_period / n, sim::Discretisation::kExactZoh);
    plant.Reset(-eps, c.yaw_rate0, c.rudder0);
    double lowest = 0.0;
    for (long k = 0; k < n; ++k) {
      plant.Step(10.0, 0.0);
      lowest = std::fmin(lowest, plant.heading());
    }
    EXPECT_NEAR(plant.heading(), eps, 1e-9) << eps;
    EXPECT_NEAR(plant.yaw_rate(), -c.yaw_rate0, 1e-10) << eps;
    EXPECT_NEAR(plant.rudder(), -c.rudder0, 1e-9) << eps;
    EXPECT_LT(c.yaw_rate0, 0.0);                 // the heading was still falling at the switch
    EXPECT_NEAR(-lowest, c.amplitude, 1e-6) << eps;  // the grid minimum is the amplitude
    EXPECT_DOUBLE_EQ(c.period, 2.0 * c.half_period);
  }
}

// ---- the describing function's own error

TEST(DescribingFunction, WakashioMaruErrorIsTheExactCyclesNotThePapers) {
  const AutopilotReport r = Study(sim::WakashioMaru());
  const double df_kc = 100.0 * Rel(r.exact_df.Kc, r.analytic.Kc);
  const double df_tc = 100.0 * Rel(r.exact_df.Tc, r.analytic.Tc);
  // docs/autopilot.md#describing-function-error: about -3.6 % in Kc and +2.5 % in Tc for this T_r/T.
  EXPECT_NEAR(df_kc, -3.6, 0.1);
  EXPECT_NEAR(df_tc, 2.5, 0.1);
  // The simulated relay shows that error (plus only the small discretisation effect), not the
  // paper's 2.33 % / 1.16 %.
  ASSERT_TRUE(r.relay_ok);
  const double relay_kc = 100.0 * Rel(r.relay.result.Kc, r.analytic.Kc);
  const double relay_tc = 100.0 * Rel(r.relay.result.Tc, r.analytic.Tc);
  EXPECT_NEAR(relay_kc, df_kc, kDfMatchKcPp);
  EXPECT_NEAR(relay_tc, df_tc, kDfMatchTcPp);
  EXPECT_GT(std::fabs(relay_kc), 3.0);
  EXPECT_GT(std::fabs(relay_tc), 2.0);
}

TEST_P(EveryShip, RelayErrorEqualsDescribingFunctionError) {
  const AutopilotReport r = Study(GetParam().ship);
  ASSERT_TRUE(r.relay_ok);
  EXPECT_NEAR(100.0 * Rel(r.relay.result.Kc, r.analytic.Kc), 100.0 * Rel(r.exact_df.Kc, r.analytic.Kc), kDfMatchKcPp);
  EXPECT_NEAR(100.0 * Rel(r.relay.result.Tc, r.analytic.Tc), 100.0 * Rel(r.exact_df.Tc, r.analytic.Tc), kDfMatchTcPp);
}

TEST(DescribingFunction, ErrorDependsOnlyOnTrOverT) {
  // Scaling M scales the cycle; scaling time (T, Tr by a, K by 1/a) scales the period: the DF
  // error stays (docs/autopilot.md#describing-function-error: it does not depend on M, only on T_r/T).
  const NomotoShip w = sim::WakashioMaru();
  auto df_errors = [](const NomotoShip& s, double M) {
    const sim::ExactRelayCycle c = sim::ComputeExactRelayCycle(s, M, 0.0);
    const UltimatePoint u = UltimateFromNomoto(s.T, s.K, s.Tr);
    return std::pair<double, double>{Rel(DescribingFunctionGain(M, c.amplitude), u.Kc), Rel(c.period, u.Tc)};
  };
  const auto base = df_errors(w, 10.0);
  for (double M : {2.0, 25.0}) {
    const auto e = df_errors(w, M);
    EXPECT_NEAR(e.first, base.first, 1e-9) << M;
    EXPECT_NEAR(e.second, base.second, 1e-9) << M;
  }
  const auto scaled = df_errors(NomotoShip{"s", 2.5 * w.T, 3.0 * w.K, 2.5 * w.Tr}, 10.0);
  EXPECT_NEAR(scaled.first, base.first, 1e-9);
  EXPECT_NEAR(scaled.second, base.second, 1e-9);
  const auto other = df_errors(NomotoShip{"o", w.T, w.K, 0.2 * w.T}, 10.0);  // another T_r/T
  EXPECT_GT(std::fabs(other.first - base.first), 1e-3);
}

// ---- model-based estimate

void ExpectModelWithin(const AutopilotReport& r, double tol, const std::string& what) {
  ASSERT_TRUE(r.relay_ok) << what << ": relay " << ToString(r.relay.result.status);
  ASSERT_TRUE(r.model_ok) << what;
  EXPECT_NEAR(Rel(r.relay.result.model.Kc, r.analytic.Kc), 0.0, tol) << what;
  EXPECT_NEAR(Rel(r.relay.result.model.Tc, r.analytic.Tc), 0.0, tol) << what;
}

TEST_P(EveryShip, ModelBasedWithinHalfPercent) {
  const NomotoShip& ship = GetParam().ship;
  ExpectModelWithin(Study(ship), kModelTol, "no disturbance");
  ExpectModelWithin(Study(ship,
                          [](AutopilotConfig& c) {
                            c.disturbance_deg = 2.0;
                            c.bias_correction = true;
                          }),
                    kModelTol, "2 deg disturbance, bias correction");
  ExpectModelWithin(Study(ship, [](AutopilotConfig& c) { c.hysteresis_deg = 0.1; }), kModelTol, "hysteresis 0.1");
}

TEST_P(EveryShip, ModelBasedWithNoiseAndHysteresis) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const AutopilotReport r = Study(GetParam().ship, [&](AutopilotConfig& c) {
      c.noise_deg = 0.05;
      c.hysteresis_deg = 0.2;
      c.seed = seed;
    });
    ExpectModelWithin(r, kNoisyModelTol, "noise 0.05, hysteresis 0.2, seed " + std::to_string(seed));
    // Noise makes the relay switch early: the measured effective hysteresis is below eps.
    EXPECT_LT(r.relay.result.hysteresis, 0.2);
    EXPECT_GT(r.relay.result.hysteresis, 0.05);
  }
}

TEST(ModelBased, IgnoringTheEffectiveHysteresisWouldFailUnderNoise) {
  // The same noisy Wakashio-maru cycle inverted with the nominal eps instead of the measured one:
  // shows that the measurement is what keeps the estimate within 2 %.
  const AutopilotReport r = Study(sim::WakashioMaru(), [](AutopilotConfig& c) {
    c.noise_deg = 0.05;
    c.hysteresis_deg = 0.2;
  });
  ASSERT_TRUE(r.relay_ok);
  const RelayTunerResult& t = r.relay.result;
  const NomotoEstimate nominal = EstimateNomotoFromRelayCycle(0.5 * t.period, t.amplitude, 10.0, 0.2, 3.36);
  ASSERT_TRUE(nominal.valid);
  EXPECT_GT(std::fabs(Rel(nominal.Kc, r.analytic.Kc)), kNoisyModelTol);
}

// ---- bias correction

TEST_P(EveryShip, BiasCorrectionRestoresTheUndisturbedCycle) {
  const NomotoShip& ship = GetParam().ship;
  const AutopilotReport clean = Study(ship);
  const AutopilotReport corrected = Study(ship, [](AutopilotConfig& c) {
    c.disturbance_deg = 2.0;
    c.bias_correction = true;
  });
  ASSERT_TRUE(clean.relay_ok);
  ASSERT_TRUE(corrected.relay_ok);
  const RelayTunerResult& t = corrected.relay.result;
  EXPECT_NEAR(t.bias, -2.0, kBiasTol);
  EXPECT_GE(t.bias_updates, 1);
  EXPECT_TRUE(std::isfinite(t.correction_start));
  EXPECT_NEAR(Rel(t.period, clean.relay.result.period), 0.0, kCorrectedCycleTol);
  EXPECT_NEAR(Rel(t.amplitude, clean.relay.result.amplitude), 0.0, kCorrectedCycleTol);
  EXPECT_LE(std::fabs(t.t1 - t.t2) / (t.t1 + t.t2), RelayTunerOptions{}.bias_tolerance);
}

TEST_P(EveryShip, WithoutCorrectionTheCycleIsLopsided) {
  const AutopilotReport r = Study(GetParam().ship, [](AutopilotConfig& c) { c.disturbance_deg = 2.0; });
  ASSERT_TRUE(r.relay_ok);
  const RelayTunerResult& t = r.relay.result;
  EXPECT_EQ(t.bias, 0.0);
  EXPECT_LT(t.t1, t.t2);  // the disturbance turns to starboard: more time at -M
  // No drift over a stationary cycle: mean rudder = -d, i.e. M (T1 - T2)/(T1 + T2) = -d.
  EXPECT_NEAR((t.t1 - t.t2) / (t.t1 + t.t2), -2.0 / 10.0, kLopsidedTol);
}

// ---- safety endings

TEST_P(EveryShip, DisturbanceLargerThanRelayGivesNoLimitCycle) {
  for (bool correction : {false, true}) {
    const AutopilotReport r = Study(GetParam().ship, [&](AutopilotConfig& c) {
      c.disturbance_deg = 12.0;  // > M = 10
      c.bias_correction = correction;
    });
    const RelayTunerResult& t = r.relay.result;
    EXPECT_EQ(t.status, RelayStatus::kNoLimitCycle) << "correction " << correction;
    // Bounded: ended by the half-period bound (no switching for 60 s), not by the time cap.
    EXPECT_LE(t.end_time, sim::TunerOptionsFor(r.config).max_half_period + 10.0);
    EXPECT_FALSE(r.relay_ok);
  }
}

TEST_P(EveryShip, ExcursionPastTheBoundAborts) {
  const AutopilotReport r = Study(GetParam().ship, [](AutopilotConfig& c) { c.tuner.error_bound = 1.5; });
  const RelayTunerResult& t = r.relay.result;
  EXPECT_EQ(t.status, RelayStatus::kAborted);
  EXPECT_EQ(t.reason, RelayAbortReason::kErrorBound);
  EXPECT_LE(t.end_time, 60.0);  // within the first cycles
  const double worst = [&] {
    double m = 0.0;
    for (const sim::RelaySample& s : r.relay.samples) m = std::fmax(m, std::fabs(s.error));
    return m;
  }();
  EXPECT_GT(worst, 1.5);
  EXPECT_LT(worst, 1.5 + 0.01);  // stopped at the first sample past the bound
}

TEST(SlowShip, TimeBoundsFollowTheShip) {
  // Mariner-class cargo ship, first-order Nomoto T = T1 + T2 - T3 = 107.3 s, K = 0.185 1/s (Fossen,
  // MSS mssExamples/exNomoto.m); T_r = 5 s is illustrative (no published value there). Its half
  // period (~77 s) exceeds the tuner's 60 s default bound: the study widens the bound, and the
  // estimates hold as for the other ships.
  const AutopilotReport r = Study(NomotoShip{"custom", 107.3, 0.185, 5.0});
  EXPECT_GT(r.exact.half_period, RelayTunerOptions{}.max_half_period);
  ExpectModelWithin(r, kModelTol, "mariner");
  EXPECT_NEAR(Rel(r.relay.result.period, r.exact.period), 0.0, kPeriodTol);
  EXPECT_NEAR(Rel(r.relay.result.amplitude, r.exact.amplitude), 0.0, kAmplitudeTol);
}

// ---- plant, noise, course change

TEST(Plant, ExactZohMatchesTheClosedFormStepResponse) {
  // From rest with a constant command u: r(t) = K u (1 - (T e^{-t/T} - Tr e^{-t/Tr}) / (T - Tr)).
  const NomotoShip s = sim::WakashioMaru();
  const double u = 5.0, d = 1.0, t = 20.0;
  auto r_exact = [&](double dt, sim::Discretisation disc) {
    sim::NomotoPlant p(s, dt, disc);
    const long n = std::lround(t / dt);
    for (long k = 0; k < n; ++k) p.Step(u, d);
    return p.yaw_rate();
  };
  // The disturbance enters at the ship, unfiltered by the steering gear: K d (1 - e^{-t/T}).
  const double r = s.K * u * (1.0 - (s.T * std::exp(-t / s.T) - s.Tr * std::exp(-t / s.Tr)) / (s.T - s.Tr)) +
                   s.K * d * (1.0 - std::exp(-t / s.T));
  EXPECT_NEAR(r_exact(0.5, sim::Discretisation::kExactZoh), r, 1e-12);
  EXPECT_NEAR(r_exact(1e-4, sim::Discretisation::kPaperEq2), r, 1e-4 * std::fabs(r));  // first order in dt
  EXPECT_GT(std::fabs(r_exact(0.1, sim::Discretisation::kPaperEq2) - r), 1e-6);      // eq. (2) is not exact
}

TEST(Noise, SplitMix64ReferenceAndGaussianMoments) {
  sim::GaussianNoise g(0);
  // Vigna's splitmix64.c from state 0.
  EXPECT_EQ(g.NextU64(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(g.NextU64(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(g.NextU64(), 0x06C45D188009454Full);
  sim::GaussianNoise n(12345);
  const int count = 200000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < count; ++i) {
    const double x = n.Next();
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / count;
  EXPECT_NEAR(mean, 0.0, 0.01);  // 4.5 standard errors
  EXPECT_NEAR(std::sqrt(sum2 / count - mean * mean), 1.0, 0.01);
  sim::GaussianNoise a(7), b(7);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.Next(), b.Next());
}

TEST(CourseChange, ZieglerNicholsSettlesWithinTheRudderLimit) {
  const AutopilotReport r = Study(sim::WakashioMaru());
  const sim::CourseChangeMetrics& m = r.course_analytic.metrics;
  EXPECT_TRUE(m.settled);
  EXPECT_GT(m.overshoot_deg, 1.0);  // ZN is aggressive: a clear overshoot
  EXPECT_LE(m.max_rudder_deg, 35.0);
  // The metrics from the samples, independently.
  double last_out = 0.0, iae = 0.0, peak = 0.0;
  const auto& s = r.course_analytic.samples;
  for (size_t i = 0; i < s.size(); ++i) {
    if (std::fabs(s[i].error) > 0.2) last_out = s[i].t;
    if (i + 1 < s.size()) iae += std::fabs(s[i].error) * r.config.dt;
    peak = std::fmax(peak, s[i].heading);
  }
  EXPECT_NEAR(m.settling_time_s, last_out + r.config.dt, 1e-9);
  EXPECT_NEAR(m.iae, iae, 1e-9 * iae);
  EXPECT_NEAR(m.overshoot_deg, peak - 10.0, 1e-12);
}

TEST(CourseChange, TyreusLuybenIsGentlerThanZieglerNichols) {
  const AutopilotReport zn = Study(sim::WakashioMaru());
  const AutopilotReport tl = Study(sim::WakashioMaru(), [](AutopilotConfig& c) {
    c.rule = TuningRule::kTyreusLuybenPID;
  });
  EXPECT_LT(tl.course_analytic.metrics.overshoot_deg, zn.course_analytic.metrics.overshoot_deg);
  EXPECT_LT(tl.course_analytic.metrics.max_rudder_deg, zn.course_analytic.metrics.max_rudder_deg);
}

TEST(CourseChange, ProportionalControlKeepsTheDisturbanceOffset) {
  // P only: at rest Kp e = -d, so the heading settles d/Kp off the new course (sign check of the
  // disturbance and of the control law).
  const PidGains g = GainsFromRule(TuningRule::kZieglerNicholsP, 3.3317, 31.288);
  sim::CourseChangeConfig c;
  c.disturbance_deg = 2.0;
  c.duration_s = 600.0;
  const sim::CourseChange cc = sim::SimulateCourseChange(sim::WakashioMaru(), g, c);
  EXPECT_NEAR(cc.samples.back().error, -2.0 / g.Kp, 1e-4);
  EXPECT_FALSE(cc.metrics.settled);  // 1.2 deg off: outside the 2 % band
  EXPECT_TRUE(std::isnan(cc.metrics.settling_time_s));
}

TEST(CourseChange, LargeCourseChangeSaturatesAtTheRudderLimit) {
  const PidGains g = GainsFromRule(TuningRule::kZieglerNicholsPID, 3.3317, 31.288);
  sim::CourseChangeConfig c;
  c.step_deg = -60.0;
  const sim::CourseChange cc = sim::SimulateCourseChange(sim::WakashioMaru(), g, c);
  double max_cmd = 0.0;
  for (const auto& s : cc.samples) max_cmd = std::fmax(max_cmd, std::fabs(s.command));
  EXPECT_DOUBLE_EQ(max_cmd, 35.0);
  EXPECT_LE(cc.metrics.max_rudder_deg, 35.0);
  EXPECT_GT(cc.metrics.max_rudder_deg, 30.0);
  EXPECT_TRUE(cc.metrics.settled);  // back-calculation: no runaway integrator after saturation
  EXPECT_LT(cc.metrics.overshoot_deg, 60.0);
}

// ---- the command

using test::Q;

std::string Cli(const std::string& args) { return test::Exe() + " simulate autopilot " + args; }

nlohmann::json ReadJson(const std::string& path) { return nlohmann::json::parse(test::ReadFile(path)); }

TEST(Command, WritesTheIssueKeysAndTimeseries) {
  test::TempDir dir;
  const std::string out = dir / "run";
  const test::CommandResult r = test::Run(Cli("--out " + Q(out)));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("model-based"), std::string::npos);
  const nlohmann::json j = ReadJson(out + "/metrics.json");
  const std::vector<std::vector<std::string>> keys = {
      {"ship", "name"}, {"ship", "T"}, {"ship", "K"}, {"ship", "Tr"}, {"analytic", "Kc"}, {"analytic", "Tc"},
      {"exact_cycle", "amplitude_deg"}, {"exact_cycle", "period_s"}, {"relay", "status"}, {"relay", "amplitude_deg"},
      {"relay", "period_s"}, {"relay", "bias_deg"}, {"relay", "cycles"}, {"relay", "Kc"}, {"relay", "Tc"},
      {"model_based", "T"}, {"model_based", "K"}, {"model_based", "Kc"}, {"model_based", "Tc"},
      {"error_pct", "relay_Kc"}, {"error_pct", "relay_Tc"}, {"error_pct", "model_Kc"}, {"error_pct", "model_Tc"}};
  for (const auto& k : keys) {
    ASSERT_TRUE(j.contains(k[0]) && j[k[0]].contains(k[1])) << k[0] << "." << k[1];
    EXPECT_FALSE(j[k[0]][k[1]].is_null()) << k[0] << "." << k[1];
  }
  for (const char* source : {"analytic", "relay", "model_based"}) {
    for (const char* g : {"Kp", "Ti", "Td"}) EXPECT_TRUE(j["gains"][source][g].is_number()) << source << g;
    for (const char* m : {"overshoot_deg", "settling_time_s", "max_rudder_deg", "iae"}) {
      EXPECT_TRUE(j["course_change"][source][m].is_number()) << source << m;
    }
  }
  EXPECT_EQ(j["ship"]["name"], "wakashio-maru");
  EXPECT_EQ(j["relay"]["status"], "converged");
  EXPECT_NEAR(j["analytic"]["Kc"].get<double>() / 3.3317, 1.0, kAnalyticTol);
  EXPECT_NEAR(j["error_pct"]["model_Kc"].get<double>(), 0.0, 100.0 * kModelTol);
  EXPECT_NEAR(j["error_pct"]["model_Tc"].get<double>(), 0.0, 100.0 * kModelTol);
  for (const char* csv : {"timeseries.csv", "timeseries_course_analytic.csv", "timeseries_course_relay.csv", "timeseries_course_model_based.csv"}) {
    const std::string text = test::ReadFile(out + "/" + csv);
    EXPECT_GT(std::count(text.begin(), text.end(), '\n'), 1000) << csv;
  }
  EXPECT_EQ(test::ReadFile(out + "/timeseries.csv").rfind("t_s,heading_deg,heading_error_deg,rudder_command_deg,rudder_deg,bias_deg\n", 0), 0u);
  EXPECT_EQ(test::ReadFile(out + "/timeseries_course_relay.csv").rfind("t_s,heading_ref_deg,heading_deg,heading_error_deg,rudder_command_deg,rudder_deg\n", 0), 0u);
}

TEST(Command, SameInputsGiveIdenticalBytes) {
  test::TempDir dir;
  const std::string args = "--noise-deg 0.05 --hysteresis-deg 0.2 --disturbance-deg 2 --bias-correction on --seed 7 --quiet";
  ASSERT_EQ(test::Run(Cli(args + " --out " + Q(dir / "a"))).exit_code, 0);
  ASSERT_EQ(test::Run(Cli(args + " --out " + Q(dir / "b"))).exit_code, 0);
  for (const char* f : {"metrics.json", "timeseries.csv", "timeseries_course_analytic.csv", "timeseries_course_relay.csv", "timeseries_course_model_based.csv"}) {
    const std::string a = test::ReadFile(dir / "a" + "/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == test::ReadFile(dir / "b" + "/" + f)) << f;
  }
  // Another seed is another run.
  ASSERT_EQ(test::Run(Cli("--noise-deg 0.05 --hysteresis-deg 0.2 --seed 8 --quiet --out " + Q(dir / "c"))).exit_code, 0);
  EXPECT_NE(test::ReadFile(dir / "c" + "/timeseries.csv"), test::ReadFile(dir / "a" + "/timeseries.csv"));
}

TEST(Command, QuietPrintsNothing) {
  const test::CommandResult r = test::Run(Cli("--quiet"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(Command, OtherShipsThroughTKTr) {
  for (const char* args : {"--T 27 --K 0.18 --Tr 1", "--T 31 --K 0.5 --Tr 1"}) {
    test::TempDir dir;
    const test::CommandResult r = test::Run(Cli(std::string(args) + " --quiet --out " + Q(dir / "run")));
    ASSERT_EQ(r.exit_code, 0) << args << ": " << r.err;
    const nlohmann::json j = ReadJson(dir / "run/metrics.json");
    EXPECT_EQ(j["ship"]["name"], "custom");
    EXPECT_EQ(j["relay"]["status"], "converged");
    EXPECT_NEAR(j["error_pct"]["model_Kc"].get<double>(), 0.0, 100.0 * kModelTol) << args;
    EXPECT_NEAR(j["error_pct"]["model_Tc"].get<double>(), 0.0, 100.0 * kModelTol) << args;
  }
}

TEST(Command, NoLimitCycleIsReportedAndExitsOne) {
  test::TempDir dir;
  const test::CommandResult r = test::Run(Cli("--disturbance-deg 12 --bias-correction on --quiet --out " + Q(dir / "run")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no_limit_cycle"), std::string::npos) << r.err;
  const nlohmann::json j = ReadJson(dir / "run/metrics.json");
  EXPECT_EQ(j["relay"]["status"], "no_limit_cycle");
  EXPECT_TRUE(j["relay"]["Kc"].is_null());
  EXPECT_TRUE(j["model_based"]["Kc"].is_null());
  EXPECT_TRUE(j["course_change"]["analytic"]["iae"].is_number());
  EXPECT_LE(j["relay"]["end_time_s"].get<double>(), 70.0);
}

struct BadInput {
  const char* args;
  const char* names;  // what the message must contain
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.args; }

class CommandBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CommandBadInput, ExitsTwoNamingTheOption) {
  const test::CommandResult r = test::Run(Cli(GetParam().args));
  EXPECT_EQ(r.exit_code, 2) << GetParam().args << "\n" << r.out << r.err;
  EXPECT_NE(r.err.find(GetParam().names), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CommandBadInput,
    ::testing::Values(BadInput{"--T -1 --K 0.13 --Tr 3.36", "--T (ship time constant T) = -1 s: must be finite and > 0"},
                      BadInput{"--T 0 --K 0.13 --Tr 3.36", "--T (ship time constant T) = 0 s"},
                      BadInput{"--T nan --K 0.13 --Tr 3.36", "--T (ship time constant T) = nan"},
                      BadInput{"--T 7 --K inf --Tr 3.36", "--K (Nomoto gain K) = inf"},
                      BadInput{"--T 7 --K -0.1 --Tr 3.36", "--K (Nomoto gain K) = -0.1"},
                      BadInput{"--T 7 --K 0.13 --Tr 0", "--Tr (steering-gear time constant T_r) = 0"},
                      BadInput{"--T 7 --K 0.13 --Tr -inf", "--Tr"},
                      BadInput{"--T 7 --K 0.13", "--T, --K and --Tr must be given together"},
                      BadInput{"--T abc --K 0.13 --Tr 3", "--T = 'abc': not a number"},
                      BadInput{"--ship wakashio-maru --T 7 --K 0.1 --Tr 3", "exclude each other"},
                      BadInput{"--relay-amplitude-deg 0", "--relay-amplitude-deg (relay amplitude M) = 0 deg"},
                      BadInput{"--relay-amplitude-deg -5", "--relay-amplitude-deg"},
                      BadInput{"--relay-amplitude-deg nan", "--relay-amplitude-deg"},
                      BadInput{"--dt 0", "--dt = 0 s: must be finite, > 0 and < T_r = 3.36 s"},
                      BadInput{"--dt -0.01", "--dt = -0.01 s"},
                      BadInput{"--dt 3.36", "--dt = 3.36 s"},
                      BadInput{"--dt 10", "--dt = 10 s"},
                      BadInput{"--dt 1e-6", "--dt = 1e-06 s: must be >= 1e-05 s"},
                      BadInput{"--T 7 --K 0.13 --Tr 0.5 --dt 0.5", "< T_r = 0.5 s"},
                      BadInput{"--ship titanic", "--ship = 'titanic': unknown ship"},
                      BadInput{"--rule pid", "--rule = 'pid': unknown rule"},
                      BadInput{"--bias-correction yes", "--bias-correction = 'yes': must be on or off"},
                      BadInput{"--hysteresis-deg -0.1", "--hysteresis-deg = -0.1 deg"},
                      BadInput{"--noise-deg -1", "--noise-deg = -1 deg"},
                      BadInput{"--relay-amplitude-deg 40", "--relay-amplitude-deg = 40 deg: the relay must stay within the rudder limit of 35 deg"},
                      BadInput{"--seed -3", "--seed = '-3'"},
                      BadInput{"--seed 1.5", "--seed = '1.5'"},
                      BadInput{"--course-change-deg 0", "--course-change-deg = 0 deg"}));

}  // namespace
}  // namespace thrustlut
