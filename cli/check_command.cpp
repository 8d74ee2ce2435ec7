// thrustlut check FILE.h5 [--accuracy]: verify a table file (issue 2 §5) or measure how well the
// runtime reproduces the exact QP from it (issue 3 §3).
#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "thrustlut/accuracy.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::cli {
namespace {

struct CheckOptions {
  std::string table;
  std::string max_table_bytes;  // --max-table-bytes, empty: LoadOptions default
  bool accuracy = false;
  long samples = -1;
  std::uint64_t seed = 1;
  bool json = false;
};

int RunCheck(const CheckOptions& o) {
  const LoadOptions load = TableLoadOptions(o.max_table_bytes);  // a bad value is a usage error (exit 2)
  Table table;
  try {
    table = LoadTable(o.table, load);
  } catch (const InputError& e) {
    // The finding of a check, not a usage error: report it and exit 1.
    if (o.json) {
      nlohmann::ordered_json j;
      j["pass"] = false;
      j["error"] = e.what();
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << "  FAIL  " << e.what() << "\ntable refused\n";
    }
    return 1;
  }
  if (o.accuracy) {
    AccuracyOptions a;
    a.samples = o.samples > 0 ? o.samples : 10000;
    a.seed = o.seed;
    const AccuracyReport r = EvaluateAccuracy(table, a);
    std::cout << (o.json ? r.ToJson() + "\n" : r.ToText());
    return 0;
  }
  const CheckReport r = CheckTable(table, o.samples > 0 ? o.samples : 200, o.seed);
  if (o.json) {
    std::cout << r.ToJson() << "\n";
  } else {
    std::cout << "thrustlut check: " << o.table << " (layout " << table.layout.name << ", sha256 "
              << table.layout_sha256 << ", " << table.generator << ", solver " << table.solver << ")\n"
              << "  PASS  schema, format version " << kTableFormatVersion << ", checksums, layout hash\n"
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
  AddMaxTableBytesOption(sub, &o->max_table_bytes);
  sub->add_flag("--accuracy", o->accuracy,
                "Compare the runtime's allocation with the exact QP at random tau in the box");
  sub->add_option("--samples", o->samples, "Nodes re-solved (default 200), or tau sampled with --accuracy (default 10000)")
      ->check(CLI::Range(1L, 100000000L));
  sub->add_option("--seed", o->seed, "Seed of the sample")->capture_default_str();
  sub->add_flag("--json", o->json, "Print the report as JSON");
  sub->callback([o, status] { status->exit_code = RunCheck(*o); });
}

}  // namespace thrustlut::cli
