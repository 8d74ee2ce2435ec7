// thrustlut simulate dp --vessel: your own vessel in the DP loop (issue 21; docs/vessels.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "thrustlut/atomic_file.hpp"
#include "thrustlut/sim/vessel_dp.hpp"
#include "thrustlut/failure_set_builder.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_set_builder.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::cli {

std::string FailureLine(const sim::FailureMetrics& f) {
  char recovered[64];
  if (std::isnan(f.recovery_time)) {
    std::snprintf(recovered, sizeof recovered, "not recovered by the end");
  } else if (f.recovery_time == 0.0) {
    std::snprintf(recovered, sizeof recovered, "within tolerance throughout");
  } else {
    std::snprintf(recovered, sizeof recovered, "recovered %.4g s after", f.recovery_time);
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "  failure of %s at %.4g s (told at %.4g s: %s): excursion %.4g m, %.4g rad; %s; saturated %.4g s after\n",
                f.group.c_str(), f.t, f.detected_t, f.response.empty() ? "no change" : f.response.c_str(),
                f.position_excursion, f.heading_excursion, recovered, f.saturated_time);
  return line;
}

void ParseFailOption(const std::string& text, double duration, std::string* group, double* t) {
  const size_t at = text.rfind('@');
  char* end = nullptr;
  const double v = at == std::string::npos ? NAN : std::strtod(text.c_str() + at + 1, &end);
  if (at == std::string::npos || at == 0 || end == text.c_str() + at + 1 || *end != '\0' || !(v >= 0.0)) {
    throw InputError("--fail = '" + text + "': must be GROUP@T (a redundancy group and a time >= 0 s, e.g. bow@100)");
  }
  if (!(v < duration)) throw InputError("--fail = '" + text + "': " + std::to_string(v) + " s is after the end of the run");
  *group = text.substr(0, at);
  *t = v;
}

void RunVesselSimulation(const VesselRunOptions& o) {
  const sim::Vessel vessel = o.layout.empty() ? sim::LoadVessel(o.vessel) : sim::WithLayout(sim::LoadVessel(o.vessel), o.layout);
  sim::Scenario scenario = o.scenario.empty() ? sim::DefaultScenario() : sim::LoadScenario(o.scenario);
  if (o.scenario.empty()) scenario.name = "hold (no scenario file)";
  if (o.duration > 0.0) {
    // A shorter run simply ends before the later events.
    while (!scenario.events.empty() && scenario.events.back().t > o.duration) scenario.events.pop_back();
    scenario.duration = o.duration;
  }
  if (!o.anti_windup.empty()) scenario.controller.anti_windup = o.anti_windup == "on";
  if (!o.fail.empty()) ParseFailOption(o.fail, scenario.duration, &scenario.failure.group, &scenario.failure.t);
  if (o.detect_delay >= 0.0) scenario.failure.detect_delay = o.detect_delay;
  if ((o.detect_delay >= 0.0 || o.no_switch) && scenario.failure.group.empty()) {
    throw InputError(std::string(o.no_switch ? "--no-switch" : "--detect-delay") + ": no failure (give --fail GROUP@T)");
  }
  if (o.seed >= 0) scenario.seed = static_cast<unsigned>(o.seed);
  if (!o.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) throw InputError("--out = '" + o.out + "': cannot create the folder: " + ec.message());
    RequireWritableFolder(o.out + "/metrics.json", "--out");
  }

  // The table (or a layout with zones: its combination set): the one given, which must be the
  // vessel layout's, else generated in memory.
  std::string description;
  auto check_hash = [&](const std::string& made_for, const std::string& hash) {
    const std::string want = LayoutSha256(vessel.layout);
    if (hash != want) {
      throw InputError("--table = '" + o.table + "' was made for layout '" + made_for + "' (sha256 " + hash + ") but vessel '" +
                       vessel.name + "' uses layout " + vessel.layout_path + ", which hashes to " + want +
                       ": a table is only valid for the layout it was generated from");
    }
  };
  if (!o.quiet && o.table.empty()) {
    std::cerr << "simulate dp: generating the table of " << vessel.layout_path << " (use --table to reuse one)\n";
  }
  BuildOptions build;
  build.jobs = o.jobs;
  Table table;
  TableSet set;
  std::unique_ptr<TableSetRuntime> set_runtime;
  FailureSet failures;
  std::unique_ptr<FailureSetRuntime> failure_runtime;
  sim::DpPlant plant;
  std::unique_ptr<sim::DpAllocator> allocator;
  const int table_version = o.table.empty() ? 0 : TableFileVersion(o.table, TableLoadOptions(o.load));
  // A failure set from --table, or built from the vessel's layout.
  auto load_failures = [&] {
    if (!o.table.empty()) {
      failures = LoadFailureSet(o.table, TableLoadOptions(o.load));
      check_hash(failures.layout.name, failures.layout_sha256);
      description = "failure set " + o.table;
    } else {
      failures = BuildFailureSet(vessel.layout, build, nullptr);
      description = "failure set generated from " + vessel.layout_path;
    }
  };
  if (vessel.layout.pieced()) {
    if (o.allocator != "lut") {
      throw InputError("--allocator " + o.allocator + ": layout '" + vessel.layout.name + "' (" + vessel.layout_path +
                       ") has forbidden zones or sectors beyond 90 deg, which only the table's combination set serves");
    }
  }
  if (vessel.layout.pieced() && (!scenario.failure.group.empty() || table_version == kCombinationFailureSetFormatVersion)) {
    // A failure in the loop of a pieced layout: a combination set per configuration.
    load_failures();
    if (!failures.pieced()) throw InputError(o.table + ": a convex layout's failure set, but the vessel's layout is pieced");
    char what[64];
    std::snprintf(what, sizeof what, " (combination sets, hysteresis %g)", o.hysteresis);
    description += what;
    description += o.no_switch ? " (switching off: the intact set throughout)" : "";
    failure_runtime = failures.Runtime();
    plant.layout = failures.configurations[0].set.layout;
    plant.layout.redundancy_groups = failures.layout.redundancy_groups;
    allocator = sim::MakeFailureSetAllocator(failures, failure_runtime->set_data, o.hysteresis, !o.no_switch);
  } else if (vessel.layout.pieced()) {
    if (!o.table.empty()) {
      set = LoadTableSet(o.table, TableLoadOptions(o.load));
      check_hash(set.layout.name, set.layout_sha256);
      description = "combination set " + o.table;
    } else {
      set = BuildTableSet(vessel.layout, build, nullptr);
      description = "combination set generated from " + vessel.layout_path;
    }
    char what[64];
    std::snprintf(what, sizeof what, " (%zu tables, hysteresis %g)", set.tables.size(), o.hysteresis);
    description += what;
    set_runtime = set.Runtime();
    plant.layout = set.layout;
    allocator = sim::MakeSetAllocator(set_runtime->data, o.hysteresis);
  } else if (o.allocator == "lut" && (!scenario.failure.group.empty() ||
                                      table_version == kFailureSetFormatVersion)) {
    // A failure in the loop: the failure set (the intact table and one per group failure).
    load_failures();
    description += o.no_switch ? " (switching off: the intact table throughout)" : "";
    failure_runtime = failures.Runtime();
    plant.layout = failures.configurations[0].table.layout;
    plant.layout.redundancy_groups = failures.layout.redundancy_groups;
    TableCheck check;
    plant.table = TableView::Create(failures.configurations[0].table.Data(), &check);
    if (!check.ok()) throw InputError(description + ": " + check.field + ": " + ToString(check.error));
    allocator = sim::MakeFailureAllocator(failures, failure_runtime->data, !o.no_switch);
  } else {
    if (o.no_switch) throw InputError("--no-switch: applies to --allocator lut only");
    if (!o.table.empty()) {
      table = LoadTable(o.table, TableLoadOptions(o.load));
      check_hash(table.layout.name, table.layout_sha256);
      description = "table " + o.table;
    } else {
      table = BuildTable(vessel.layout, build, nullptr);
      description = "table generated from " + vessel.layout_path;
    }
    plant.layout = table.layout;
    plant.layout.redundancy_groups = vessel.layout.redundancy_groups;  // tables do not store the groups
    TableCheck check;
    plant.table = TableView::Create(table.Data(), &check);
    if (!check.ok()) throw InputError(description + ": " + check.field + ": " + ToString(check.error));
    allocator = sim::MakeVesselAllocator(o.allocator, plant, vessel, scenario.control_dt);
  }
  const sim::VesselDpResult result = sim::RunVesselDp(vessel, scenario, plant, *allocator);
  const std::string metrics = sim::VesselMetricsJson(result.metrics);
  if (!o.out.empty()) {
    WriteFileAtomically(o.out + "/timeseries.csv", sim::TimeseriesCsv({result.metrics.dp, result.samples},
                                                                      static_cast<int>(plant.layout.thrusters.size())));
    WriteFileAtomically(o.out + "/metrics.json", metrics + "\n");
  }
  if (!o.quiet) {
    const sim::VesselMetrics& m = result.metrics;
    char line[1024];
    std::snprintf(line, sizeof line,
                  "thrustlut simulate dp: vessel %s, scenario %s, allocator %s, %s\n"
                  "  rms x %.4g m, y %.4g m, psi %.4g rad; max position error %.4g m, heading %.4g rad\n"
                  "  saturated %.4g s, slew-limited %.4g s, energy %.6g, travel %.4g rad, allocation %.3g us/step (max %.3g)%s\n",
                  vessel.name.c_str(), scenario.name.c_str(), m.dp.allocator.c_str(), description.c_str(), m.dp.rms_error[0],
                  m.dp.rms_error[1], m.dp.rms_error[2], m.position_error_max, m.heading_error_max, m.dp.time_saturated,
                  m.slew_limited_time, m.energy, m.dp.azimuth_travel_total, 1e6 * m.allocation_time_mean,
                  1e6 * m.allocation_time_max, m.dp.diverged ? ", DIVERGED" : "");
    std::cout << line;
    if (vessel.layout.pieced()) {
      std::snprintf(line, sizeof line, "  combination switches %ld, thrust inside a zone %.4g s\n", m.combination_switches,
                    m.zone_thrust_time);
      std::cout << line;
    }
    if (o.allocator == "pinv") {
      double cond = 0.0;
      const std::vector<double> angles = sim::FixedPinvAngles(plant.layout, &cond);
      std::cout << "  pinv's fixed angles (deg from each mount):";
      for (size_t i = 0; i < angles.size(); ++i) {
        std::snprintf(line, sizeof line, " %s %.0f", plant.layout.thrusters[i].name.c_str(), angles[i] * 57.29577951308232);
        std::cout << line;
      }
      std::snprintf(line, sizeof line, "; condition number %.4g\n", cond);
      std::cout << line;
    }
    if (!m.dp.failure.group.empty()) std::cout << FailureLine(m.dp.failure);
    if (!o.out.empty()) std::cout << "wrote " << o.out << "\n";
  }
}

}  // namespace thrustlut::cli
