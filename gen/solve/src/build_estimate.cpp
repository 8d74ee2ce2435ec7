// The time estimate printed before a table is built: the solver path's measured rate per node, and,
// for layouts with thrust limits, the saturated nodes' share and cost measured on a sample.
#include <algorithm>
#include <chrono>
#include <cstdint>

#include "thrustlut/saturation.hpp"
#include "thrustlut/table_builder.hpp"

namespace thrustlut {
namespace {

// Seconds per node and job: continuation (paper table 33^3: 0.33 s on 2 jobs), every node through
// Ipopt (123 s on 1 job) or NLopt (0.36 s on 1 job), README "Benchmarks". A first guess only: the
// progress line replaces it by the measured rate.
constexpr double kContinuationSeconds = 20e-6;
constexpr double kIpoptSeconds = 3.5e-3;
constexpr double kNloptSeconds = 10e-6;

// Nodes sampled (fixed seed) to measure the saturated share and the cost of one saturated node: the
// share is then right to about +-0.12 at 2 sigma, and 64 saturated nodes cost about 0.1 s.
constexpr int kSampleNodes = 64;

}  // namespace

SaturationSample SampleSaturation(const Table& header) {
  SaturationSample out;
  const AllocationModel model(header.layout);
  if (!model.limited() || header.nodes() <= 0) return out;
  FactorLp lp(model);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;  // fixed seed: the same sample on every run
  const int n = static_cast<int>(std::min<long>(kSampleNodes, header.nodes()));
  double saturated_seconds = 0.0;
  for (int s = 0; s < n; ++s) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;  // Knuth's MMIX LCG
    const long k = static_cast<long>((state >> 11) % static_cast<std::uint64_t>(header.nodes()));
    const auto start = std::chrono::steady_clock::now();
    const SaturationResult r = Saturate(model, header.TauAt(k), header.layout.saturation, &lp);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++out.sampled;
    if (!r.attainable) {
      ++out.saturated;
      saturated_seconds += seconds;
    }
  }
  if (out.saturated > 0) out.saturated_node_seconds = saturated_seconds / out.saturated;
  return out;
}

double EstimateBuildSeconds(const Table& header, const BuildOptions& options, const SaturationSample& sample) {
  const double per_node = options.continuation ? kContinuationSeconds
                          : options.solver == SolverKind::kIpopt ? kIpoptSeconds
                                                                 : kNloptSeconds;
  const double share = sample.sampled > 0 ? static_cast<double>(sample.saturated) / sample.sampled : 0.0;
  // A saturated node's guesses at tau fail first, then Saturate, then its target's solve: the
  // sample measured Saturate, about the whole.
  const double node = (1.0 - share) * per_node + share * std::max(per_node, sample.saturated_node_seconds);
  return node * static_cast<double>(header.nodes()) / std::max(1, ResolveJobs(header, options));
}

}  // namespace thrustlut
