// `thrustlut capability LAYOUT.yaml --environment ENV.yaml --out DIR` (docs/capability.md): the DP
// capability plot's numbers, intact and after each redundancy group's failure, as capability.json
// and capability.csv, and its figures; with --table, the cross-check of a generated table at the
// limiting loads.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/atomic_file.hpp"
#include "thrustlut/capability/capability.hpp"
#include "thrustlut/sim/environment_loads.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::cli {
namespace {

struct CapabilityOptions {
  std::string layout, environment, out, table;
  TableLoadFlags load;
  bool no_plot = false;
};

// plot_capability.py's exit code when matplotlib or numpy cannot be imported.
constexpr int kPlotMissingModules = 3;
// The child's exit code when the interpreter cannot be started.
constexpr int kExecFailed = 127;

// The cross-check's bracket on the table's own limiting speed.
constexpr double kCrossCheckResolution = 0.01;  // m/s

// The table's thrusters must be the layout's (names and limits), the working ones of a failure
// configuration for its table.
void RequireSameThrusters(const std::string& path, const Layout& table, const Layout& layout, const std::vector<int>& failed) {
  std::vector<const Thruster*> want;
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    if (std::find(failed.begin(), failed.end(), static_cast<int>(i)) == failed.end()) want.push_back(&layout.thrusters[i]);
  }
  bool same = table.thrusters.size() == want.size();
  for (size_t i = 0; same && i < want.size(); ++i) {
    same = table.thrusters[i].name == want[i]->name && table.thrusters[i].max_thrust == want[i]->max_thrust;
  }
  if (!same) {
    throw InputError("--table " + path + ": its layout '" + table.name + "' does not have the analysed layout's thrusters " +
                     "(names and max_thrust must agree)");
  }
}

// One configuration's table along its curve: the speed where its status turns saturated, by
// bisection between 0 and just beyond the LP's limit; the largest |difference| over headings.
std::string CrossCheckCurve(const std::string& path, const Table& table, const capability::CapabilityEnvironment& env,
                            const std::vector<double>& headings, const std::vector<double>& speed) {
  TableCheck check;
  const TableView view = TableView::Create(table.Data(), &check);
  if (!check.ok()) throw InputError(path + ": " + check.field + ": " + ToString(check.error));
  Allocator allocator(view, AllocatorOptions{});
  ThrusterCommand cmd[kMaxThrusters];
  auto saturated = [&](double from, double v) {
    // The table is asked for the thrust that balances the load, not for the load.
    const Eigen::Vector3d tau = sim::ThrustToBalance(env.Load(from, v));
    const double t[3] = {tau(0), tau(1), tau(2)};
    const AllocStatus s = allocator.Allocate(t, cmd);
    return s == AllocStatus::kSaturated || s == AllocStatus::kInfeasible;
  };
  double worst = 0.0, worst_heading = 0.0, sum = 0.0;
  int inside = 0, beyond = 0;
  for (size_t h = 0; h < headings.size(); ++h) {
    const double from = headings[h], v = speed[h];
    if (v >= env.max_wind_speed || v <= 0.0) continue;  // no edge within the search
    double lo = 0.0, hi = std::fmin(v + 5.0, env.max_wind_speed);
    if (saturated(from, 0.0)) {
      hi = 0.0;
    } else if (!saturated(from, hi)) {
      lo = hi;
    }
    while (hi - lo > kCrossCheckResolution) {
      const double mid = 0.5 * (lo + hi);
      (saturated(from, mid) ? hi : lo) = mid;
    }
    const double diff = lo - v;  // > 0: the table saturates later than the LP's edge
    inside += diff < -env.resolution ? 1 : 0;
    beyond += diff > env.resolution + kCrossCheckResolution ? 1 : 0;
    sum += std::fabs(diff);
    if (std::fabs(diff) > std::fabs(worst)) {
      worst = diff;
      worst_heading = from;
    }
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\"largest_difference_m_s\": %.3f, \"at_heading_deg\": %.1f, \"mean_abs_difference_m_s\": %.3f, "
                "\"headings_saturated_early\": %d, \"headings_saturated_late\": %d",
                worst, worst_heading, sum / static_cast<double>(headings.size()), inside, beyond);
  return buf;
}

// --table: a table of the layout (the intact curve), or a failure set (every configuration's curve).
std::string CrossCheck(const std::string& path, const TableLoadFlags& flags, const Layout& layout,
                       const capability::CapabilityEnvironment& env, const capability::CapabilityResult& r) {
  if (TableFileVersion(path, TableLoadOptions(flags)) != kFailureSetFormatVersion) {
    const Table table = LoadTable(path, TableLoadOptions(flags));
    RequireSameThrusters(path, table.layout, layout, {});
    return "{\"table\": \"" + table.layout.name + "\", " + CrossCheckCurve(path, table, env, r.headings_deg, r.intact.speed) + "}";
  }
  const FailureSet set = LoadFailureSet(path, TableLoadOptions(flags));
  std::string out = "{\"table\": \"" + set.layout.name + "\", \"configurations\": {";
  for (size_t k = 0; k < set.configurations.size(); ++k) {
    const FailureConfiguration& c = set.configurations[k];
    const capability::Curve* curve = k == 0 ? &r.intact : nullptr;
    for (const capability::Curve& g : r.groups) {
      if (k > 0 && g.name == c.name && g.failed == c.failed) curve = &g;
    }
    if (curve == nullptr) {
      throw InputError("--table " + path + ": configuration '" + c.name + "' is not a redundancy group of the analysed layout");
    }
    out += std::string(k ? ", " : "") + "\"" + c.name + "\": ";
    if (!c.authority) {
      out += "{\"no_authority\": \"" + c.lost + "\"}";
      continue;
    }
    RequireSameThrusters(path, c.table.layout, layout, c.failed);
    out += "{" + CrossCheckCurve(path, c.table, env, r.headings_deg, curve->speed) + "}";
  }
  return out + "}}";
}

// capability/plot_capability.py where it is installed beside the executable (BINDIR/../share/
// thrustlut/capability/ in an install; the build copies it to the same place under its tree), so
// that one rule serves both.
std::string PlotScript() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::string();
  return (exe.parent_path() / THRUSTLUT_DATA_FROM_BIN / "thrustlut/capability/plot_capability.py")
      .lexically_normal()
      .string();
}

// Runs the interpreter on `args` (no shell: the paths need no quoting); its exit code, or
// kExecFailed when it cannot be started.
int RunPython(const std::string& python, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(python.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) return kExecFailed;
  if (pid == 0) {
    execvp(argv[0], argv.data());
    _exit(kExecFailed);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : kExecFailed;
}

// The polar figure and the utilisation figure beside it, by plot_capability.py. A machine without
// the script, Python or matplotlib still has the JSON and CSV: a message says why there is no
// figure, and the run succeeds. A failure of the script itself is an error.
void DrawFigures(const std::string& out) {
  const char* env_python = std::getenv("THRUSTLUT_PYTHON");
  const std::string python = env_python != nullptr && *env_python != '\0' ? env_python : "/usr/bin/python3";
  const std::string script = PlotScript();
  const std::string skipped = "thrustlut capability: no figure drawn (capability.json and capability.csv are written; "
                              "--no-plot skips the figure): ";
  if (script.empty() || !std::filesystem::is_regular_file(script)) {
    std::cerr << skipped << "plot_capability.py is not at " << (script.empty() ? "(no executable path)" : script) << "\n";
    return;
  }
  const int rc = RunPython(python, {script, out + "/capability.json", "-o", out + "/capability.png", "--groups",
                                    "--utilisation", out + "/capability_utilisation.png"});
  if (rc == kPlotMissingModules || rc == kExecFailed) {
    std::cerr << skipped
              << (rc == kExecFailed ? "cannot run " + python + " (THRUSTLUT_PYTHON names another interpreter)"
                                    : python + " has no matplotlib or numpy (Debian: python3-matplotlib python3-numpy)")
              << "\n";
    return;
  }
  if (rc != 0) {
    throw std::runtime_error(script + " failed (exit " + std::to_string(rc) +
                             "): capability.json and capability.csv are written, the figures not");
  }
}

void RunCapability(const CapabilityOptions& o) {
  const Layout layout = LoadLayout(o.layout);
  const capability::CapabilityEnvironment env = capability::LoadCapabilityEnvironment(o.environment);
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw InputError("--out = '" + o.out + "': cannot create the folder: " + ec.message());
  RequireWritableFolder(o.out + "/capability.json", "--out");
  const capability::CapabilityResult r = capability::Analyse(layout, env);
  std::string json = capability::ToJson(layout, env, r);
  if (!o.table.empty()) {
    const std::string check = CrossCheck(o.table, o.load, layout, env, r);
    json.insert(json.rfind('}'), ",\n  \"cross_check\": " + check + "\n");
    std::cout << "thrustlut capability: cross-check " << check << "\n";
  }
  WriteFileAtomically(o.out + "/capability.json", json);
  WriteFileAtomically(o.out + "/capability.csv", capability::ToCsv(layout, r));
  std::cout << "thrustlut capability " << layout.name << ": " << capability::SummaryText(r) << "\n";
  for (const capability::Curve& c : r.groups) {
    if (c.rank < 3) {
      std::cout << "thrustlut capability: without " << c.name << " the layout has no authority in " << c.lost << "\n";
    }
  }
  if (!o.no_plot) DrawFigures(o.out);
}

}  // namespace

void AddCapabilityCommand(CLI::App& app, Status* /*status*/) {
  auto o = std::make_shared<CapabilityOptions>();
  CLI::App* sub = app.add_subcommand(
      "capability", "DP capability (limiting wind speed per heading), intact and per redundancy group failure");
  sub->add_option("layout", o->layout, "layout file (YAML) whose every thruster has max_thrust")->required();
  sub->add_option("--environment", o->environment, "capability environment file (YAML, docs/capability.md)")
      ->required();
  sub->add_option("--out", o->out,
                  "folder for capability.json, capability.csv and the figures capability.png and "
                  "capability_utilisation.png")
      ->required();
  sub->add_option("--table", o->table,
                  "a table of the same layout (the intact curve) or its failure set (every curve): cross-check where "
                  "its allocator saturates");
  sub->add_flag("--no-plot", o->no_plot,
                "write no figures (they need /usr/bin/python3 with matplotlib, or the interpreter THRUSTLUT_PYTHON names)");
  AddTableLoadOptions(sub, &o->load);
  sub->callback([o] { RunCapability(*o); });
}

}  // namespace thrustlut::cli
