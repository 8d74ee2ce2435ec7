// Fuzz target: bytes -> a temporary file -> the HDF5 table loader (thrustlut::LoadTable).
// A damaged file must be refused with an InputError naming the file and what is wrong; nothing else
// may escape, crash, leak or trip a sanitizer. A file the loader accepts must give a TableView that
// validates and allocates finite commands (the loader's checks imply the view's). Whether it
// accepts or refuses, the loader must leave no HDF5 identifier open (H5Fget_obj_count): so a leak
// that LeakSanitizer reports inside HDF5 is HDF5's own (tests/sanitizers/lsan.supp).
//
// The HDF5 library reads the file; it is not instrumented, so the sanitizers check this project's
// code and what HDF5 hands back to it. Seed corpus: tests/fuzz/corpus/table_loader/ (small real
// tables of every fixture kind and format version, see tests/fuzz/make_seed_tables.sh).
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <hdf5.h>

#include "thrustlut/allocator.hpp"
#include "thrustlut/table_io.hpp"

namespace {

std::string TempPath() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/thrustlut-fuzz-" + std::to_string(getpid()) + ".h5";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = TempPath();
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
  thrustlut::Table table;
  bool refused = false;
  try {
    table = thrustlut::LoadTable(path, options);
  } catch (const thrustlut::InputError&) {
    refused = true;  // with a message
  }
  std::remove(path.c_str());
  const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open != 0) {
    std::fprintf(stderr, "the loader left %ld HDF5 identifiers open\n", static_cast<long>(open));
    std::abort();
  }
  if (refused) return 0;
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
