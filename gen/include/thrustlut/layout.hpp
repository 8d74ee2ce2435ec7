// Thruster layout files (YAML): parsing and validation. docs/allocation.md#frame, docs/formats.md.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace thrustlut {

/// Bad user input (layout file, table file, command-line value). The CLI exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One azimuth thruster. Angles in radians (the YAML file gives degrees).
struct Thruster {
  std::string name;
  double x = 0.0;                   ///< m, forward positive
  double y = 0.0;                   ///< m, starboard positive
  double mount_angle = 0.0;         ///< delta_i0, rad, in (-pi, pi]
  double max_swing = 0.0;           ///< theta_bar_i, rad, in (0, pi/2]
  double thrust_coefficient = 0.0;  ///< k_i in T = k n|n|, > 0
};

/// One grid axis: `points` evenly spaced values from `min` to `max` (min < 0 < max).
struct GridAxis {
  double min = -1.0;
  double max = 1.0;
  int points = 33;
  /// The node values; the first is exactly min and the last exactly max.
  std::vector<double> Values() const;
};

struct Grid {
  GridAxis X, Y, N;
};

/// A validated layout.
struct Layout {
  std::string name;         ///< [a-z][a-z0-9_-]*: file stem and (with '-' -> '_') C++ namespace
  std::string description;  ///< free text, may be empty
  std::vector<Thruster> thrusters;
  Grid grid;
  std::string source;  ///< file name (without folder) it was read from, for banners and messages
};

inline constexpr int kMinLayoutThrusters = 2;
inline constexpr int kMaxLayoutThrusters = 16;

/// Reads and validates a layout file. Throws InputError "file:line: field = value: rule".
/// Does not check the rank of the allocation matrix (AllocationModel does).
Layout LoadLayout(const std::string& path);

/// Same, from YAML text; `source` (a path) names it in messages; Layout::source is its file name.
Layout ParseLayout(const std::string& yaml_text, const std::string& source);

/// Checks every range rule of an already built layout (used for layouts read from table files).
/// Throws InputError naming `source`, the field, the value and the rule.
void ValidateLayout(const Layout& layout);

/// The C++ identifier the layout name becomes ('-' replaced by '_').
std::string CppIdentifier(const std::string& layout_name);

/// Degrees to radians as every component converts them.
double DegToRad(double deg);
double RadToDeg(double rad);

}  // namespace thrustlut
