// thrustlut simulate dp: the paper's DP cases 1-4 (issue 4) and the saturating case 5 (issue 9 §6).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "thrustlut/failure_set_builder.hpp"
#include "thrustlut/sim/vessel_dp.hpp"
#include "thrustlut/atomic_file.hpp"
#include "thrustlut/sim/builtin_table.hpp"
#include "thrustlut/sim/dp.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::cli {
namespace {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

struct DpCli {
  int case_id = 0;  // 0: not given (case 2)
  bool all = false;
  std::string allocator;
  std::string table;
  TableLoadFlags load;  // --max-table-bytes, --untrusted
  std::string layout;
  std::string noise;
  std::string filter;
  // Numeric overrides: NaN means "not given"; CLI11 refuses "nan" as a value (NumberCheck below).
  double azimuth_omega = kUnset;
  double duration = kUnset;
  double control_dt = kUnset;
  double plant_dt = kUnset;
  double filter_time_constant = kUnset;
  double max_thrust = kUnset;
  double reference_scale = kUnset;
  double bias = kUnset;
  double bias_fade = kUnset;
  std::string saturation;
  int grid_points = 0;  // 0: not given (kLimitedGridPoints)
  int jobs = 0;

  std::vector<double> dead_zone;
  bool no_rotation = false;
  std::string out;
  bool quiet = false;
  std::string vessel, scenario, anti_windup;  // --vessel mode (docs/vessels.md)
  long long seed = -1;                        // --vessel: -1 = the scenario's
  double hysteresis = kUnset;                 // --vessel with a combination set
  bool no_hysteresis = false;
  std::string fail;                           // --vessel: GROUP@T
  double detect_delay = -1.0;                 // --vessel: s (< 0: the scenario's)
  bool no_switch = false;                     // --vessel: lut keeps the intact table
};

// The table and layout a run uses, kept alive for the views.
struct Source {
  Table table;  // when loaded or generated
  sim::DpPlant plant;
  std::string description;
};

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Thrust limits (issue 9 §6): --max-thrust, or case 5's default, on the layout in use; the table
// is then generated in memory with the attainable set's bounding box as its grid box.
std::unique_ptr<Source> ResolveLimited(const DpCli& o, bool case5) {
  const bool given = !std::isnan(o.max_thrust) || !o.saturation.empty() || o.grid_points != 0;
  if (!o.table.empty()) {
    if (given) {
      throw InputError("--max-thrust, --saturation and --grid-points generate a table in memory: leave out --table = '" +
                       o.table + "'");
    }
    return nullptr;
  }
  Layout base = o.layout.empty() ? sim::BuiltinLayout() : LoadLayout(o.layout);
  const std::string from = o.layout.empty() ? "the paper layout kajiwara2009" : o.layout;
  double limit = o.max_thrust;
  if (std::isnan(limit) && case5 && !base.limited()) limit = sim::kCase5MaxThrust;
  SaturationPolicy policy = base.saturation;
  if (!o.saturation.empty()) policy = o.saturation == "yaw-first" ? SaturationPolicy::kYawFirst : SaturationPolicy::kDirection;
  Layout layout;
  std::string what;
  if (!std::isnan(limit)) {
    layout = sim::LimitedLayout(base, limit, o.grid_points == 0 ? sim::kLimitedGridPoints : o.grid_points, policy);
    what = "max_thrust " + Num(limit) + " on every thruster, ";
  } else if (base.limited()) {
    if (o.grid_points != 0) throw InputError("--grid-points needs --max-thrust (the layout's own grid is used otherwise)");
    layout = base;
    layout.saturation = policy;
  } else {
    if (given) {
      throw InputError(std::string(o.grid_points != 0 ? "--grid-points" : "--saturation") + " needs thrust limits: give --max-thrust or a layout with max_thrust");
    }
    return nullptr;
  }
  if (!o.quiet) std::cerr << "simulate dp: generating the limited table of " << from << " in memory\n";
  std::unique_ptr<sim::GeneratedPlant> g = sim::GeneratePlant(layout, o.jobs);
  auto src = std::make_unique<Source>();
  src->table = std::move(g->table);
  src->plant.layout = src->table.layout;
  const Grid& grid = src->plant.layout.grid;
  src->description = "table generated from " + from + " (" + what + "saturation " + ToString(layout.saturation) + ", " +
                     std::to_string(grid.X.points) + "x" + std::to_string(grid.Y.points) + "x" +
                     std::to_string(grid.N.points) + " nodes, box X +-" + Num(grid.X.max) + ", Y +-" + Num(grid.Y.max) +
                     ", N +-" + Num(grid.N.max) + ")";
  TableCheck check;
  src->plant.table = TableView::Create(src->table.Data(), &check);
  if (!check.ok()) throw InputError(src->description + ": " + check.field + ": " + ToString(check.error));
  return src;
}

std::unique_ptr<Source> ResolveTable(const DpCli& o, bool case5) {
  if (std::unique_ptr<Source> limited = ResolveLimited(o, case5)) return limited;
  auto src = std::make_unique<Source>();
  if (!o.table.empty()) {
    src->table = LoadTable(o.table, TableLoadOptions(o.load));
    if (!o.layout.empty()) {
      const Layout layout = LoadLayout(o.layout);
      const std::string hash = LayoutSha256(layout);
      if (hash != src->table.layout_sha256) {
        throw InputError("--table = '" + o.table + "' was made for layout '" + src->table.layout.name + "' (sha256 " +
                         src->table.layout_sha256 + ") but --layout = '" + o.layout + "' hashes to " + hash +
                         ": a table is only valid for the layout it was generated from");
      }
    }
    src->plant.layout = src->table.layout;
    src->description = "table " + o.table;
    if (case5 && !src->plant.layout.limited()) {
      throw InputError("--case 5 needs thrust limits: --table = '" + o.table +
                       "' was made for a layout without max_thrust (leave out --table to generate one)");
    }
  } else if (!o.layout.empty()) {
    const Layout layout = LoadLayout(o.layout);
    if (!o.quiet) std::cerr << "simulate dp: generating the table of " << o.layout << " (use --table to reuse one)\n";
    BuildOptions b;
    b.jobs = o.jobs;
    src->table = BuildTable(layout, b, nullptr);
    src->plant.layout = layout;
    src->description = "table generated from " + o.layout;
  } else {
    src->plant.layout = sim::BuiltinLayout();
    TableCheck check;
    src->plant.table = TableView::Create(sim::BuiltinTable(), &check);
    if (!check.ok()) throw std::runtime_error("built-in table invalid: " + std::string(ToString(check.error)));
    src->description = "built-in table kajiwara2009 (sha256 " + std::string(sim::BuiltinLayoutSha256()) + ")";
    return src;
  }
  TableCheck check;
  src->plant.table = TableView::Create(src->table.Data(), &check);
  if (!check.ok()) throw InputError(src->description + ": " + check.field + ": " + ToString(check.error));
  return src;
}

sim::DpCase CaseFor(const DpCli& o, int case_id) {
  sim::DpCase c = sim::PaperCase(case_id);
  sim::DpOptions& p = c.options;
  if (!o.allocator.empty()) c.allocator = o.allocator;
  if (!o.noise.empty()) p.noise = o.noise == "on";
  if (!o.filter.empty()) p.force_filter = o.filter == "on";
  if (!std::isnan(o.azimuth_omega)) p.azimuth_omega = o.azimuth_omega;
  if (!std::isnan(o.duration)) p.duration = o.duration;
  if (!std::isnan(o.control_dt)) p.control_dt = o.control_dt;
  if (!std::isnan(o.plant_dt)) p.plant_dt = o.plant_dt;
  if (!std::isnan(o.filter_time_constant)) p.filter_time_constant = o.filter_time_constant;
  if (!std::isnan(o.reference_scale)) p.reference_scale = o.reference_scale;
  if (!o.dead_zone.empty()) {
    for (int a = 0; a < 3; ++a) p.dead_zone[a] = o.dead_zone[static_cast<size_t>(a)];
  }
  if (o.no_rotation) p.rotate_to_body = false;
  std::string why;
  if (!p.IsValid(&why)) throw InputError(why);
  return c;
}

std::string Row(const sim::DpMetrics& m) {
  double travel = 0.0;
  long reversals = 0;
  double nmax = 0.0;
  double nint = 0.0;
  for (double v : m.azimuth_travel) travel += v;
  for (long v : m.swing_reversals) reversals += v;
  for (double v : m.max_shaft_speed) nmax = std::max(nmax, v);
  for (double v : m.shaft_speed_integral) nint += v;
  char buf[320];
  std::snprintf(buf, sizeof buf, "%4d  %-5s %-5s  %8.4f %8.4f %8.4f  %8.2f %6ld  %9.4f %9.4f  %6.3f %8.2f  %6.2f %8.4f  %s\n",
                m.case_id, m.allocator.c_str(), m.noise ? "on" : "off", m.rms_error[0], m.rms_error[1], m.rms_error[2],
                travel, reversals, m.max_angle_excess_commanded, m.max_angle_excess_actual, nmax, nint,
                m.time_saturated, m.psi_error_rms_while_saturated, m.diverged ? "DIVERGED" : "ok");
  return buf;
}

const char* kHeader =
    "case  alloc noise     rms x    rms y  rms psi    travel  revs.  excess-cmd excess-act  max n   int n    sat  psi-sat  run\n"
    "                        [m]      [m]    [rad]     [rad]            [rad]      [rad]                     [s]    [rad]\n";

// --vessel: the vessel file's loop (cli/simulate_vessel.cpp); the paper cases' options do not apply.
void RunVesselCli(const DpCli& o, const CLI::App& sub) {
  for (const char* name : {"--case", "--all", "--noise", "--filter", "--azimuth-omega", "--control-dt", "--plant-dt",
                           "--filter-time-constant", "--dead-zone", "--max-thrust", "--reference-scale", "--bias", "--bias-fade",
                           "--saturation", "--grid-points", "--no-frame-rotation"}) {
    if (sub.count(name) > 0) {
      throw InputError(std::string(name) + " is an option of the paper's cases: with --vessel the vessel, layout and scenario files say it");
    }
  }
  VesselRunOptions v;
  v.vessel = o.vessel;
  v.scenario = o.scenario;
  if (!o.allocator.empty()) v.allocator = o.allocator;
  v.table = o.table;
  v.load = o.load;
  v.out = o.out;
  v.duration = std::isnan(o.duration) ? 0.0 : o.duration;
  v.anti_windup = o.anti_windup;
  v.seed = o.seed;
  v.layout = o.layout;
  if (o.no_hysteresis && !std::isnan(o.hysteresis)) throw InputError("--hysteresis and --no-hysteresis exclude each other");
  if (!std::isnan(o.hysteresis)) v.hysteresis = o.hysteresis;
  if (o.no_hysteresis) v.hysteresis = 0.0;
  v.jobs = o.jobs;
  v.quiet = o.quiet;
  v.fail = o.fail;
  v.detect_delay = o.detect_delay;
  v.no_switch = o.no_switch;
  RunVesselSimulation(v);
}

void RunDpCli(const DpCli& o) {
  if (o.vessel.empty() && (!o.scenario.empty() || !o.anti_windup.empty() || o.seed >= 0 || !std::isnan(o.hysteresis) ||
                           o.no_hysteresis)) {
    throw InputError(std::string(!o.scenario.empty()        ? "--scenario"
                                 : !o.anti_windup.empty()   ? "--anti-windup"
                                 : o.seed >= 0              ? "--seed"
                                 : o.no_hysteresis          ? "--no-hysteresis"
                                                            : "--hysteresis") +
                     " needs --vessel");
  }
  if (o.all && o.case_id != 0) throw InputError("--case and --all exclude each other");
  if (o.all && !o.allocator.empty()) throw InputError("--allocator cannot be combined with --all (each case has its own)");
  // Options first (cheap checks before loading tables).
  std::vector<int> cases;
  if (o.all) {
    cases = {1, 2, 3, 4};
  } else {
    cases = {o.case_id == 0 ? 2 : o.case_id};
  }
  std::vector<sim::DpCase> runs;
  for (int c : cases) runs.push_back(CaseFor(o, c));
  // A failure (docs/capability.md#failure-in-the-loop): the same in every case run.
  if ((o.detect_delay >= 0.0 || o.no_switch) && o.fail.empty()) {
    throw InputError(std::string(o.no_switch ? "--no-switch" : "--detect-delay") + ": no failure (give --fail GROUP@T)");
  }
  for (sim::DpCase& run : runs) {
    if (o.fail.empty()) break;
    ParseFailOption(o.fail, run.options.duration, &run.options.failure.group, &run.options.failure.t);
    if (o.detect_delay >= 0.0) run.options.failure.detect_delay = o.detect_delay;
  }
  if (!o.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) throw InputError("--out = '" + o.out + "': cannot create the folder: " + ec.message());
    RequireWritableFolder(o.out + "/metrics.json", "--out");
  }
  const bool case5 = std::find(cases.begin(), cases.end(), 5) != cases.end();
  const std::unique_ptr<Source> src = ResolveTable(o, case5);
  if (src->plant.layout.typed()) {
    // The DP plant models every unit as an azimuth (shaft and swing dynamics); tunnels (signed
    // thrust, reverse efficiency), fixed and 360-degree units have no plant model here (the vessel
    // simulation, --vessel, has).
    throw InputError(src->description + ": layout '" + src->plant.layout.name +
                     "' has thrusters of type tunnel, fixed or azimuth-360, which the paper's plant does not model "
                     "(simulate dp --vessel does; thrustlut allocate gives their commands)");
  }
  if (!std::isnan(o.bias) || !std::isnan(o.bias_fade)) {
    AllocatorOptions lut;
    if (!std::isnan(o.bias)) lut.bias = o.bias;
    if (!std::isnan(o.bias_fade)) lut.bias_fade = o.bias_fade;
    const char* why = "";
    if (!lut.IsValidFor(src->plant.table, &why)) {
      throw InputError(std::string(!std::isnan(o.bias) ? "--bias" : "--bias-fade") + ": " + why + " (" +
                       src->description + " has objective " + ToString(src->plant.layout.objective.kind) +
                       (src->plant.layout.limited() ? ", with thrust limits" : "") + ")");
    }
    src->plant.lut_options = lut;
    src->description += std::string(", bias ") + Num(!std::isnan(o.bias) ? o.bias : src->plant.table.data().bias_level) +
                        (!std::isnan(o.bias_fade) ? ", fading to 0 at cube norm " + Num(o.bias_fade) : "");
  }

  nlohmann::ordered_json summary;
  summary["cases"] = nlohmann::ordered_json::array();
  std::ostringstream table;
  table << kHeader;
  // With a failure, lut and pinv run on the failure set of the table's layout (the intact table,
  // then the table or the pseudoinverse of the thrusters left); qp keeps commanding the dead units.
  FailureSet failures;
  std::unique_ptr<FailureSetRuntime> failure_runtime;
  if (!o.fail.empty()) {
    BuildOptions b;
    b.jobs = o.jobs;
    if (!o.quiet) std::cerr << "simulate dp: generating the failure tables of " << src->plant.layout.name << " in memory\n";
    failures = BuildFailureSet(src->plant.layout, b, nullptr);
    failure_runtime = failures.Runtime();
    src->description += ", failure of " + o.fail.substr(0, o.fail.rfind('@')) + " at " + o.fail.substr(o.fail.rfind('@') + 1) + " s";
  }
  for (const sim::DpCase& run : runs) {
    const bool on_set = !o.fail.empty() && (run.allocator == "lut" || run.allocator == "pinv");
    if (o.no_switch && run.allocator != "lut") throw InputError("--no-switch: applies to --allocator lut only");
    const std::unique_ptr<sim::DpAllocator> allocator =
        on_set ? sim::MakeFailureAllocator(failures, failure_runtime->data, !o.no_switch, run.allocator == "pinv")
               : sim::MakeAllocator(run.allocator, src->plant);
    const sim::DpResult result = sim::RunDp(src->plant, *allocator, run.options);
    const std::string metrics = sim::MetricsJson(result.metrics);
    summary["cases"].push_back(nlohmann::ordered_json::parse(metrics));
    table << Row(result.metrics);
    if (!result.metrics.failure.group.empty()) table << FailureLine(result.metrics.failure);
    if (!o.out.empty()) {
      const std::string dir = o.all ? o.out + "/case" + std::to_string(run.options.case_id) : o.out;
      std::filesystem::create_directories(dir);
      const int n = static_cast<int>(src->plant.layout.thrusters.size());
      WriteFileAtomically(dir + "/timeseries.csv", sim::TimeseriesCsv(result, n));
      WriteFileAtomically(dir + "/metrics.json", metrics + "\n");
    }
  }
  if (o.all && !o.out.empty()) WriteFileAtomically(o.out + "/summary.json", summary.dump(2) + "\n");
  if (!o.quiet) {
    std::cout << "thrustlut simulate dp: " << src->description << ", " << src->plant.layout.thrusters.size()
              << " thrusters\n"
              << table.str();
    if (!o.out.empty()) std::cout << "wrote " << o.out << "\n";
  }
}

}  // namespace

void AddSimulateDpCommand(CLI::App& simulate, Status* /*status*/) {
  auto o = std::make_shared<DpCli>();
  const CLI::Validator kFinite(
      [](std::string& v) {
        const double x = std::strtod(v.c_str(), nullptr);
        return std::isfinite(x) ? std::string() : std::string("must be a finite number");
      },
      "FINITE");
  CLI::App* sub = simulate.add_subcommand("dp", "DP vessel closed loop: the paper's cases 1-4 (paper 001 §3), 5 saturation");
  sub->add_option("--case", o->case_id,
                  "Paper case: 1 pinv, 2 table, 3 table + sensor signal, 4 + filter/dead zone, 5 references x4 with "
                  "max_thrust 0.5 (default 2)")
      ->check(CLI::Range(1, 5));
  sub->add_flag("--all", o->all, "Run cases 1-4 (with --out: DIR/case1..case4 and DIR/summary.json)");
  sub->add_option("--allocator", o->allocator, "Override the case's allocator")->check(CLI::IsMember({"pinv", "lut", "qp"}));
  sub->add_option("--table", o->table, "HDF5 table (default: the built-in paper table)");
  AddTableLoadOptions(sub, &o->load);
  sub->add_option("--layout", o->layout,
                  "Layout YAML: checked against --table, or a table is generated from it; with --vessel it replaces the "
                  "vessel's layout (same thruster names)");
  sub->add_option("--noise", o->noise, "Sensor signal on the measurements (default: on for cases 3, 4)")
      ->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--filter", o->filter, "Low-pass + dead zone on the control force (default: on for case 4)")
      ->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--azimuth-omega", o->azimuth_omega, "Azimuth servo natural frequency, rad/s (default 10; the paper prints 0.1)")
      ->check(kFinite);
  sub->add_option("--duration", o->duration, "Simulated time, s (default 60; with --vessel the scenario's, and events after it do not happen)")
      ->check(kFinite);
  sub->add_option("--control-dt", o->control_dt, "Controller and allocation step, s (default 0.01)")
      ->check(kFinite);
  sub->add_option("--plant-dt", o->plant_dt, "RK4 plant step, s (default 0.001)")
      ->check(kFinite);
  sub->add_option("--filter-time-constant", o->filter_time_constant, "Case 4 low-pass time constant, s (default 0.5)")
      ->check(kFinite);
  sub->add_option("--dead-zone", o->dead_zone, "Case 4 dead zone X,Y,N (default 0.01,0.01,0.005)")
      ->expected(3)
      ->delimiter(',');
  sub->add_option("--max-thrust", o->max_thrust,
                  "max_thrust on every thruster; the table is generated in memory with the attainable set's box "
                  "(case 5 default 0.5)")
      ->check(kFinite)
      ->check(CLI::PositiveNumber);
  sub->add_option("--reference-scale", o->reference_scale, "Factor on the paper's references (default 1; case 5: 4)")
      ->check(kFinite);
  sub->add_option("--bias", o->bias, "Bias-shell table (objective biased): run-time bias level, force units (default: the table's)")
      ->check(kFinite)
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--bias-fade", o->bias_fade,
                  "Bias-shell table: the bias falls linearly to 0 at this cube norm max|tau_a|/S_a of the demand (default 0: no fade)")
      ->check(kFinite)
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--saturation", o->saturation, "Saturation policy of the limited table and qp (default: the layout's)")
      ->check(CLI::IsMember({"direction", "yaw-first"}));
  sub->add_option("--grid-points", o->grid_points, "Grid points per axis of the limited table (default 17)")
      ->check(CLI::Range(3, 129));
  sub->add_option("--jobs", o->jobs, "Worker processes generating a table (default: number of cores)")->check(CLI::Range(0, 1024));
  sub->add_flag("--no-frame-rotation", o->no_rotation, "Feed the earth-frame PID output to the allocator unrotated");
  sub->add_option("--out", o->out, "Folder for timeseries.csv and metrics.json");
  sub->add_flag("-q,--quiet", o->quiet, "Print nothing");
  sub->add_option("--vessel", o->vessel, "Vessel file (YAML, docs/vessels.md): its model, layout and thruster dynamics in the loop");
  sub->add_option("--scenario", o->scenario, "With --vessel: scenario file (times, controller, set-points, environment)");
  sub->add_option("--anti-windup", o->anti_windup, "With --vessel: integral anti-windup on or off (default: the scenario's, on)")
      ->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--seed", o->seed, "With --vessel: seed of the environment's random processes (default: the scenario's)")
      ->check(CLI::Range(0LL, 4294967295LL));
  sub->add_option("--hysteresis", o->hysteresis,
                  "With --vessel and a layout with forbidden zones: the combination set's hysteresis margin (default 0.05)")
      ->check(CLI::Range(0.0, 0.5));
  sub->add_flag("--no-hysteresis", o->no_hysteresis, "With --vessel and forbidden zones: the stateless best combination");
  sub->add_option("--fail", o->fail,
                  "GROUP@T: the redundancy group's thrusters stop producing thrust at T s (lut then switches to its "
                  "failure table after --detect-delay; pinv drops their columns; qp solves without them)");
  sub->add_option("--detect-delay", o->detect_delay, "With --fail: s from the failure to the allocator's switch (default 1)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-switch", o->no_switch, "With --fail: lut keeps the intact table (commanding the dead units)");
  sub->callback([o, sub] {
    if (!o->vessel.empty()) {
      RunVesselCli(*o, *sub);
    } else {
      RunDpCli(*o);
    }
  });
}

}  // namespace thrustlut::cli
