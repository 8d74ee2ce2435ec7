// thrustlut check FILE.h5 [--accuracy] [--layout LAYOUT.yaml]: verify a table file (issue 2 §5),
// measure how well the runtime reproduces the exact QP from it and gate on it (issue 3 §3, issue
// 11 §5), or verify that it belongs to a layout.
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/accuracy.hpp"
#include "thrustlut/utilisation_check.hpp"
#include "thrustlut/set_check.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::cli {
namespace {

struct CheckOptions {
  std::string table;
  TableLoadFlags load;  // --max-table-bytes, --untrusted
  bool accuracy = false;
  long samples = -1;
  std::uint64_t seed = 1;
  bool json = false;
  std::string layout;               // empty: no layout comparison
  bool strict = false;              // --strict: unit slips of the stored layout are errors (exit 2)
  // Gates of --accuracy (the in-box sample; saturated samples excluded). The defaults are met with
  // a margin of 2x or more by every table the build makes (worst: hexa_drillship_limited, mean
  // 0.008, p99 0.09); the per-magnitude rows are not gated (a box table's worst case, ~0.6, sits in
  // the cells touching tau = 0 and is the box kind's, not a defect).
  double max_suboptimality = 0.02;      // mean sub-optimality
  double max_suboptimality_p99 = 0.2;   // its 99th percentile
  double max_force_error = 1e-9;    // gate on the largest relative force error where exact
  double hysteresis = 0.05;         // combination sets: the allocator's margin
};

// The sector may be exceeded by round-off only; the runtime clamps, so anything more is a bug.
constexpr double kSectorRoundOff = 1e-9;

// The first field in which two layouts differ (for a hash mismatch), or "" when none of the hashed
// ones does.
std::string FirstDifference(const Layout& table, const Layout& file) {
  std::ostringstream s;
  s.precision(17);
  if (table.thrusters.size() != file.thrusters.size()) {
    s << "the table has " << table.thrusters.size() << " thrusters, the layout " << file.thrusters.size();
    return s.str();
  }
  for (size_t i = 0; i < table.thrusters.size(); ++i) {
    const Thruster& a = table.thrusters[i];
    const Thruster& b = file.thrusters[i];
    const std::string p = "thrusters[" + std::to_string(i) + "]";
    if (a.name != b.name) return p + ".name: table '" + a.name + "', layout '" + b.name + "'";
    const struct {
      const char* field;
      double table, file;
    } f[] = {{"x", a.x, b.x},
             {"y", a.y, b.y},
             {"mount_angle_deg", RadToDeg(a.mount_angle), RadToDeg(b.mount_angle)},
             {"max_swing_deg", RadToDeg(a.max_swing), RadToDeg(b.max_swing)},
             {"thrust_coefficient", a.thrust_coefficient, b.thrust_coefficient},
             {"max_thrust", a.max_thrust, b.max_thrust},
             {"idle_thrust", a.idle_thrust, b.idle_thrust}};
    for (const auto& x : f) {
      if (x.table != x.file) {
        s << p << " (\"" << a.name << "\")." << x.field << ": table " << x.table << ", layout " << x.file;
        return s.str();
      }
    }
  }
  if (table.polygon_chords != file.polygon_chords) {
    return "polygon_chords: table " + std::to_string(table.polygon_chords) + ", layout " +
           std::to_string(file.polygon_chords);
  }
  if (table.saturation != file.saturation) {
    return std::string("saturation.policy: table ") + ToString(table.saturation) + ", layout " + ToString(file.saturation);
  }
  return "";
}

// A failure set's configurations against the redundancy groups of a layout file: "" when every
// group fails the same thrusters under the same name, in the same order, else the first difference.
std::string GroupDifference(const FailureSet& set, const Layout& file) {
  const std::vector<RedundancyGroup> groups = file.FailureGroups();
  if (groups.size() + 1 != set.configurations.size()) {
    return "redundancy_groups: the set has " + std::to_string(set.configurations.size() - 1) + " group failures, " +
           "the layout " + std::to_string(groups.size()) + " groups";
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    const FailureConfiguration& c = set.configurations[g + 1];
    if (c.name != groups[g].name || c.failed != groups[g].thrusters) {
      return "redundancy_groups[" + std::to_string(g) + "]: the set fails '" + c.name + "', the layout's group is '" +
             groups[g].name + "'" + (c.name == groups[g].name ? " with other thrusters" : "");
    }
  }
  return "";
}

// check --layout: exit 0 when the file's stored layout (a table's, or a failure set's intact one)
// hashes like the layout file and `extra` (a failure set's groups) finds no difference, 1 otherwise.
int CompareLayout(const CheckOptions& o, const Layout& stored,
                  const std::function<std::string(const Layout&)>& extra = nullptr) {
  const Layout file = LoadLayout(o.layout);  // a bad layout file is bad input: InputError, exit 2
  const std::string want = LayoutSha256(file);
  const std::string have = LayoutSha256(stored);
  std::string why = want == have ? "" : FirstDifference(stored, file);
  if (want == have && extra) why = extra(file);
  const bool match = want == have && why.empty();
  if (o.json) {
    nlohmann::ordered_json j;
    j["pass"] = match;
    j["table_layout_sha256"] = have;
    j["layout_sha256"] = want;
    if (!match) j["difference"] = why;
    std::cout << j.dump(2) << "\n";
  } else if (match) {
    std::cout << "thrustlut check: " << o.table << " belongs to " << o.layout << " (layout sha256 " << have << ")\n";
  } else {
    std::cout << "  FAIL  " << o.table << " does not belong to " << o.layout << ": table layout sha256 " << have
              << ", " << o.layout << " hashes to " << want << (why.empty() ? "" : "; " + why) << "\n";
  }
  return match ? 0 : 1;
}

// The --accuracy gates r exceeds, each as a sentence.
std::vector<std::string> AccuracyFailures(const CheckOptions& o, const AccuracyReport& r) {
  std::vector<std::string> failures;
  std::ostringstream s;
  s.precision(3);
  if (!(r.suboptimality_mean <= o.max_suboptimality)) {
    s << "sub-optimality mean = " << r.suboptimality_mean << " exceeds --max-suboptimality " << o.max_suboptimality;
    failures.push_back(s.str());
    s.str("");
  }
  if (!(r.suboptimality_p99 <= o.max_suboptimality_p99)) {
    s << "sub-optimality p99 = " << r.suboptimality_p99 << " exceeds --max-suboptimality-p99 "
      << o.max_suboptimality_p99;
    failures.push_back(s.str());
    s.str("");
  }
  if (!(r.max_force_error <= o.max_force_error)) {
    s << "relative force error max = " << r.max_force_error << " exceeds --max-force-error " << o.max_force_error;
    failures.push_back(s.str());
    s.str("");
  }
  if (!(r.max_sector_violation <= kSectorRoundOff)) {
    s << "sector violation max = " << r.max_sector_violation << " rad exceeds " << kSectorRoundOff << " rad";
    failures.push_back(s.str());
    s.str("");
  }
  return failures;
}

// check --accuracy: the report, then the gates; exit 1 when one is exceeded.
int GateAccuracy(const CheckOptions& o, const AccuracyReport& r) {
  const std::vector<std::string> failures = AccuracyFailures(o, r);
  if (o.json) {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(r.ToJson());
    j["pass"] = failures.empty();
    j["failures"] = failures;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << r.ToText();
    for (const std::string& f : failures) std::cout << "  FAIL  " << f << "\n";
    std::cout << (failures.empty() ? "accuracy OK\n" : "accuracy FAILED\n");
  }
  return failures.empty() ? 0 : 1;
}

// A combination set (format 3): each table's check, the set's geometry, and with --accuracy the
// sub-optimality per magnitude against the enumerated exact optimum.
int RunCheckSet(const CheckOptions& o, const LoadOptions& load) {
  const TableSet set = LoadTableSet(o.table, load);
  ReportUnitSlips("thrustlut check", o.table + " (stored layout " + set.layout.name + ")", "", set.layout, o.strict,
                  "not checked");
  if (!o.layout.empty()) {
    const Layout file = LoadLayout(o.layout);
    const bool match = LayoutSha256(file) == set.layout_sha256;
    std::cout << (match ? "thrustlut check: " + o.table + " belongs to " + o.layout
                        : "  FAIL  " + o.table + " does not belong to " + o.layout + ": set layout sha256 " +
                              set.layout_sha256 + ", " + o.layout + " hashes to " + LayoutSha256(file))
              << "\n";
    return match ? 0 : 1;
  }
  SetCheckOptions so;
  so.seed = o.seed;
  so.hysteresis = o.hysteresis;
  if (o.samples > 0 && !o.accuracy) so.table_samples = o.samples;
  SetCheckReport r = CheckTableSet(set, so);
  if (o.accuracy) {
    MeasureSetOptimality(set, {1.0, 0.3, 0.1, 0.01}, o.samples > 0 ? o.samples : 1000, o.seed, o.hysteresis, &r);
  }
  if (o.json) {
    std::cout << r.ToJson() << "\n";
  } else {
    std::cout << "thrustlut check: " << o.table << " (combination set, format " << kTableSetFormatVersion << ", layout "
              << set.layout.name << ", sha256 " << set.layout_sha256 << ", " << set.generator << "): "
              << set.tables.size() << " tables of " << set.enumerated << " combinations\n"
              << r.ToText();
  }
  return r.pass() ? 0 : 1;
}

// A failure set: every configuration's table checked as a table (certificates, feasibility), or
// with --accuracy measured and gated as a table; a configuration without authority listed. Exit 1
// when any table fails. --layout compares the intact layout.
int RunCheckFailures(const CheckOptions& o, const LoadOptions& load) {
  const FailureSet set = LoadFailureSet(o.table, load);
  ReportUnitSlips("thrustlut check", o.table + " (stored layout " + set.layout.name + ")", "", set.layout, o.strict,
                  "not checked");
  if (!o.layout.empty()) {
    return CompareLayout(o, set.layout, [&set](const Layout& file) { return GroupDifference(set, file); });
  }
  bool pass = true;
  nlohmann::ordered_json j;
  j["kind"] = "failure-set";
  j["layout"] = set.layout.name;
  nlohmann::ordered_json configs = nlohmann::ordered_json::array();
  std::ostringstream text;
  text << "thrustlut check: " << o.table << " (failure set, format " << set.format_version() << ", layout "
       << set.layout.name << ", sha256 " << set.layout_sha256 << ", " << set.generator << "): "
       << set.configurations.size() << " configurations\n";
  for (size_t k = 0; k < set.configurations.size(); ++k) {
    const FailureConfiguration& c = set.configurations[k];
    nlohmann::ordered_json cj;
    cj["name"] = c.name;
    if (!c.authority) {
      cj["no_authority"] = c.lost;
      text << "  INFO  " << c.name << ": no_authority (" << c.lost << ")\n";
      configs.push_back(cj);
      continue;
    }
    const std::string title = c.name + " (" + std::to_string(set.working(k)) + " thrusters)";
    if (set.pieced()) {
      // A combination set per configuration: each checked as `check` checks a set file (its
      // tables, zones and sectors; with --accuracy the sub-optimality against the enumeration).
      SetCheckOptions so;
      so.seed = o.seed;
      so.hysteresis = o.hysteresis;
      if (o.samples > 0 && !o.accuracy) so.table_samples = o.samples;
      SetCheckReport r = CheckTableSet(c.set, so);
      if (o.accuracy) {
        MeasureSetOptimality(c.set, {1.0, 0.3, 0.1, 0.01}, o.samples > 0 ? o.samples : 1000, o.seed, o.hysteresis, &r);
      }
      pass = pass && r.pass();
      cj["report"] = nlohmann::ordered_json::parse(r.ToJson());
      text << "  " << (r.pass() ? "PASS" : "FAIL") << "  " << title << ", " << c.set.tables.size() << " of "
           << c.set.enumerated << " combinations\n" << r.ToText();
    } else if (o.accuracy) {
      // Each configuration's table against the exact optimum of its remaining thrusters, gated as
      // a single table is.
      AccuracyOptions a;
      a.samples = o.samples > 0 ? o.samples : 10000;
      a.seed = o.seed;
      const AccuracyReport r = EvaluateAccuracy(c.table, a);
      const std::vector<std::string> failures = AccuracyFailures(o, r);
      pass = pass && failures.empty();
      cj["report"] = nlohmann::ordered_json::parse(r.ToJson());
      cj["pass"] = failures.empty();
      cj["failures"] = failures;
      text << "  " << (failures.empty() ? "PASS" : "FAIL") << "  " << title << "\n" << r.ToText();
      for (const std::string& f : failures) text << "  FAIL  " << c.name << ": " << f << "\n";
    } else {
      const CheckReport r = CheckTable(c.table, o.samples > 0 ? o.samples : 200, o.seed);
      pass = pass && r.pass();
      cj["report"] = nlohmann::ordered_json::parse(r.ToJson());
      text << "  " << (r.pass() ? "PASS" : "FAIL") << "  " << title << "\n" << r.ToText();
    }
    // The stored node utilisation the consequence analysis blends (box tables of a limited layout):
    // against the node statuses, and re-solved on seeded nodes (as many as --samples re-solves).
    const long resolve = o.samples > 0 && !o.accuracy ? o.samples : 200;
    const std::vector<CheckItem> utilisation = CheckStoredUtilisation(set, k, resolve, o.seed);
    if (!utilisation.empty()) {
      CheckReport u;
      u.items = utilisation;
      pass = pass && u.pass();
      cj["utilisation"] = nlohmann::ordered_json::parse(u.ToJson());
      for (const CheckItem& i : utilisation) {
        std::ostringstream line;
        line.precision(3);
        line << (i.pass ? "  PASS  " : "  FAIL  ") << c.name << ": " << i.name << ": " << i.value << " (limit " << i.limit
             << ")  " << i.detail << "\n";
        text << line.str();
      }
    }
    configs.push_back(cj);
  }
  if (o.accuracy) text << (pass ? "accuracy OK\n" : "accuracy FAILED\n");
  j["configurations"] = configs;
  j["pass"] = pass;
  std::cout << (o.json ? j.dump(2) + "\n" : text.str());
  return pass ? 0 : 1;
}

int RunCheck(const CheckOptions& o) {
  const LoadOptions load = TableLoadOptions(o.load);  // a bad value is a usage error (exit 2)
  int version = 0;
  try {
    version = TableFileVersion(o.table, load);
  } catch (const InputError&) {
    // Not a thrustlut file: LoadTable below says so (with the JSON verdict).
  }
  if (version == kTableSetFormatVersion) return RunCheckSet(o, load);
  if (version == kFailureSetFormatVersion || version == kCombinationFailureSetFormatVersion) return RunCheckFailures(o, load);
  Table table;
  try {
    table = LoadTable(o.table, load);
  } catch (const InputError& e) {
    // Not a table (or a damaged one): bad input, exit 2 (docs/cli.md). JSON still gets a verdict.
    if (o.json) {
      nlohmann::ordered_json j;
      j["pass"] = false;
      j["error"] = e.what();
      std::cout << j.dump(2) << "\n";
    }
    throw;
  }
  ReportUnitSlips("thrustlut check", o.table + " (stored layout " + table.layout.name + ")", "", table.layout,
                  o.strict, "not checked");
  if (!o.layout.empty()) return CompareLayout(o, table.layout);
  if (o.accuracy) {
    AccuracyOptions a;
    a.samples = o.samples > 0 ? o.samples : 10000;
    a.seed = o.seed;
    return GateAccuracy(o, EvaluateAccuracy(table, a));
  }
  const CheckReport r = CheckTable(table, o.samples > 0 ? o.samples : 200, o.seed);
  const Amplification amp = ThrustAmplification(table);
  if (o.json) {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(r.ToJson());
    j["amplification"] = {{"reference_length", amp.reference_length}, {"per_thruster", amp.per_thruster}};
    j["objective"] = ObjectiveText(table);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "thrustlut check: " << o.table << " (layout " << table.layout.name << ", sha256 "
              << table.layout_sha256 << ", " << table.generator << ", solver " << table.solver << ")\n"
              << "  PASS  schema, format version " << kTableFormatVersion << ", checksums, layout hash\n"
              << "  INFO  objective " << ObjectiveText(table) << "\n"
              << "  INFO  amplification (max |T_i| / |tau|_L, L = " << std::setprecision(4) << amp.reference_length
              << " m): " << amp.ToText(table.layout) << (amp.max() > kAmplificationWarning ? "  (extreme)" : "") << "\n"
              << r.ToText();
  }
  return r.pass() ? 0 : 1;
}

}  // namespace

void AddCheckCommand(CLI::App& app, Status* status) {
  auto o = std::make_shared<CheckOptions>();
  CLI::App* sub = app.add_subcommand(
      "check", "Verify a table file (schema, hash, matrices, KKT certificates), or measure its accuracy");
  sub->add_option("table", o->table, "HDF5 table file")->required();
  AddTableLoadOptions(sub, &o->load);
  sub->add_flag("--accuracy", o->accuracy,
                "Compare the runtime's allocation with the exact QP at random tau in the box");
  sub->add_option("--samples", o->samples, "Nodes re-solved (default 200), or tau sampled with --accuracy (default 10000)")
      ->check(CLI::Range(1L, 100000000L));
  sub->add_option("--seed", o->seed, "Seed of the sample")->capture_default_str();
  sub->add_flag("--json", o->json, "Print the report as JSON");
  sub->add_option("--hysteresis", o->hysteresis,
                  "Combination sets: the allocator's hysteresis margin h in [0, 0.5] for the sampled series")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  sub->add_flag("--strict", o->strict,
                "Unit slips in the stored layout (as generate --strict) are errors: exit 2 before checking "
                "(default: warnings on stderr)");
  sub->add_option("--layout", o->layout,
                  "Instead: verify that the table was generated from this layout file (layout sha256; exit 1 "
                  "naming the first differing field when not)");
  sub->add_option("--max-suboptimality", o->max_suboptimality,
                  "--accuracy: exit 1 when the mean sub-optimality of the in-box sample exceeds this")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--max-suboptimality-p99", o->max_suboptimality_p99,
                  "--accuracy: exit 1 when its 99th percentile exceeds this")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--max-force-error", o->max_force_error,
                  "--accuracy: exit 1 when the largest relative force error (ok/scaled samples) exceeds this")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->callback([o, status] { status->exit_code = RunCheck(*o); });
}

}  // namespace thrustlut::cli
