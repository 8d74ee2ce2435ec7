#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <vector>

#include "commands.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/layout_warnings.hpp"

namespace thrustlut::cli {

int Run(CLI::App& app, const Status& status, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help, version or the parse error
    return rc == 0 ? 0 : 2;
  } catch (const InputError& e) {
    std::cout.flush();
    std::cerr << app.get_name() << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cout.flush();
    std::cerr << app.get_name() << ": error: " << e.what() << "\n";
    return 1;
  }
  return status.exit_code;
}

void RequireWritableFolder(const std::string& path, const std::string& option) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (access(dir.c_str(), W_OK) != 0) {
    throw InputError(option + " = '" + path + "': folder '" + dir + "' does not exist or is not writable");
  }
}

std::uint64_t ParseByteSize(const std::string& text, const std::string& option) {
  const std::string rule = option + " = '" + text + "': must be a positive number of bytes, optionally with K, M, G or T";
  size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw InputError(rule);
  }
  std::string suffix = text.substr(used);
  if (suffix.size() == 2 && (suffix[1] == 'B' || suffix[1] == 'b')) suffix.pop_back();
  if (suffix.size() == 3 && suffix.substr(1) == "iB") suffix = suffix.substr(0, 1);
  double scale = 1.0;
  if (suffix == "K" || suffix == "k") {
    scale = 1024.0;
  } else if (suffix == "M" || suffix == "m") {
    scale = 1024.0 * 1024.0;
  } else if (suffix == "G" || suffix == "g") {
    scale = 1024.0 * 1024.0 * 1024.0;
  } else if (suffix == "T" || suffix == "t") {
    scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  } else if (!suffix.empty() && suffix != "B" && suffix != "b") {
    throw InputError(rule);
  }
  const double bytes = value * scale;
  if (!(bytes >= 1.0) || !std::isfinite(bytes) || bytes > 1.8e19) throw InputError(rule);
  return static_cast<std::uint64_t>(bytes);
}

namespace {

// The line of `file` naming the unit ("name: <unit>" followed by a delimiter), 0 if none.
int LineOfUnit(const std::vector<std::string>& lines, const std::string& unit) {
  for (size_t k = 0; k < lines.size(); ++k) {
    for (const std::string& key : {std::string("name: ") + unit, std::string("name: \"") + unit + "\"",
                                   std::string("name: '") + unit + "'"}) {
      const size_t at = lines[k].find(key);
      if (at == std::string::npos) continue;
      const size_t end = at + key.size();
      const char next = end < lines[k].size() ? lines[k][end] : ' ';
      if (next == ' ' || next == ',' || next == '}' || next == '#' || next == '\r') return static_cast<int>(k + 1);
    }
  }
  return 0;
}

}  // namespace

void ReportUnitSlips(const std::string& prefix, const std::string& where, const std::string& layout_file,
                     const Layout& layout, bool strict, const std::string& stopped) {
  const std::vector<LayoutWarning> found = FindLayoutWarnings(layout);
  if (found.empty()) return;
  std::vector<std::string> lines;
  if (!layout_file.empty()) {
    std::ifstream in(layout_file);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  std::cout.flush();
  for (const LayoutWarning& w : found) {
    std::string at = where;
    if (!w.units.empty() && !lines.empty()) {
      const int line = LineOfUnit(lines, layout.thrusters[static_cast<size_t>(w.units.front())].name);
      if (line > 0) at += ":" + std::to_string(line);
    }
    std::cerr << prefix << ": " << (strict ? "error" : "warning") << ": " << at << ": " << w.Text() << "\n";
  }
  if (strict) {
    throw InputError(where + ": " + std::to_string(found.size()) + (found.size() == 1 ? " unit slip" : " unit slips") +
                     " above, an error with --strict (" + stopped + ")");
  }
}

std::string FormatBytes(std::uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : (v < 10.0 ? "%.1f %s" : "%.0f %s"), v, units[u]);
  return buf;
}

void AddTableLoadOptions(CLI::App* sub, TableLoadFlags* flags) {
  sub->add_option("--max-table-bytes", flags->max_table_bytes,
                  "Refuse table files whose declared arrays need more memory than this (K, M, G, T suffixes; "
                  "default 4G), checked before anything is allocated");
  sub->add_flag("--untrusted", flags->untrusted,
                "The table comes from elsewhere: refuse variable-length strings before HDF5 reads them (HDF5 "
                "1.10 reads them unsafely from crafted files; tables from older thrustlut versions have them), "
                "and read the file first in a child process with a 60 s limit, so that a crash or hang inside "
                "HDF5 becomes a refusal");
}

LoadOptions TableLoadOptions(const TableLoadFlags& flags) {
  LoadOptions options;
  if (!flags.max_table_bytes.empty()) options.max_bytes = ParseByteSize(flags.max_table_bytes, "--max-table-bytes");
  options.untrusted = flags.untrusted;
  options.isolate = flags.untrusted;
  return options;
}

int FindConfiguration(const FailureSet& set, const std::string& name, const std::string& table) {
  const int k = name.empty() ? 0 : set.Find(name);
  if (k >= 0) return k;
  std::string names;
  for (const FailureConfiguration& c : set.configurations) names += (names.empty() ? "" : ", ") + c.name;
  throw InputError("--configuration = '" + name + "': " + table + " has no such configuration (it has " + names + ")");
}

}  // namespace thrustlut::cli
