// Fuzz target: one CSV row -> the row parser of `thrustlut allocate` (cli/csv_row.hpp).
// A malformed row must be refused with a reason; an accepted row must round-trip: printing the
// three numbers as the command does (%.17g) and parsing that again gives the same doubles.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "csv_row.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  double tau[3];
  std::string why;
  if (!thrustlut::cli::ParseTauRow(line, tau, &why)) {
    if (why.empty()) std::abort();  // a refusal must say why
    return 0;
  }
  std::string printed;
  for (int k = 0; k < 3; ++k) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", tau[k]);
    printed += (k ? "," : "") + std::string(buf);
  }
  double again[3];
  if (!thrustlut::cli::ParseTauRow(printed, again, &why)) std::abort();
  for (int k = 0; k < 3; ++k) {
    const bool same = std::isnan(tau[k]) ? std::isnan(again[k]) : std::memcmp(&tau[k], &again[k], sizeof(double)) == 0;
    if (!same) std::abort();
  }
  return 0;
}
