// Fuzz targets: bytes -> a temporary file -> the HDF5 table loader (thrustlut::LoadTable).
//
// fuzz_table_loader loads in this process (LoadOptions::untrusted, not isolated): the fastest way to
// exercise the loader's own code, where a crash inside HDF5 stops the run (scripts/fuzz-campaign
// triages those and goes on). fuzz_table_loader_isolated (THRUSTLUT_FUZZ_ISOLATED) fuzzes what
// `--untrusted` runs: LoadOptions::isolate, where HDF5 reads the file first in a child process. Its
// contract is stronger: nothing may crash or hang this process, whatever HDF5 does. A sanitizer
// report in the child is kept apart: the child writes it (ASan's report callback) to a file that
// this process reads after the load; a report whose innermost frame outside the sanitizer runtime
// and libc is in libhdf5 is HDF5's (counted, and the load was refused); any other is this
// project's, and aborts the run as a finding. The child writes no libFuzzer artifact: its crash is
// the refusal under test, not a finding (and a crash-<sha1> of it would land in the current folder
// when the target replays files without -artifact_prefix).
// A damaged file must be refused with an InputError naming the file and what is wrong; nothing else
// may escape, crash, leak or trip a sanitizer. A file the loader accepts must give a TableView that
// validates and allocates finite commands (the loader's checks imply the view's). Whether it
// accepts or refuses, the loader must leave no HDF5 identifier open (H5Fget_obj_count): so a leak
// that LeakSanitizer reports inside HDF5 is HDF5's own (tests/sanitizers/lsan.supp).
//
// The HDF5 library reads the file; it is not instrumented, so the sanitizers check this project's
// code and what HDF5 hands back to it. Seed corpus: tests/fuzz/corpus/table_loader/ (small real
// tables of every fixture kind and format version, see tests/fuzz/make_seed_tables.sh).
#include <pthread.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <hdf5.h>

#include <memory>

#include "thrustlut/allocator.hpp"
#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/table_io.hpp"

namespace {

std::string TempPath(const char* suffix) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/thrustlut-fuzz-" + std::to_string(getpid()) + suffix;
}

#ifdef THRUSTLUT_FUZZ_ISOLATED
// Where a child's sanitizer report goes: set once, before any fork, so the child writes where the
// parent reads.
std::string& ReportPath() {
  static std::string path = TempPath(".report");
  return path;
}

extern "C" void __asan_set_error_report_callback(void (*callback)(const char*));
extern "C" void __sanitizer_set_death_callback(void (*callback)(void));

// The actions of the crash signals before libFuzzer's driver (main) installs its handlers: the
// sanitizer runtime's (installed before any static initialiser runs) or the defaults.
constexpr int kCrashSignals[] = {SIGSEGV, SIGBUS, SIGABRT, SIGILL, SIGFPE};
struct sigaction g_before_fuzzer[sizeof kCrashSignals / sizeof kCrashSignals[0]];
const bool g_saved_before_fuzzer = [] {
  for (size_t i = 0; i < sizeof kCrashSignals / sizeof kCrashSignals[0]; ++i)
    sigaction(kCrashSignals[i], nullptr, &g_before_fuzzer[i]);
  return true;
}();

// In the child, libFuzzer's death callback and its crash-signal handlers would treat the child's
// crash as the fuzzer's own: write crash-<sha1> (under -artifact_prefix, or into the current
// folder), print final statistics and exit. E.g. without ASan's handle_abort, the parent's SIGABRT
// on a time-out reaches libFuzzer's SIGABRT handler in the child (seen: a run over a folder holding
// tests/fuzz/hdf5-findings/h5fopen-2gb-allocation wrote crash-1e8e43cd... into the current folder).
// The child drops the callback and restores the actions from before libFuzzer (ASan's, or the
// defaults), so it dies with its sanitizer report only and the parent sees the signal.
void LeaveLibFuzzerInChild() {
  __sanitizer_set_death_callback(nullptr);
  for (size_t i = 0; i < sizeof kCrashSignals / sizeof kCrashSignals[0]; ++i)
    sigaction(kCrashSignals[i], &g_before_fuzzer[i], nullptr);
}

void SaveReport(const char* report) {
  if (std::FILE* f = std::fopen(ReportPath().c_str(), "w")) {
    std::fputs(report, f);
    std::fclose(f);
  }
}

// The innermost stack frame of a sanitizer report that is not the sanitizer runtime, libFuzzer or
// libc: whether it lies in libhdf5. The runtime, its interceptors (strdup, memcpy, ...) and
// libFuzzer are linked into this executable without source lines ("(.../fuzz_table_loader_isolated+0x");
// project code has its source line.
bool InnermostFrameIsHdf5(const std::string& report) {
  static const char* const kSkip[] = {"/fuzz_table_loader_isolated+0x", "__interceptor_", "__asan", "__sanitizer",
                                      "__lsan", "__ubsan", "fuzzer::", "libc.so", "sysdeps", "nptl", " in raise ",
                                      " in abort "};
  size_t at = 0;
  while ((at = report.find("    #", at)) != std::string::npos) {
    const size_t end = report.find('\n', at);
    const std::string line = report.substr(at, end == std::string::npos ? std::string::npos : end - at);
    at = end == std::string::npos ? report.size() : end;
    bool skip = false;
    for (const char* k : kSkip) skip = skip || line.find(k) != std::string::npos;
    if (!skip) return line.find("libhdf5") != std::string::npos;
  }
  return false;
}
#endif

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = TempPath(".h5");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  if (std::fclose(f) != 0) std::abort();
  // As for a file from elsewhere (check --untrusted): variable-length strings are refused before
  // HDF5 reads them (its global-heap reader is unsafe on crafted files). The array limit is lowered
  // from 4 GiB to 64 MiB so that a lying shape is refused without allocating gigabytes (the seeds need
  // under 100 KiB; the limit logic itself is what table_io_test checks).
  thrustlut::LoadOptions options;
  options.untrusted = true;
  options.max_bytes = std::uint64_t{64} << 20;
#ifdef THRUSTLUT_FUZZ_ISOLATED
  static const bool installed = (__asan_set_error_report_callback(SaveReport), std::remove(ReportPath().c_str()),
                                 pthread_atfork(nullptr, nullptr, LeaveLibFuzzerInChild), true);
  (void)installed;
  (void)g_saved_before_fuzzer;
  options.isolate = true;
  options.isolate_seconds = 10.0;  // under libFuzzer's -timeout=20
#endif
  thrustlut::Table table;
  thrustlut::TableSet set;
  bool refused = false;
  bool is_set = false;
  try {
    // A combination set (format 3) goes to its own loader, as the commands do.
    int version = 0;
    try {
      version = thrustlut::TableFileVersion(path, options);
    } catch (const thrustlut::InputError&) {
    }
    is_set = version == thrustlut::kTableSetFormatVersion;
    if (is_set) {
      set = thrustlut::LoadTableSet(path, options);
    } else {
      table = thrustlut::LoadTable(path, options);
    }
  } catch (const thrustlut::InputError&) {
    refused = true;  // with a message
  }
  std::remove(path.c_str());
#ifdef THRUSTLUT_FUZZ_ISOLATED
  if (std::FILE* r = std::fopen(ReportPath().c_str(), "r")) {  // the child died with a sanitizer report
    std::string report;
    char buf[4096];
    size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, r)) > 0) report.append(buf, n);
    std::fclose(r);
    std::remove(ReportPath().c_str());
    if (!InnermostFrameIsHdf5(report)) {
      std::fprintf(stderr, "the isolated reader's child has a sanitizer report outside HDF5:\n%s\n", report.c_str());
      std::abort();
    }
    if (!refused) {
      std::fprintf(stderr, "the child crashed inside HDF5 but the load was not refused\n");
      std::abort();
    }
  }
#endif
  const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open != 0) {
    std::fprintf(stderr, "the loader left %ld HDF5 identifiers open\n", static_cast<long>(open));
    std::abort();
  }
  if (refused) return 0;
  if (is_set) {
    // An accepted set must give a runtime set that validates and allocates finite commands.
    const std::unique_ptr<thrustlut::TableSetRuntime> runtime = set.Runtime();
    thrustlut::TableSetCheck check;
    thrustlut::CombinationAllocator allocator(runtime->data, {}, &check);
    if (!check.ok()) {
      std::fprintf(stderr, "loaded set refused by the runtime: %s (table %d)\n", thrustlut::ToString(check.error), check.table);
      std::abort();
    }
    thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
    const double tau[3] = {1.0, -2.0, 3.0};
    double produced[3];
    allocator.Allocate(tau, cmd, produced);
    if (!std::isfinite(produced[0] + produced[1] + produced[2])) std::abort();
    return 0;
  }
  thrustlut::TableCheck check;
  const thrustlut::TableView view = thrustlut::TableView::Create(table.Data(), &check);
  if (!check.ok()) {
    std::fprintf(stderr, "loaded table refused by the view: %s: %s (index %ld)\n", check.field,
                 thrustlut::ToString(check.error), check.index);
    std::abort();
  }
  thrustlut::Allocator allocator(view);
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  const double taus[3][3] = {{0.0, 0.0, 0.0}, {view.upper(0) * 0.5, view.lower(1) * 0.25, view.upper(2) * 0.75},
                             {view.upper(0) * 3.0, 0.0, view.lower(2) * 2.0}};
  for (const auto& tau : taus) {
    double produced[3];
    (void)allocator.Allocate(tau, cmd, produced);
    for (int i = 0; i < view.thrusters(); ++i) {
      if (!std::isfinite(cmd[i].thrust) || !std::isfinite(cmd[i].theta) || !std::isfinite(cmd[i].speed)) std::abort();
    }
  }
  return 0;
}
