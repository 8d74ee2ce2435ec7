// The relay tuner never touches the heap (issue 5): whole experiments (start-up, bias correction,
// hysteresis, smoothed measurements, convergence with the model-based estimate, safety endings),
// counted by the replaced allocation functions of runtime_noheap_test (alloc_counter.cpp). Only the
// runtime header is used: the ship is stepped here with paper 000 eq. (2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "alloc_counter.hpp"
#include "thrustlut/relay_tuner.hpp"

namespace thrustlut {
namespace {

// Wakashio-maru (paper 000 Table 2) with its steering gear, paper 000 eq. (2).
struct Ship {
  double T = 7.38, K = 0.13, Tr = 3.36;
  double psi = 0.0, r = 0.0, delta = 0.0;
  void Step(double command, double d, double dt) {
    delta = Tr / (Tr + dt) * delta + dt / (Tr + dt) * command;
    r = T / (T + dt) * r + K * dt / (T + dt) * (delta + d);
    psi += dt * r;
  }
};

// Deterministic noise without the sim library: a 64-bit LCG, sum of 4 uniforms (about normal).
struct Noise {
  std::uint64_t s = 0x2545F4914F6CDD1Dull;
  double Next() {
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) {
      s = s * 6364136223846793005ull + 1442695040888963407ull;
      sum += static_cast<double>(s >> 11) * 0x1.0p-53 - 0.5;
    }
    return sum * 1.7320508075688772;  // variance 4/12 -> 1
  }
};

// Keeps results observable (so nothing is optimised away); NaN marks "no result" and is skipped.
void Keep(double* sink, double v) {
  if (std::isfinite(v)) *sink += v;
}

struct Outcome {
  RelayStatus status = RelayStatus::kRunning;
  bool model_valid = false;
  long updates = 0;
};

Outcome Experiment(const RelayTunerOptions& o, double disturbance, double noise, double* sink) {
  const double dt = 0.01;
  Ship ship;
  ship.delta = -disturbance;
  Noise n;
  RelayTuner tuner(o);
  Outcome out;
  for (long k = 0; k < 1000000 && !tuner.finished(); ++k) {
    const double e = -(ship.psi + (noise > 0.0 ? noise * n.Next() : 0.0));
    const double u = tuner.Update(k * dt, e);
    ++out.updates;
    ship.Step(u, disturbance, dt);
    Keep(sink, u);
  }
  out.status = tuner.status();
  out.model_valid = tuner.result().model.valid;
  Keep(sink, tuner.result().Kc);
  Keep(sink, tuner.result().model.Kc);
  return out;
}

TEST(NoHeap, RelayTunerExperimentsDoNotAllocate) {
  double sink = 0.0;
  RelayTunerOptions clean;
  clean.steering_time_constant = 3.36;
  RelayTunerOptions biased = clean;
  biased.bias_correction = true;
  RelayTunerOptions noisy = clean;
  noisy.hysteresis = 0.2;
  noisy.amplitude_filter_time = 0.1;
  noisy.convergence_cycles = 6;
  noisy.convergence_tolerance = 0.04;
  noisy.discard_cycles = 6;
  noisy.max_cycles = 60;
  noisy.max_time = 3000.0;
  RelayTunerOptions bounded = clean;
  bounded.error_bound = 1.5;
  RelayTunerOptions invalid = clean;
  invalid.relay_amplitude = -1.0;

  test::AllocationCounter::Begin();
  const Outcome a = Experiment(clean, 0.0, 0.0, &sink);
  const Outcome b = Experiment(biased, 2.0, 0.0, &sink);
  const Outcome c = Experiment(noisy, 0.0, 0.05, &sink);
  const Outcome d = Experiment(clean, 12.0, 0.0, &sink);    // disturbance > M
  const Outcome e = Experiment(bounded, 0.0, 0.0, &sink);   // excursion past the bound
  const Outcome f = Experiment(invalid, 0.0, 0.0, &sink);   // never starts
  // A finished tuner keeps answering (with M0) without work.
  RelayTuner done(bounded);
  long extra = 0;
  for (long k = 0; k < 20000; ++k, ++extra) Keep(&sink, done.Update(k * 0.01, k < 10 ? 0.0 : 2.0));
  // The free functions as well.
  int valid_estimates = 0;
  for (int k = 0; k < 200; ++k) {
    const NomotoEstimate m = EstimateNomotoFromRelayCycle(16.0 + 0.001 * k, 3.9, 10.0, 0.05, 3.36);
    const PidGains g = GainsFromRule(static_cast<TuningRule>(k % 5), m.Kc, m.Tc);
    const UltimatePoint u = UltimateFromNomoto(m.T, m.K, 3.36);
    Keep(&sink, g.Kp + g.Ti + g.Td + u.Kc);
    valid_estimates += m.valid ? 1 : 0;
  }
  const long counted = test::AllocationCounter::End();

  EXPECT_EQ(counted, 0);
  // The paths above were really taken.
  EXPECT_EQ(a.status, RelayStatus::kConverged);
  EXPECT_TRUE(a.model_valid);
  EXPECT_EQ(b.status, RelayStatus::kConverged);
  EXPECT_TRUE(b.model_valid);
  EXPECT_EQ(c.status, RelayStatus::kConverged);
  EXPECT_TRUE(c.model_valid);
  EXPECT_EQ(d.status, RelayStatus::kNoLimitCycle);
  EXPECT_EQ(e.status, RelayStatus::kAborted);
  EXPECT_EQ(f.status, RelayStatus::kAborted);
  EXPECT_GE(a.updates + b.updates + c.updates + d.updates + e.updates + f.updates + extra, 100000);
  EXPECT_EQ(valid_estimates, 200);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_NE(sink, 0.0);
}

}  // namespace
}  // namespace thrustlut
