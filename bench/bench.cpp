// Benchmarks (Google Benchmark). Names carry the method (lut, pinv, activeset, nlopt, ipopt) and the
// layout (paper = kajiwara2009, 3 thrusters; hexa = hexa-drillship, 6 thrusters). Besides Google
// Benchmark's mean, the latency benchmarks time every call and report median, p99.9 and max in ns
// (counters median_ns, p999_ns, max_ns; the clock's own cost is in BM_clock_overhead).
//
//   build/bin/thrustlut-bench                 # full run (~1 min)
//   build/bin/thrustlut-bench --quick         # few iterations (smoke test)
//   build/bin/thrustlut-bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <sstream>
#include <fstream>
#include <vector>

#include "hexa_drillship.hpp"
#include "hexa_drillship_limited.hpp"
#include "kajiwara2009.hpp"
#include "kajiwara2009_limited.hpp"
#include "kajiwara2009_shells.hpp"
#include "mss_osv_refit.hpp"
#include "thrustlut/capability/capability.hpp"
#include "thrustlut/combination_configuration_allocator.hpp"
#include "thrustlut/configuration_allocator.hpp"
#include "thrustlut/table_io.hpp"
#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/pieces.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/failure_set_builder.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/saturation.hpp"
#include "thrustlut/sim/builtin_table.hpp"
#include "thrustlut/sim/dp.hpp"
#include "thrustlut/sim/vessel_dp.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_set_builder.hpp"

namespace {

using Clock = std::chrono::steady_clock;
bool g_quick = false;

long Calls(long full) { return g_quick ? std::max(10L, full / 1000) : full; }

// A smooth tau trajectory, as a 100 Hz controller produces it (a Lissajous path inside the box).
struct Trajectory {
  explicit Trajectory(double amplitude) {
    for (int k = 0; k < 4096; ++k) {
      const double s = 2.0 * M_PI * k / 4096.0;
      tau.push_back({amplitude * std::sin(3 * s), amplitude * std::sin(5 * s + 0.5), amplitude * std::sin(7 * s + 1.0)});
    }
  }
  const double* at(long k) const { return tau[static_cast<size_t>(k & 4095)].data(); }
  std::vector<std::array<double, 3>> tau;
};

thrustlut::Layout LayoutOf(const char* name, const double* x, const double* y, const double* mount,
                           const double* swing, const double* k, const char* const* names, int n,
                           const double* max_thrust = nullptr) {
  thrustlut::Layout l;
  l.name = name;
  l.source = name;
  for (int i = 0; i < n; ++i) {
    l.thrusters.push_back({names[i], x[i], y[i], mount[i], swing[i], k[i]});
    if (max_thrust != nullptr) l.thrusters.back().max_thrust = max_thrust[i];
  }
  return l;
}

struct Fixture {
  thrustlut::TableView view;
  thrustlut::Layout layout;
  std::unique_ptr<thrustlut::AllocationModel> model;
  double amplitude;
};

Fixture Make(const thrustlut::TableData& data, thrustlut::Layout layout, double amplitude) {
  Fixture f;
  f.view = thrustlut::TableView::Create(data);
  f.layout = layout;
  // The optimal T~ is unique: the online solvers need no table's V2, a fresh model serves.
  f.model = std::make_unique<thrustlut::AllocationModel>(layout);
  f.amplitude = amplitude;
  return f;
}

const Fixture& Paper() {
  namespace t = thrustlut::tables::kajiwara2009;
  static const Fixture f = Make(t::kTable,
                                LayoutOf("kajiwara2009", t::kThrusterX, t::kThrusterY, t::kMountAngle, t::kMaxSwing,
                                         t::kThrustCoefficient, t::kThrusterNames, t::kThrusters),
                                0.9);
  return f;
}

const Fixture& Hexa() {
  namespace t = thrustlut::tables::hexa_drillship;
  static const Fixture f = Make(t::kTable,
                                LayoutOf("hexa-drillship", t::kThrusterX, t::kThrusterY, t::kMountAngle, t::kMaxSwing,
                                         t::kThrustCoefficient, t::kThrusterNames, t::kThrusters),
                                1.8);
  return f;
}

// The limited fixtures: the same layouts with max_thrust on every unit; their boxes are the
// attainable sets' bounding boxes, and the path reaches 1.5x beyond them (saturation included).
const Fixture& PaperLimited() {
  namespace t = thrustlut::tables::kajiwara2009_limited;
  static const Fixture f = Make(t::kTable,
                                LayoutOf("kajiwara2009-limited", t::kThrusterX, t::kThrusterY, t::kMountAngle,
                                         t::kMaxSwing, t::kThrustCoefficient, t::kThrusterNames, t::kThrusters,
                                         t::kMaxThrust),
                                0.8);
  return f;
}

const Fixture& HexaLimited() {
  namespace t = thrustlut::tables::hexa_drillship_limited;
  static const Fixture f = Make(t::kTable,
                                LayoutOf("hexa-drillship-limited", t::kThrusterX, t::kThrusterY, t::kMountAngle,
                                         t::kMaxSwing, t::kThrustCoefficient, t::kThrusterNames, t::kThrusters,
                                         t::kMaxThrust),
                                2.0);
  return f;
}

// The paper layout as a shell table with as many nodes as its 33^3 box (77^2 directions per face).
const Fixture& PaperShells() {
  namespace t = thrustlut::tables::kajiwara2009_shells;
  static const Fixture f = Make(t::kTable,
                                LayoutOf("kajiwara2009-shells", t::kThrusterX, t::kThrusterY, t::kMountAngle,
                                         t::kMaxSwing, t::kThrustCoefficient, t::kThrusterNames, t::kThrusters),
                                0.9);
  return f;
}

// Times each call of `call(k)`; reports median, p99.9 and max latency as counters.
template <typename Call>
void Latency(benchmark::State& state, long calls, Call call) {
  std::vector<double> ns(static_cast<size_t>(calls));
  for (auto _ : state) {
    for (long k = 0; k < calls; ++k) {
      const auto t0 = Clock::now();
      call(k);
      const auto t1 = Clock::now();
      ns[static_cast<size_t>(k)] = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
  }
  std::sort(ns.begin(), ns.end());
  state.counters["median_ns"] = ns[ns.size() / 2];
  state.counters["p999_ns"] = ns[std::min(ns.size() - 1, static_cast<size_t>(0.999 * static_cast<double>(ns.size())))];
  state.counters["max_ns"] = ns.back();
  state.counters["calls"] = static_cast<double>(calls);
  state.SetItemsProcessed(state.iterations() * calls);
}

void BM_clock_overhead(benchmark::State& state) {
  Latency(state, Calls(1000000), [](long) {});
}

// The runtime's table call or its pseudoinverse call on the fixture's tau path.
using RuntimeCall = thrustlut::AllocStatus (*)(thrustlut::Allocator&, const double*, thrustlut::ThrusterCommand*);
thrustlut::AllocStatus CallLut(thrustlut::Allocator& a, const double* tau, thrustlut::ThrusterCommand* cmd) {
  return a.Allocate(tau, cmd);
}
thrustlut::AllocStatus CallPinv(thrustlut::Allocator& a, const double* tau, thrustlut::ThrusterCommand* cmd) {
  return a.AllocatePinv(tau, cmd);
}
constexpr RuntimeCall kLut = &CallLut;
constexpr RuntimeCall kPinv = &CallPinv;

// Throughput: Google Benchmark's mean time per call, no per-call clock (the ratios use these).
void RuntimeThroughput(benchmark::State& state, const Fixture& f, RuntimeCall call) {
  thrustlut::Allocator a(f.view);
  const Trajectory path(f.amplitude);
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  long k = 0;
  for (auto _ : state) {
    call(a, path.at(k++), cmd);
    benchmark::DoNotOptimize(cmd);
    benchmark::ClobberMemory();
  }
}

void RuntimeLatency(benchmark::State& state, const Fixture& f, RuntimeCall call) {
  thrustlut::Allocator a(f.view);
  const Trajectory path(f.amplitude);
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  Latency(state, Calls(1000000), [&](long k) {
    call(a, path.at(k), cmd);
    benchmark::DoNotOptimize(cmd);
  });
}

// Exact online QP by the generator's own active-set code, warm-started from the previous call's
// active set, then the same command conversion.
void ActiveSetBench(benchmark::State& state, const Fixture& f, long calls = 1000000) {
  thrustlut::NodeSolver solver(*f.model, thrustlut::SolverKind::kActiveSet, f.layout.saturation);
  thrustlut::Allocator a(f.view);
  const Trajectory path(f.amplitude);
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  thrustlut::qp::ActiveSet active;
  Latency(state, Calls(calls), [&](long k) {
    const double* tau = path.at(k);
    const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
    const thrustlut::NodeSolution s = solver.SolveWarm(tv, &active, 1);
    active = s.active;
    double t[2 * thrustlut::kMaxThrusters];
    Eigen::Map<Eigen::VectorXd>(t, 2 * f.view.thrusters()) = f.model->Thrust(s.target, Eigen::VectorXd(s.c));
    a.ConvertThrust(t, true, cmd);
    benchmark::DoNotOptimize(cmd);
  });
}

void SolverBench(benchmark::State& state, const Fixture& f, thrustlut::SolverKind kind, long calls) {
  thrustlut::NodeSolver solver(*f.model, kind, f.layout.saturation);
  thrustlut::Allocator a(f.view);
  const Trajectory path(f.amplitude);
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  Latency(state, Calls(calls), [&](long k) {
    const double* tau = path.at(k * 37);  // spread the few calls over the path
    const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
    const thrustlut::NodeSolution s = solver.Solve(tv);
    double t[2 * thrustlut::kMaxThrusters];
    Eigen::Map<Eigen::VectorXd>(t, 2 * f.view.thrusters()) = f.model->Thrust(s.target, Eigen::VectorXd(s.c));
    a.ConvertThrust(t, true, cmd);
    benchmark::DoNotOptimize(cmd);
  });
}

void BM_lut_paper(benchmark::State& s) { RuntimeThroughput(s, Paper(), kLut); }
void BM_pinv_paper(benchmark::State& s) { RuntimeThroughput(s, Paper(), kPinv); }
void BM_lut_hexa(benchmark::State& s) { RuntimeThroughput(s, Hexa(), kLut); }
void BM_pinv_hexa(benchmark::State& s) { RuntimeThroughput(s, Hexa(), kPinv); }
void BM_lut_paper_latency(benchmark::State& s) { RuntimeLatency(s, Paper(), kLut); }
void BM_pinv_paper_latency(benchmark::State& s) { RuntimeLatency(s, Paper(), kPinv); }
void BM_activeset_paper_latency(benchmark::State& s) { ActiveSetBench(s, Paper()); }
void BM_nlopt_paper_latency(benchmark::State& s) { SolverBench(s, Paper(), thrustlut::SolverKind::kNlopt, 200000); }
void BM_ipopt_paper_latency(benchmark::State& s) { SolverBench(s, Paper(), thrustlut::SolverKind::kIpopt, 2000); }
void BM_lut_hexa_latency(benchmark::State& s) { RuntimeLatency(s, Hexa(), kLut); }
void BM_pinv_hexa_latency(benchmark::State& s) { RuntimeLatency(s, Hexa(), kPinv); }
void BM_activeset_hexa_latency(benchmark::State& s) { ActiveSetBench(s, Hexa()); }
void BM_lut_paper_limited(benchmark::State& s) { RuntimeThroughput(s, PaperLimited(), kLut); }
void BM_shells_paper(benchmark::State& s) { RuntimeThroughput(s, PaperShells(), kLut); }
void BM_shells_paper_latency(benchmark::State& s) { RuntimeLatency(s, PaperShells(), kLut); }
void BM_lut_hexa_limited(benchmark::State& s) { RuntimeThroughput(s, HexaLimited(), kLut); }
void BM_lut_paper_limited_latency(benchmark::State& s) { RuntimeLatency(s, PaperLimited(), kLut); }
// The exact online QP with the thrust polygons' rows (and the saturation policy's bisection when
// the path leaves the attainable set): its cost grows with the rows, the table's does not.
void BM_activeset_paper_limited_latency(benchmark::State& s) { ActiveSetBench(s, PaperLimited(), 20000); }
void BM_activeset_hexa_limited_latency(benchmark::State& s) { ActiveSetBench(s, HexaLimited(), 20000); }

// The refit MSS OSV (forbidden zones, docs/allocation.md#combinations), kN: a Lissajous path of
// 0.6 x the attainable box per axis (mostly inside capacity, some of it saturated).
struct OsvPath {
  OsvPath() {
    namespace t = thrustlut::tables::mss_osv_refit;
    const thrustlut::TableData& d = t::kTables[0];
    const double box[3] = {std::max(-d.axis_x[0], d.axis_x[1]), std::max(-d.axis_y[0], d.axis_y[1]),
                           std::max(-d.axis_n[0], d.axis_n[1])};
    const Trajectory unit(0.6);
    for (int k = 0; k < 4096; ++k) {
      const double* u = unit.at(k);
      tau.push_back({u[0] * box[0], u[1] * box[1], u[2] * box[2]});
    }
  }
  const double* at(long k) const { return tau[static_cast<size_t>(k & 4095)].data(); }
  std::vector<std::array<double, 3>> tau;
};

// Throughput on the OSV path of one call `call(k, tau, cmd)`.
template <typename Call>
void OsvThroughput(benchmark::State& state, Call call) {
  const OsvPath path;
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  long k = 0;
  for (auto _ : state) {
    call(path.at(k++), cmd);
    benchmark::DoNotOptimize(cmd);
    benchmark::ClobberMemory();
  }
}
// The set: one lookup per retained combination (4), the choice with hysteresis, one conversion.
void BM_lut_osv(benchmark::State& state) {
  thrustlut::CombinationAllocator a(thrustlut::tables::mss_osv_refit::kSet);
  OsvThroughput(state, [&](const double* tau, thrustlut::ThrusterCommand* cmd) { a.Allocate(tau, cmd); });
}
// One convex table of the same layout (the set's first combination) alone: the factor's base.
void BM_lut_osv_convex(benchmark::State& state) {
  const thrustlut::TableView view = thrustlut::TableView::Create(thrustlut::tables::mss_osv_refit::kTables[0]);
  thrustlut::Allocator a(view);
  OsvThroughput(state, [&](const double* tau, thrustlut::ThrusterCommand* cmd) { a.Allocate(tau, cmd); });
}
void BM_pinv_osv(benchmark::State& state) {
  thrustlut::CombinationAllocator a(thrustlut::tables::mss_osv_refit::kSet);
  OsvThroughput(state, [&](const double* tau, thrustlut::ThrusterCommand* cmd) { a.AllocatePinv(tau, cmd); });
}
// The exact online enumeration (thrustlut::ExactEnumeration): the exact active-set method on every
// combination, warm-started from its previous active set, the set's choice, and the conversion.
void BM_activeset_osv(benchmark::State& state) {
  const thrustlut::Layout layout = thrustlut::LoadLayout(THRUSTLUT_SOURCE_DIR "/tables/layouts/mss-osv-refit.yaml");
  thrustlut::CombinationAllocator a(thrustlut::tables::mss_osv_refit::kSet);
  const thrustlut::TableView& v = a.table_allocator(0).view();
  const double inv[3] = {v.inv_scale(0), v.inv_scale(1), v.inv_scale(2)};
  thrustlut::ExactEnumeration exact(layout, inv);
  OsvThroughput(state, [&](const double* tau, thrustlut::ThrusterCommand* cmd) {
    const thrustlut::ExactEnumeration::Answer best = exact.Solve(tau);
    if (best.combination >= 0) a.ConvertOwn(best.own.data(), cmd);
  });
}

// One 60 s DP run (case 2) per iteration; counter realtime_factor = simulated / wall seconds.
void DpBench(benchmark::State& state, const char* allocator) {
  thrustlut::sim::DpPlant plant;
  plant.layout = thrustlut::sim::BuiltinLayout();
  plant.table = thrustlut::TableView::Create(thrustlut::sim::BuiltinTable());
  const thrustlut::sim::DpCase c = thrustlut::sim::PaperCase(2);
  double seconds = 0.0;
  for (auto _ : state) {
    auto a = thrustlut::sim::MakeAllocator(allocator, plant);
    const auto t0 = Clock::now();
    const auto r = thrustlut::sim::RunDp(plant, *a, c.options);
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    benchmark::DoNotOptimize(r.metrics.rms_error[0]);
  }
  state.counters["realtime_factor"] = c.options.duration * static_cast<double>(state.iterations()) / seconds;
}
// One 250 s run of MSS's SIMosv scenario on its OSV (docs/vessels.md) per iteration, the table
// generated once in memory; counter realtime_factor = simulated / wall seconds (issue 21: >= 1000).
void BM_vessel_simosv_lut(benchmark::State& state) {
  static const thrustlut::sim::Vessel vessel = thrustlut::sim::LoadVessel(THRUSTLUT_SOURCE_DIR "/sim/vessels/mss-osv.yaml");
  static const thrustlut::sim::Scenario scenario = thrustlut::sim::LoadScenario(THRUSTLUT_SOURCE_DIR "/sim/scenarios/simosv.yaml");
  static const std::unique_ptr<thrustlut::sim::GeneratedPlant> plant = thrustlut::sim::GeneratePlant(vessel.layout, 2);
  double seconds = 0.0;
  for (auto _ : state) {
    auto a = thrustlut::sim::MakeVesselAllocator("lut", plant->plant, vessel, scenario.control_dt);
    const auto t0 = Clock::now();
    const auto r = thrustlut::sim::RunVesselDp(vessel, scenario, plant->plant, *a);
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    benchmark::DoNotOptimize(r.metrics.dp.rms_error[0]);
  }
  state.counters["realtime_factor"] = scenario.duration * static_cast<double>(state.iterations()) / seconds;
}
// The whole capability analysis (docs/capability.md): 36 headings, intact and every single group
// failure, 0.1 m/s resolution, on the OSV example (4 thrusters, 3 groups, wave drift: scan and
// bisection) and on the six-thruster MSS supply vessel (6 groups, pure bisection). Issue 22: < 2 s.
void CapabilityBench(benchmark::State& state, const char* layout_file, const char* environment_file) {
  const thrustlut::Layout layout = thrustlut::LoadLayout(std::string(THRUSTLUT_SOURCE_DIR "/tables/layouts/") + layout_file);
  const thrustlut::capability::CapabilityEnvironment env = thrustlut::capability::LoadCapabilityEnvironment(
      std::string(THRUSTLUT_SOURCE_DIR "/capability/environments/") + environment_file);
  long solves = 0;
  for (auto _ : state) {
    const thrustlut::capability::CapabilityResult r = thrustlut::capability::Analyse(layout, env);
    solves = r.lp_solves;
    benchmark::DoNotOptimize(r.wcsf.data());
  }
  state.counters["lp_solves"] = static_cast<double>(solves);
}
void BM_capability_osv(benchmark::State& s) { CapabilityBench(s, "mss-osv-360.yaml", "osv-dnv-level1.yaml"); }
void BM_capability_supply6(benchmark::State& s) { CapabilityBench(s, "mss-supply.yaml", "supply-dnv-level1.yaml"); }
// The OSV's failure set on capacity shells (its layout without the grid: the default for a fully
// limited layout), generated once (about a second, one process).
const thrustlut::FailureSet& OsvShellFailureSet() {
  static const thrustlut::FailureSet set = [] {
    std::ifstream in(THRUSTLUT_SOURCE_DIR "/tables/layouts/mss-osv-360.yaml");
    std::stringstream text;
    text << in.rdbuf();
    const std::string all = text.str();
    thrustlut::BuildOptions options;
    options.jobs = 1;
    return thrustlut::BuildFailureSet(thrustlut::ParseLayout(all.substr(0, all.find("\ngrid:")) + "\n", "mss-osv-360.yaml"),
                                      options, nullptr);
  }();
  return set;
}

// The runtime's consequence analysis on the OSV's failure set (docs/capability.md#consequence-analysis):
// one table lookup per configuration (4) for demands on a ring, against one intact allocation.
// `shells`: the set on capacity shells, where the analysis needs one face search per configuration
// and no blend.
void ConsequenceBench(benchmark::State& state, bool consequence, bool shells = false) {
  static const thrustlut::FailureSet box_set = thrustlut::LoadFailureSet(THRUSTLUT_BENCH_OSV_FAILURES_H5);
  const thrustlut::FailureSet& set = shells ? OsvShellFailureSet() : box_set;
  const std::unique_ptr<thrustlut::FailureSetRuntime> rt = set.Runtime();
  thrustlut::ConfigurationAllocator alloc(rt->data);
  std::vector<std::array<double, 3>> demands;
  for (int k = 0; k < 64; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / 64.0;
    demands.push_back({400.0 * std::cos(a), 300.0 * std::sin(a), 8000.0 * std::sin(2.0 * a)});
  }
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  size_t next = 0;
  for (auto _ : state) {
    const std::array<double, 3>& tau = demands[next++ & 63];
    if (consequence) {
      benchmark::DoNotOptimize(alloc.Analyse(tau.data()).lost);
    } else {
      benchmark::DoNotOptimize(alloc.Allocate(tau.data(), cmd));
    }
  }
}
// The refit OSV's failure set of combination sets (forbidden zones): 5 configurations, 16 shell
// tables; the analysis looks every table up, the allocation every table of the active set (4).
void RefitConsequenceBench(benchmark::State& state, bool consequence) {
  static const thrustlut::FailureSet set = thrustlut::LoadFailureSet(THRUSTLUT_BENCH_REFIT_FAILURES_H5);
  const std::unique_ptr<thrustlut::FailureSetRuntime> rt = set.Runtime();
  auto alloc = std::make_unique<thrustlut::CombinationConfigurationAllocator>(rt->set_data);
  std::vector<std::array<double, 3>> demands;
  for (int k = 0; k < 64; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / 64.0;
    demands.push_back({400.0 * std::cos(a), 300.0 * std::sin(a), 8000.0 * std::sin(2.0 * a)});
  }
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  size_t next = 0;
  for (auto _ : state) {
    const std::array<double, 3>& tau = demands[next++ & 63];
    if (consequence) {
      benchmark::DoNotOptimize(alloc->Analyse(tau.data()).lost);
    } else {
      benchmark::DoNotOptimize(alloc->Allocate(tau.data(), cmd));
    }
  }
}
void BM_consequence_osv_refit(benchmark::State& s) { RefitConsequenceBench(s, true); }
void BM_lut_osv_refit_failure_set(benchmark::State& s) { RefitConsequenceBench(s, false); }
void BM_consequence_osv(benchmark::State& s) { ConsequenceBench(s, true); }
void BM_lut_osv_failure_set(benchmark::State& s) { ConsequenceBench(s, false); }
void BM_consequence_osv_shells(benchmark::State& s) { ConsequenceBench(s, true, true); }
void BM_lut_osv_shells_failure_set(benchmark::State& s) { ConsequenceBench(s, false, true); }
void BM_dp_case2_lut(benchmark::State& s) { DpBench(s, "lut"); }
void BM_dp_case2_qp(benchmark::State& s) { DpBench(s, "qp"); }
void BM_dp_case1_pinv(benchmark::State& s) { DpBench(s, "pinv"); }

// One saturated demand's target (docs/allocation.md#saturation): the factor by one LP plus one
// certified QP (what generate does), against the exact bisection's ~45 QP decisions. Demands on a
// ring 3x beyond the six-unit layout's box, one after another as along a slice (the LP warm-starts).
void SaturateBench(benchmark::State& state, bool lp) {
  const thrustlut::AllocationModel& model = *HexaLimited().model;
  thrustlut::FactorLp factor_lp(model);
  std::vector<Eigen::Vector3d> demands;
  for (int k = 0; k < 64; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / 64.0;
    demands.emplace_back(9.0 * std::cos(a), 12.0 * std::sin(a), 3.0 * std::sin(3.0 * a));
  }
  size_t next = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& tau = demands[next++ % demands.size()];
    const thrustlut::SaturationResult r =
        lp ? thrustlut::Saturate(model, tau, thrustlut::SaturationPolicy::kDirection, &factor_lp)
           : thrustlut::SaturateByBisection(model, tau, thrustlut::SaturationPolicy::kDirection);
    benchmark::DoNotOptimize(r.scale);
  }
}
void BM_saturate_lp_hexa(benchmark::State& s) { SaturateBench(s, true); }
void BM_saturate_bisection_hexa(benchmark::State& s) { SaturateBench(s, false); }

// Table generation of the paper layout at 33^3 with continuation (the default), both cores.
void BM_generate_paper_33_continuation(benchmark::State& state) {
  thrustlut::Layout layout = Paper().layout;
  layout.grid.X = {-1.0, 1.0, g_quick ? 9 : 33};
  layout.grid.Y = layout.grid.X;
  layout.grid.N = layout.grid.X;
  thrustlut::BuildOptions options;
  options.jobs = static_cast<int>(state.range(0));
  long nodes = 0;
  for (auto _ : state) {
    thrustlut::BuildStats stats;
    const thrustlut::Table table = thrustlut::BuildTable(layout, options, &stats);
    nodes += stats.nodes;
    benchmark::DoNotOptimize(table.T.data());
  }
  state.SetItemsProcessed(nodes);
}

}  // namespace

BENCHMARK(BM_clock_overhead)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_lut_paper_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_pinv_paper_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_activeset_paper_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_nlopt_paper_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ipopt_paper_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_lut_hexa_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_pinv_hexa_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_activeset_hexa_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_lut_paper_limited_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_shells_paper_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_activeset_paper_limited_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_activeset_hexa_limited_latency)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_activeset_osv)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_saturate_lp_hexa)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_saturate_bisection_hexa)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_dp_case2_lut)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_vessel_simosv_lut)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_capability_osv)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_capability_supply6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_consequence_osv);
BENCHMARK(BM_lut_osv_failure_set);
BENCHMARK(BM_consequence_osv_shells);
BENCHMARK(BM_lut_osv_shells_failure_set);
BENCHMARK(BM_consequence_osv_refit);
BENCHMARK(BM_lut_osv_refit_failure_set);
BENCHMARK(BM_dp_case2_qp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_dp_case1_pinv)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_generate_paper_33_continuation)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      g_quick = true;
    } else {
      args.push_back(argv[i]);
    }
  }
  // Registered here, after --quick is known (a fixed count makes instruction counts comparable).
  for (auto [name, fn] : {std::pair{"BM_lut_paper", BM_lut_paper}, std::pair{"BM_pinv_paper", BM_pinv_paper},
                          std::pair{"BM_lut_hexa", BM_lut_hexa}, std::pair{"BM_pinv_hexa", BM_pinv_hexa},
                          std::pair{"BM_lut_paper_limited", BM_lut_paper_limited},
                          std::pair{"BM_lut_hexa_limited", BM_lut_hexa_limited},
                          std::pair{"BM_shells_paper", BM_shells_paper}, std::pair{"BM_lut_osv", BM_lut_osv},
                          std::pair{"BM_lut_osv_convex", BM_lut_osv_convex}, std::pair{"BM_pinv_osv", BM_pinv_osv}}) {
    auto* b = benchmark::RegisterBenchmark(name, fn);
    if (g_quick) b->Iterations(1000);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
