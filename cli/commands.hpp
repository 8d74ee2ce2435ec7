// Subcommands of the thrustlut executable. Each component's command lives in its own file and is
// added to the app by one function; main.cpp only wires them.
//
// Exit codes: 0 success; 1 the command ran and found a problem (check failed, malformed rows);
// 2 bad input (command line, layout or table file), with a message naming file, field, value, rule.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

#include "thrustlut/table_io.hpp"

namespace thrustlut::sim {
struct FailureMetrics;
}

namespace thrustlut::cli {

/// Set by a command when it finishes with a non-zero exit code without throwing.
struct Status {
  int exit_code = 0;
};

void AddGenerateCommand(CLI::App& app, Status* status);
void AddCheckCommand(CLI::App& app, Status* status);
void AddAllocateCommand(CLI::App& app, Status* status);
void AddAttainableCommand(CLI::App& app, Status* status);
/// `capability` (capability/, docs/capability.md).
void AddCapabilityCommand(CLI::App& app, Status* status);
void AddSimulateCommand(CLI::App& app, Status* status);
/// `simulate dp` (sim/, paper 001 §3) and `simulate autopilot` (sim/, paper 000), added to `simulate`.
void AddSimulateDpCommand(CLI::App& simulate, Status* status);
void AddSimulateAutopilotCommand(CLI::App& simulate, Status* status);

/// Runs a CLI11 app: parse errors and InputError exit 2, other errors 1. Prints to stderr.
int Run(CLI::App& app, const Status& status, int argc, char** argv);

/// Throws InputError if the folder that would hold `path` is missing or not writable (checked
/// before long work starts, so that it is not lost at the end).
void RequireWritableFolder(const std::string& path, const std::string& option);

/// A byte count as given on the command line: a number with an optional suffix K, M, G or T
/// (binary: 2^10 ... 2^40; "2G", "512M", "1000"). Throws InputError naming the option.
std::uint64_t ParseByteSize(const std::string& text, const std::string& option);
/// Bytes as a short text with a binary unit ("1.5 GiB", "812 MiB", "3.2 KiB", "17 B").
std::string FormatBytes(std::uint64_t bytes);

/// Unit slips (thrustlut/layout_warnings.hpp) of `layout`, one line each on stderr, prefixed by
/// `prefix` ("thrustlut generate") and naming `where` (the layout file, or the table and its stored
/// layout); `layout_file` (may be empty) is read for the line of each unit. With `strict` the
/// lines say "error" and an InputError follows (exit 2) saying what it stopped (`stopped`: "nothing
/// written", "not checked").
void ReportUnitSlips(const std::string& prefix, const std::string& where, const std::string& layout_file,
                     const Layout& layout, bool strict, const std::string& stopped);

/// The table-loading options of every command that loads tables: --max-table-bytes TEXT (empty:
/// LoadOptions' default) and --untrusted. AddTableLoadOptions declares them; TableLoadOptions turns
/// them into LoadOptions (a bad size is a usage error).
struct TableLoadFlags {
  std::string max_table_bytes;
  bool untrusted = false;
};
/// `simulate dp --vessel FILE` (sim/, docs/vessels.md): a vessel file's model, a scenario, one allocator.
struct VesselRunOptions {
  std::string vessel, scenario, allocator = "lut", table, out;
  TableLoadFlags load;
  double duration = 0.0;    ///< s, 0: the scenario's
  std::string anti_windup;  ///< "on" / "off" / empty: the scenario's
  long long seed = -1;      ///< -1: the scenario's
  std::string layout;       ///< another layout for the vessel (empty: the vessel file's)
  double hysteresis = 0.05;  ///< a combination set's (CombinationOptions)
  int jobs = 0;
  bool quiet = false;
  std::string fail;                 ///< --fail GROUP@T (empty: the scenario's failure, if any)
  double detect_delay = -1.0;       ///< --detect-delay S (< 0: the scenario's, default 1 s)
  bool no_switch = false;           ///< --no-switch: lut keeps the intact table after the failure
};
void RunVesselSimulation(const VesselRunOptions& o);
/// The summary line of a failure in the loop ("  failure of G at T s (told at ...): ...\n").
std::string FailureLine(const sim::FailureMetrics& f);
/// --fail GROUP@T: the group and the time (InputError unless a name, '@' and a time in [0, duration)).
void ParseFailOption(const std::string& text, double duration, std::string* group, double* t);

void AddTableLoadOptions(CLI::App* sub, TableLoadFlags* flags);
LoadOptions TableLoadOptions(const TableLoadFlags& flags);

/// The index in `set` of the configuration --configuration names (`name`; empty: 0, the intact
/// one). An unknown name throws InputError naming the option, the value, the table file and the
/// configurations it has (allocate and attainable share it).
int FindConfiguration(const FailureSet& set, const std::string& name, const std::string& table);

}  // namespace thrustlut::cli
