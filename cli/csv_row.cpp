#include "csv_row.hpp"

#include <cstdlib>
#include <sstream>
#include <vector>

namespace thrustlut::cli {

std::string TrimBlanks(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

bool ParseTauRow(const std::string& line, double tau[3], std::string* why) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) fields.push_back(TrimBlanks(f));
  if (!line.empty() && line.back() == ',') fields.emplace_back("");
  if (fields.size() != 3) {
    *why = "expected 3 fields X,Y,N, got " + std::to_string(fields.size());
    return false;
  }
  static const char* kNames[3] = {"X", "Y", "N"};
  for (int k = 0; k < 3; ++k) {
    const std::string& text = fields[static_cast<size_t>(k)];
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size()) {
      *why = std::string(kNames[k]) + " = '" + text + "' is not a number";
      return false;
    }
    tau[k] = v;  // out-of-range values become +-inf (strtod), which allocate() reports as invalid
  }
  return true;
}

}  // namespace thrustlut::cli
