// thrustlut allocate TABLE.h5 [--method lut|pinv|qp]: tau rows on stdin (CSV) -> commands on stdout.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>

#include "commands.hpp"
#include "thrustlut/combination_configuration_allocator.hpp"
#include "thrustlut/configuration_allocator.hpp"
#include "csv_row.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/pieces.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/table_io.hpp"
#include "thrustlut/table_set_builder.hpp"

namespace thrustlut::cli {
namespace {

struct AllocateOptions {
  std::string table;
  TableLoadFlags load;  // --max-table-bytes, --untrusted
  std::string method = "lut";
  double bias = -1.0;       // < 0: the table's level
  double bias_fade = -1.0;  // < 0: not given
  double hysteresis = CombinationOptions{}.hysteresis;  // combination sets
  bool no_hysteresis = false;
  std::string configuration;  // failure sets: the group failed ("" or "intact": none)
  bool consequence = false;   // failure sets: columns lost_<group>, margin_<group> per group, then margin
};

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The CSV header of n thrusters: X,Y,N,status, per thruster T{i}x,T{i}y,thrust{i},angle{i},speed{i},
// then X_out,Y_out,N_out (and `extra`).
std::string Header(int n, const std::string& extra) {
  std::ostringstream out;
  out << "X,Y,N,status";
  for (int i = 1; i <= n; ++i) {
    const std::string s = std::to_string(i);
    out << ",T" << s << "x,T" << s << "y,thrust" << s << ",angle" << s << ",speed" << s;
  }
  out << ",X_out,Y_out,N_out" << extra << "\n";
  return out.str();
}

// Reads the CSV rows of stdin ("X,Y,N" header first) and hands each parsed tau to `row`; returns
// the exit code (1 when a row was malformed).
template <typename Row>
int ForEachRow(Row&& row) {
  std::string line;
  long line_number = 0;
  bool header_seen = false;
  int malformed = 0;
  while (std::getline(std::cin, line)) {
    ++line_number;
    const std::string text = TrimBlanks(line);
    if (text.empty()) continue;
    if (!header_seen) {
      std::string compact;
      for (char ch : text) {
        if (ch != ' ' && ch != '\t') compact.push_back(ch);
      }
      if (compact != "X,Y,N") {
        throw InputError("stdin:" + std::to_string(line_number) + ": header = '" + text + "': must be X,Y,N");
      }
      header_seen = true;
      continue;
    }
    double tau[3];
    std::string why;
    if (!ParseTauRow(text, tau, &why)) {
      std::cerr << "thrustlut allocate: stdin:" << line_number << ": " << why << " (row skipped)\n";
      ++malformed;
      continue;
    }
    row(tau);
  }
  if (!header_seen) throw InputError("stdin: empty input: expected a header line X,Y,N");
  std::cout.flush();
  if (malformed > 0) {
    std::cerr << "thrustlut allocate: " << malformed << " malformed row" << (malformed == 1 ? "" : "s") << " skipped\n";
    return 1;
  }
  return 0;
}

void PrintRow(const double tau[3], AllocStatus status, const ThrusterCommand* cmd, int n, const Layout& layout,
              const double produced[3], const std::string& extra) {
  std::ostringstream r;
  r << Num(tau[0]) << "," << Num(tau[1]) << "," << Num(tau[2]) << "," << ToString(status);
  for (int i = 0; i < n; ++i) {
    // A tunnel's angle column is its mount angle (it never swings), its thrust and speed signed.
    const double angle = layout.thrusters[static_cast<size_t>(i)].fixed_axis() ? cmd[i].azimuth : cmd[i].theta;
    r << "," << Num(cmd[i].tx) << "," << Num(cmd[i].ty) << "," << Num(cmd[i].thrust) << "," << Num(angle) << ","
      << Num(cmd[i].speed);
  }
  r << "," << Num(produced[0]) << "," << Num(produced[1]) << "," << Num(produced[2]) << extra << "\n";
  std::cout << r.str();
}

// A combination set: the rows are a time series, so the hysteresis carries from row to row. The
// column `combination` is the table the row was served from (-1: none; qp: the retained table of the
// enumerated optimum's combination, -1 when it was pruned).
int RunAllocateSet(const AllocateOptions& o) {
  if (o.bias >= 0.0 || o.bias_fade >= 0.0) {
    throw InputError(std::string(o.bias >= 0.0 ? "--bias" : "--bias-fade") + ": " + o.table +
                     " is a combination set (objective quadratic): it has no bias level");
  }
  const TableSet set = LoadTableSet(o.table, TableLoadOptions(o.load));
  const std::unique_ptr<TableSetRuntime> runtime = set.Runtime();
  CombinationOptions options;
  options.hysteresis = o.no_hysteresis ? 0.0 : o.hysteresis;
  TableSetCheck check;
  CombinationAllocator allocator(runtime->data, options, &check);
  if (!allocator.ready()) throw InputError(o.table + ": " + ToString(check.error));
  const int n = set.thrusters();
  // qp: the exact optimum enumerated over every combination (pruned ones too), online.
  std::unique_ptr<ExactEnumeration> exact;
  if (o.method == "qp") {
    const TableView& v = allocator.table_allocator(0).view();
    const double inv[3] = {v.inv_scale(0), v.inv_scale(1), v.inv_scale(2)};
    exact = std::make_unique<ExactEnumeration>(set.layout, inv);
  }
  std::cout << Header(n, ",combination");
  ThrusterCommand cmd[kMaxThrusters];
  return ForEachRow([&](const double tau[3]) {
    AllocStatus status = AllocStatus::kInvalid;
    double produced[3] = {0.0, 0.0, 0.0};
    int combination = -1;
    const bool finite = std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]);
    if (o.method == "lut" || !finite) {
      status = allocator.Allocate(tau, cmd, produced);
      combination = status == AllocStatus::kInvalid ? -1 : allocator.combination();
    } else if (o.method == "pinv") {
      status = allocator.AllocatePinv(tau, cmd);
      allocator.Produced(cmd, produced);
    } else {
      const ExactEnumeration::Answer best = exact->Solve(tau);
      if (best.combination >= 0) {
        const bool zeroed = allocator.ConvertOwn(best.own.data(), cmd);
        status = best.exact ? (zeroed ? AllocStatus::kDeadband : AllocStatus::kOk) : AllocStatus::kSaturated;
        allocator.Produced(cmd, produced);
        const std::vector<int>& pieces = exact->combinations()[static_cast<size_t>(best.combination)];
        for (size_t k = 0; k < set.combinations.size(); ++k) {
          if (set.combinations[k] == pieces) combination = static_cast<int>(k);
        }
      }
    }
    PrintRow(tau, status, cmd, n, set.layout, produced, "," + std::to_string(combination));
  });
}

// The rows of a failure set through either allocator (a convex layout's ConfigurationAllocator, a
// pieced one's CombinationConfigurationAllocator, whose rows also say the combination).
template <class ConfiguredAllocator>
int AllocateFailureRows(const AllocateOptions& o, const FailureSet& set, ConfiguredAllocator& allocator) {
  constexpr bool kPieced = std::is_same_v<ConfiguredAllocator, CombinationConfigurationAllocator>;
  const int k = FindConfiguration(set, o.configuration, o.table);
  allocator.SetConfiguration(k);
  if (!set.configurations[static_cast<size_t>(k)].authority) {
    std::cerr << "thrustlut allocate: warning: without " << set.configurations[static_cast<size_t>(k)].name
              << " the layout has no authority in " << set.configurations[static_cast<size_t>(k)].lost
              << ": every thruster is commanded zero (status saturated)\n";
  }
  const int n = set.thrusters();
  std::string extra = kPieced ? ",combination" : "";
  if (o.consequence) {
    // lost_<group> then margin_<group> per failure; margin (the worst of them) stays last.
    for (size_t j = 1; j < set.configurations.size(); ++j) {
      extra += ",lost_" + set.configurations[j].name + ",margin_" + set.configurations[j].name;
    }
    extra += ",margin";
  }
  std::cout << Header(n, extra);
  ThrusterCommand cmd[kMaxThrusters];
  return ForEachRow([&](const double tau[3]) {
    double produced[3] = {0.0, 0.0, 0.0};
    const AllocStatus status = allocator.Allocate(tau, cmd, produced);
    std::string columns;
    if constexpr (kPieced) columns = "," + std::to_string(status == AllocStatus::kInvalid ? -1 : allocator.combination());
    if (o.consequence) {
      const Consequence c = allocator.Analyse(tau);
      auto number = [](double m) { return std::isnan(m) ? std::string("nan") : Num(m); };
      for (size_t j = 1; j < set.configurations.size(); ++j) {
        columns += std::string((c.lost >> j) & 1U ? ",1," : ",0,") + number(c.margin[j]);
      }
      columns += "," + number(c.worst_margin);
    }
    PrintRow(tau, status, cmd, n, set.layout, produced, columns);
  });
}

// A failure set (docs/capability.md#failure-tables): the configuration --configuration names, its
// failed thrusters' columns zero; with --consequence the columns lost_<group> (1: the row's tau
// would be unattainable after that group's failure) and margin_<group> (that failure's capacity
// margin) per group, then margin (the worst of them). A
// pieced layout's set (format 5) adds the column combination (the table of the active
// configuration's set the row was served from), its hysteresis carrying from row to row.
int RunAllocateFailures(const AllocateOptions& o) {
  if (o.method != "lut") throw InputError("--method " + o.method + ": " + o.table + " is a failure set: lut only");
  if (o.bias >= 0.0 || o.bias_fade >= 0.0) throw InputError("--bias: " + o.table + " is a failure set: it has no bias level");
  const FailureSet set = LoadFailureSet(o.table, TableLoadOptions(o.load));
  const std::unique_ptr<FailureSetRuntime> runtime = set.Runtime();
  if (set.pieced()) {
    CombinationOptions options;
    options.hysteresis = o.no_hysteresis ? 0.0 : o.hysteresis;
    CombinationConfigurationCheck check;
    // About 0.5 MB of state: on the heap, not the stack.
    auto allocator = std::make_unique<CombinationConfigurationAllocator>(runtime->set_data, options, &check);
    if (!allocator->ready()) throw InputError(o.table + ": " + ToString(check.error));
    return AllocateFailureRows(o, set, *allocator);
  }
  ConfigurationCheck check;
  ConfigurationAllocator allocator(runtime->data, AllocatorOptions{}, &check);
  if (!allocator.ready()) throw InputError(o.table + ": " + ToString(check.error));
  return AllocateFailureRows(o, set, allocator);
}

int RunAllocate(const AllocateOptions& o) {
  int version = 0;
  try {
    version = TableFileVersion(o.table, TableLoadOptions(o.load));
  } catch (const InputError&) {
    // Not a thrustlut file: LoadTable below says why.
  }
  if (version == kFailureSetFormatVersion || version == kCombinationFailureSetFormatVersion) return RunAllocateFailures(o);
  if (!o.configuration.empty() || o.consequence) {
    throw InputError(std::string(o.consequence ? "--consequence" : "--configuration") + ": " + o.table +
                     " is not a failure set (thrustlut generate --failure-tables writes one)");
  }
  if (version == kTableSetFormatVersion) return RunAllocateSet(o);
  const Table table = LoadTable(o.table, TableLoadOptions(o.load));
  TableCheck check;
  const TableView view = TableView::Create(table.Data(), &check);
  if (!check.ok()) throw InputError(o.table + ": " + check.field + ": " + ToString(check.error));
  AllocatorOptions options;
  if (o.bias >= 0.0) options.bias = o.bias;
  if (o.bias_fade >= 0.0) options.bias_fade = o.bias_fade;
  const char* why_options = "";
  if (!options.IsValidFor(view, &why_options)) {
    throw InputError(std::string(o.bias >= 0.0 ? "--bias" : "--bias-fade") + ": " + why_options + " (" + o.table +
                     " has objective " + ToString(table.layout.objective.kind) +
                     (table.layout.limited() ? ", with thrust limits)" : ")"));
  }
  Allocator allocator(view, options);
  std::unique_ptr<AllocationModel> model;
  std::unique_ptr<NodeSolver> solver;
  Eigen::VectorXd pattern;  // biased objective: B
  if (o.method == "qp") {
    model = std::make_unique<AllocationModel>(table.layout, table.P, table.V2);
    if (!table.bias_pattern.empty()) {
      pattern = Eigen::Map<const Eigen::VectorXd>(table.bias_pattern.data(), static_cast<Eigen::Index>(table.bias_pattern.size()));
      model->SetBias((view.bias_shells() ? allocator.bias() : table.layout.objective.bias) * pattern);
    }
    solver = std::make_unique<NodeSolver>(*model, SolverKind::kIpopt, table.layout.saturation);
  }
  const int n = table.thrusters();
  std::cout << Header(n, "");
  ThrusterCommand cmd[kMaxThrusters];
  return ForEachRow([&](const double tau[3]) {
    AllocStatus status;
    double produced[3] = {0.0, 0.0, 0.0};
    if (o.method == "lut") {
      status = allocator.Allocate(tau, cmd, produced);
    } else if (o.method == "pinv") {
      status = allocator.AllocatePinv(tau, cmd);
    } else if (!(std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]))) {
      status = allocator.Allocate(tau, cmd);  // invalid: zero thrust, angles held, as lut
    } else {
      const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
      if (view.bias_shells() && options.bias_fade > 0.0) model->SetBias(allocator.BiasAt(tau) * pattern);
      // The same limited problem and saturation policy as the table, solved online (the reference).
      const NodeSolution s = solver->Solve(tv);
      const Eigen::VectorXd t = model->Thrust(s.target, Eigen::VectorXd(s.c));
      const bool zeroed = allocator.ConvertThrust(t.data(), /*sector=*/true, cmd);
      status = s.status == NodeStatus::kOptimal    ? (zeroed ? AllocStatus::kDeadband : AllocStatus::kOk)
               : s.status == NodeStatus::kSaturated ? AllocStatus::kSaturated
                                                    : AllocStatus::kInfeasible;
    }
    if (o.method != "lut") allocator.Produced(cmd, produced);
    PrintRow(tau, status, cmd, n, table.layout, produced, "");
  });
}

}  // namespace

void AddAllocateCommand(CLI::App& app, Status* status) {
  auto o = std::make_shared<AllocateOptions>();
  CLI::App* sub = app.add_subcommand(
      "allocate", "Allocate tau rows (CSV X,Y,N on stdin) to thruster commands (CSV on stdout)");
  sub->add_option("table", o->table, "HDF5 table file")->required();
  AddTableLoadOptions(sub, &o->load);
  sub->add_option("--method", o->method,
                  "lut: the runtime on the table; pinv: pseudoinverse, no sectors; qp: exact QP online (Ipopt)")
      ->check(CLI::IsMember({"lut", "pinv", "qp"}))
      ->capture_default_str();
  sub->add_option("--bias", o->bias, "Bias-shell table (objective biased): bias level, force units (default: the table's)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--bias-fade", o->bias_fade,
                  "Bias-shell table: the bias falls linearly to 0 at this cube norm max|tau_a|/S_a (default 0: no fade)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--hysteresis", o->hysteresis,
                  "Combination set: keep the current combination while its objective is within 1/(1-h) of the best "
                  "(rows are a time series)")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  sub->add_flag("--no-hysteresis", o->no_hysteresis, "Combination set: the stateless best for every row (h = 0)");
  sub->add_option("--configuration", o->configuration,
                  "Failure set: allocate with this redundancy group failed (its thrusters' columns zero; default intact)");
  sub->add_flag("--consequence", o->consequence,
                "Failure set: append lost_<group> (1: tau not shown attainable after that failure; 0 proves it "
                "attainable) and margin_<group> (a lower bound of that failure's capacity margin 1 - u; nan unless its "
                "tables have capacity shells or stored node utilisation) per group, then margin (the worst of them; "
                "nan unless every margin_<group> is a number)");
  sub->callback([o, status] { status->exit_code = RunAllocate(*o); });
}

}  // namespace thrustlut::cli
