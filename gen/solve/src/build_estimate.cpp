// The time estimate printed before a table is built: the solver path's measured rate per node, and,
// for layouts with thrust limits, the saturated nodes' share and cost measured on a sample.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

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

// Nodes sampled (fixed seed) to measure the saturated share and the cost of one saturated node: 16
// runs of 4 neighbours; the share is then right to about +-0.12 at 2 sigma, and the sample costs
// about 0.1 s.
constexpr int kSampleRuns = 16;
constexpr int kSampleRun = 4;

}  // namespace

SaturationSample SampleSaturation(const Table& header) {
  SaturationSample out;
  const AllocationModel model(header.layout);
  if (!model.limited() || header.nodes() <= 0) return out;
  FactorLp lp(model);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;  // fixed seed: the same sample on every run
  const long nodes = header.nodes();
  std::vector<double> timed;  // saturated nodes after the first of their run
  // Runs of consecutive nodes, as a worker meets them along a slice: the first of each run starts
  // the LP cold and is counted but not timed, the others start from their neighbour's basis.
  for (int run = 0; run < kSampleRuns; ++run) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;  // Knuth's MMIX LCG
    const long first = static_cast<long>((state >> 11) % static_cast<std::uint64_t>(nodes));
    for (int j = 0; j < kSampleRun && first + j < nodes; ++j) {
      const auto start = std::chrono::steady_clock::now();
      const SaturationResult r = Saturate(model, header.TauAt(first + j), header.layout.saturation, &lp);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++out.sampled;
      if (r.attainable) continue;
      ++out.saturated;
      if (j > 0) timed.push_back(seconds);
    }
  }
  if (!timed.empty()) {
    // The median: a page fault or a preempted sample does not move it.
    std::nth_element(timed.begin(), timed.begin() + timed.size() / 2, timed.end());
    out.saturated_node_seconds = timed[timed.size() / 2];
  }
  if (header.is_capacity_shells()) {
    // Its nodes lie within capacity; the cost is the capacity of every face direction (one
    // saturation each, in the parent, before the workers) and the outer level's exact solves.
    double seconds = 0.0;
    for (int s = 0; s < kSampleRuns; ++s) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const int m = static_cast<int>(header.face_axis.size());
      const std::uint64_t k = (state >> 11) % static_cast<std::uint64_t>(6 * m * m);
      const Eigen::Vector3d p = header.FaceDirection(static_cast<int>(k / (m * m)), static_cast<int>(k / m % m),
                                                     static_cast<int>(k % m));
      const Eigen::Vector3d far = 1e3 * p.cwiseProduct(Eigen::Vector3d(header.scale_axes[0], header.scale_axes[1],
                                                                         header.scale_axes[2]));
      const auto start = std::chrono::steady_clock::now();
      Saturate(model, far, SaturationPolicy::kDirection, &lp);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    out.capacity_direction_seconds = seconds / kSampleRuns;
  }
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
  const int jobs = std::max(1, ResolveJobs(header, options));
  double capacity = 0.0;
  if (header.is_capacity_shells()) {
    // Each direction: its saturation and about one exact QP to prove its outer node attainable
    // (parent, sequential); each outer node again one exact solve (workers).
    const double directions = 6.0 * static_cast<double>(header.face_axis.size() * header.face_axis.size());
    capacity = directions * sample.capacity_direction_seconds * (2.0 + 1.0 / jobs);
  }
  return capacity + node * static_cast<double>(header.nodes()) / jobs;
}

}  // namespace thrustlut
