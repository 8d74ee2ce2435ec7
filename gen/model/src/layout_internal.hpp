// Internal to thrustlut_model: what the layout parser (layout.cpp) and its rules for non-convex
// allowed sets (layout_rules.cpp) share: where each field was in the file, and how a broken rule
// is reported ("file:line: field = value: rule").
#pragma once

#include <string>
#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut::layout_internal {

inline constexpr double kPi = 3.14159265358979323846;
// Below this the sector's two edges are within 0.2 deg of one line: nearly parallel constraint rows
// that the exact active-set method cannot certify everywhere (docs/allocation.md#thin-sectors;
// generation at 0.05 deg failed on two of three committed limited layouts, 0.1 deg passed on all).
inline constexpr double kMinSwingDeg = 0.1;

// A double as it reads back exactly (17 significant digits).
std::string FormatValue(double v);

// Lines of each field, remembered so that range errors found after parsing can point at them.
struct Lines {
  int name = 0;
  std::vector<std::vector<int>> thruster;  // per thruster: name, x, y, mount, swing, k, max, idle, weight,
                                           // swing_weight, type, max_reverse_thrust, reverse_efficiency
  int grid[3][3] = {};                     // per axis: min, max, points
  int thrusters = 0;
  int polygon_chords = 0;
  int objective = 0;        // the objective key
  int grid_kind = 0;        // grid.kind
  int grid_radial = 0;      // grid.radial
  int objective_bias = 0;   // objective.bias
  std::string objective_bias_text;
  int grid_axis[3] = {};                   // line of each axis mapping
  // The numbers as written in the file (same order), so that messages quote them rather than a
  // degree-radian round trip (120 -> 119.99999999999999) or a 17-digit rendering (0.1).
  std::vector<std::vector<std::string>> thruster_text;
  std::string grid_text[3][2];
  std::vector<std::vector<int>> zones;  // per thruster: the line of each forbidden zone
  std::vector<std::vector<std::string>> zone_text;  // and its text "{from_deg: A, to_deg: B}"
};

// Throws InputError "source:line: path = value: rule" unless ok.
void Require(bool ok, int line, const std::string& source, const std::string& path, const std::string& value,
             const std::string& rule);

// Thruster i's field `field` (in the order of Lines::thruster): its line, and its number as the
// file wrote it (a layout built in code has neither: no line, the value rendered).
int ThrusterLine(const Lines& lines, size_t i, int field);
std::string ThrusterText(const Lines& lines, size_t i, int field, double value);
// "thrusters[i] ("NAME")", as messages name a thruster.
std::string ThrusterPath(const Layout& layout, int i);

// Thruster i's forbidden zones and wide sector (docs/allocation.md#combinations).
void ValidatePieces(const Layout& layout, int i, const Lines& lines, const std::string& source);

}  // namespace thrustlut::layout_internal
