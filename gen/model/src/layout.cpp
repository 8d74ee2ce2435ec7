#include "thrustlut/layout.hpp"

#include "layout_internal.hpp"
#include "thrustlut/pieces.hpp"
#include "thrustlut/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

namespace thrustlut {
using namespace layout_internal;  // NOLINT: the rules shared with layout_rules.cpp
namespace {

// Largest max_swing_deg below 90 that a layout may have (see ValidateWithLines).
constexpr double kMaxSwingGapDeg = 89.99;

const std::set<std::string> kCppKeywords = {
    "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break", "case",
    "catch", "char", "char16_t", "char32_t", "char8_t", "class", "co_await", "co_return", "co_yield",
    "compl", "concept", "const", "const_cast", "consteval", "constexpr", "constinit", "continue",
    "decltype", "default", "delete", "do", "double", "dynamic_cast", "else", "enum", "explicit",
    "export", "extern", "false", "float", "for", "friend", "goto", "if", "inline", "int", "long",
    "mutable", "namespace", "new", "noexcept", "not", "not_eq", "nullptr", "operator", "or", "or_eq",
    "private", "protected", "public", "register", "reinterpret_cast", "requires", "return", "short",
    "signed", "sizeof", "static", "static_assert", "static_cast", "struct", "switch", "template",
    "this", "thread_local", "throw", "true", "try", "typedef", "typeid", "typename", "union",
    "unsigned", "using", "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq"};





void ValidateName(const Layout& layout, const Lines& lines, const std::string& source) {
  const std::string& name = layout.name;
  bool name_ok = !name.empty() && name[0] >= 'a' && name[0] <= 'z';
  for (char ch : name) {
    name_ok = name_ok && ((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-');
  }
  Require(name_ok, lines.name, source, "name", "'" + name + "'",
          "must match [a-z][a-z0-9_-]* (it becomes a file stem and a C++ namespace)");
  Require(kCppKeywords.count(CppIdentifier(name)) == 0, lines.name, source, "name", "'" + name + "'",
          "must not be a C++ keyword (it becomes a C++ namespace)");
}

// "tunnel", "fixed unit": how messages name a fixed-axis thruster.
const char* AxialNoun(ThrusterType type) { return type == ThrusterType::kFixed ? "fixed unit" : "tunnel"; }

// Thruster i of type tunnel, fixed or azimuth-360 (docs/allocation.md#thruster-types): its fixed swing,
// the ratings along its axis (a tunnel both ways, a fixed unit ahead only), and the objectives these
// types support so far.
void ValidateThrusterType(const Layout& layout, int i, const Lines& lines, const std::string& source) {
  const Thruster& t = layout.thrusters[i];
  const std::string p = ThrusterPath(layout, i);
  auto line_of = [&](int field) { return ThrusterLine(lines, i, field); };
  auto shown = [&](int field, double value) { return ThrusterText(lines, i, field, value); };
  const std::string type = ToString(t.type);
  Require(layout.objective.kind != ObjectiveKind::kPower, line_of(10), source, p + ".type", type,
          std::string("objective ") + ToString(layout.objective.kind) +
              " supports type azimuth only (not supported yet for tunnel, azimuth-360 and fixed)");
  if (t.fixed_axis()) {
    Require(t.max_swing == 0.0, line_of(4), source, p + ".max_swing_deg", FormatValue(RadToDeg(t.max_swing)),
            std::string("a ") + AxialNoun(t.type) + " does not swing (leave max_swing_deg out: its axis is the mount)");
    Require(t.limited(), line_of(10), source, p + ".max_thrust", "(absent)",
            std::string("type ") + type + " needs max_thrust (its forward rating, force units)");
    Require(t.swing_weight == 1.0, line_of(9), source, p + ".swing_weight", shown(9, t.swing_weight),
            std::string("a ") + AxialNoun(t.type) + " has no thrust across its mount (leave swing_weight out)");
  }
  if (t.type == ThrusterType::kTunnel) {
    Require(std::isfinite(t.max_reverse_thrust) && t.max_reverse_thrust > 0.0, line_of(11), source,
            p + ".max_reverse_thrust", shown(11, t.max_reverse_thrust),
            "must be finite and > 0 (force units; default max_thrust)");
    Require(std::isfinite(t.reverse_efficiency) && t.reverse_efficiency > 0.0, line_of(12), source,
            p + ".reverse_efficiency", shown(12, t.reverse_efficiency),
            "must be finite and > 0 (reverse thrust per n|n| relative to forward; default 1)");
  } else {
    // Only a tunnel reverses: every other type has the neutral reverse values.
    const std::string rule = t.type == ThrusterType::kFixed ? "a fixed unit does not reverse (type tunnel does)"
                                                            : "applies to type tunnel only";
    Require(t.max_reverse_thrust == 0.0, line_of(11), source, p + ".max_reverse_thrust",
            shown(11, t.max_reverse_thrust), rule);
    Require(t.reverse_efficiency == 1.0, line_of(12), source, p + ".reverse_efficiency",
            shown(12, t.reverse_efficiency), rule);
  }
  if (t.type == ThrusterType::kAzimuth360) {
    Require(t.max_swing == kPi, line_of(4), source, p + ".max_swing_deg", FormatValue(RadToDeg(t.max_swing)),
            "an azimuth-360 turns freely (leave max_swing_deg out)");
  }
}

// Thruster i's position, angles, thrust coefficient and limits; `seen` collects the names.
void ValidateThruster(const Layout& layout, int i, const Lines& lines, const std::string& source,
                      std::set<std::string>* seen) {
  const Thruster& t = layout.thrusters[i];
  const std::string p = ThrusterPath(layout, i);
  auto line_of = [&](int field) { return ThrusterLine(lines, i, field); };
  auto shown = [&](int field, double value) { return ThrusterText(lines, i, field, value); };
  Require(!t.name.empty(), line_of(0), source, p + ".name", "''", "must not be empty");
  Require(seen->insert(t.name).second, line_of(0), source, p + ".name", "'" + t.name + "'", "duplicate thruster name");
  Require(std::isfinite(t.x), line_of(1), source, p + ".x", shown(1, t.x), "must be finite");
  Require(std::isfinite(t.y), line_of(2), source, p + ".y", shown(2, t.y), "must be finite");
  const double mount_deg = RadToDeg(t.mount_angle);
  Require(std::isfinite(t.mount_angle) && t.mount_angle > -kPi && t.mount_angle <= kPi, line_of(3), source,
          p + ".mount_angle_deg", shown(3, mount_deg), "must be in (-180, 180]");
  if (t.type != ThrusterType::kAzimuth) {
    ValidateThrusterType(layout, i, lines, source);
  } else {
  const double swing_deg = RadToDeg(t.max_swing);
  Require(std::isfinite(t.max_swing) && t.max_swing > 0.0 && t.max_swing <= kPi, line_of(4), source,
          p + ".max_swing_deg", shown(4, swing_deg),
          "must be in (0, 180] (beyond 90 the sector is not convex and is served by combination tables; a unit "
          "that turns freely is type azimuth-360)");
  Require(!(swing_deg < kMinSwingDeg), line_of(4), source, p + ".max_swing_deg", shown(4, swing_deg),
          "must be at least 0.1 (a thinner sector's edges are nearly parallel constraint rows, which the exact "
          "solver cannot certify; give the unit a swing of 0.1 or more, or make it type tunnel)");
  // Just short of 90 deg the sector's two edges are nearly the same half-plane: a point on the
  // wrong side of one of them violates it by ~cos^2, below what double precision certifies, while
  // the optimum moves by ~cos. Such a sector is 90 deg for every practical purpose.
  Require(!(t.max_swing > DegToRad(kMaxSwingGapDeg) && t.max_swing < kPi / 2), line_of(4), source,
          p + ".max_swing_deg", shown(4, swing_deg),
          "must be 90 or at most 89.99: closer to 90 the two edges of the sector cannot be told apart in "
          "double precision (use 90)");
  }
  if (t.type == ThrusterType::kAzimuth) {
    Require(t.max_reverse_thrust == 0.0, line_of(11), source, p + ".max_reverse_thrust",
            shown(11, t.max_reverse_thrust), "applies to type tunnel only");
    Require(t.reverse_efficiency == 1.0, line_of(12), source, p + ".reverse_efficiency",
            shown(12, t.reverse_efficiency), "applies to type tunnel only");
  }
  Require(std::isfinite(t.thrust_coefficient) && t.thrust_coefficient > 0.0, line_of(5), source,
          p + ".thrust_coefficient", shown(5, t.thrust_coefficient), "must be > 0");
  // max_thrust: absent (infinity) or finite and > 0; NaN fails both comparisons.
  Require(t.max_thrust > 0.0 && !std::isnan(t.max_thrust), line_of(6), source, p + ".max_thrust",
          shown(6, t.max_thrust), "must be > 0 (force units; leave the key out for an unlimited thruster)");
  Require(std::isfinite(t.idle_thrust) && t.idle_thrust >= 0.0, line_of(7), source, p + ".idle_thrust",
          shown(7, t.idle_thrust), "must be finite and >= 0 (force units)");
  Require(!(t.limited() && t.idle_thrust >= t.max_thrust), line_of(7), source, p + ".idle_thrust",
          shown(7, t.idle_thrust), "must be below max_thrust");
}


// Thruster i's weights in the objective (1 = the paper's).
void ValidateThrusterWeights(const Layout& layout, int i, const Lines& lines, const std::string& source) {
  const Thruster& t = layout.thrusters[i];
  const std::string p = ThrusterPath(layout, i);
  auto line_of = [&](int field) { return ThrusterLine(lines, i, field); };
  auto shown = [&](int field, double value) { return ThrusterText(lines, i, field, value); };
  const bool power = layout.objective.kind == ObjectiveKind::kPower;
  Require(std::isfinite(t.weight) && t.weight > 0.0, line_of(8), source, p + ".weight", shown(8, t.weight),
          "must be finite and > 0 (1 = the paper's objective)");
  Require(t.weight == 1.0 || !power, line_of(8), source, p + ".weight", shown(8, t.weight),
          "applies to objective quadratic and biased only (the power objective weighs each unit by its "
          "thrust coefficient)");
  Require(std::isfinite(t.swing_weight) && t.swing_weight > 0.0, line_of(9), source, p + ".swing_weight",
          shown(9, t.swing_weight), "must be finite and > 0 (1 = the paper's objective)");
  Require(t.swing_weight == 1.0 || !power, line_of(9), source, p + ".swing_weight", shown(9, t.swing_weight),
          "applies to objective quadratic and biased only");
}

// Objective biased: the level, the pattern, and the grid kind it needs.
void ValidateBiasedObjective(const Layout& layout, const Lines& lines, const std::string& source) {
  const Objective& objective = layout.objective;
  if (objective.kind != ObjectiveKind::kBiased) return;
  const int n = static_cast<int>(layout.thrusters.size());
  const std::string bias_text =
      lines.objective_bias_text.empty() ? FormatValue(objective.bias) : lines.objective_bias_text;
  Require(std::isfinite(objective.bias) && objective.bias >= 0.0, lines.objective_bias, source, "objective.bias",
          bias_text, "must be finite and >= 0 (force units: the largest thrust of b B)");
  Require(objective.pattern.empty() || objective.pattern.size() == 2 * static_cast<size_t>(n), lines.objective,
          source, "objective.pattern", std::to_string(objective.pattern.size()) + " numbers",
          "must have 2 numbers (T~x, T~y in the mounting frame) per thruster: " + std::to_string(2 * n));
  for (double v : objective.pattern) {
    Require(std::isfinite(v), lines.objective, source, "objective.pattern", FormatValue(v), "must be finite");
  }
  // Without thrust limits the allocation is homogeneous in (tau, b) jointly, and one shell table
  // over directions x (|tau| : b) serves every demand and every run-time level; with limits it is
  // not, and a box table holds the layout's level (docs/allocation.md#biased-tables).
  Require(layout.limited() || layout.grid.kind == GridKind::kShells, lines.grid_kind, source, "grid.kind",
          ToString(layout.grid.kind),
          "must be shells for objective biased without thrust limits (the bias-shell table serves every demand "
          "and every run-time bias level: grid: {kind: shells, face_points: M, shells: K})");
  Require(!layout.limited() || layout.grid.kind == GridKind::kBox || layout.grid.radial == Radial::kCapacityFraction,
          lines.grid_kind, source, "grid.kind", ToString(layout.grid.kind),
          "must be box, or shells with radial capacity-fraction, for objective biased with thrust limits (the table "
          "holds the layout's bias level)");
}

// grid.radial capacity-fraction: the levels are fractions of each direction's capacity, which is
// finite only when every thruster is limited (docs/allocation.md#capacity-shells).
void ValidateRadial(const Layout& layout, const Lines& lines, const std::string& source) {
  if (layout.grid.radial != Radial::kCapacityFraction) return;
  Require(layout.grid.kind == GridKind::kShells, lines.grid_radial, source, "grid.radial", ToString(layout.grid.radial),
          "applies to grid.kind shells only");
  std::string unlimited;
  for (const Thruster& t : layout.thrusters) {
    if (!t.limited() && unlimited.empty()) unlimited = t.name;
  }
  Require(unlimited.empty(), lines.grid_radial, source, "grid.radial", ToString(layout.grid.radial),
          "needs max_thrust on every thruster (thruster \"" + unlimited +
              "\" is unlimited, so its directions have no finite capacity)");
}

void ValidateGridAxes(const Layout& layout, const Lines& lines, const std::string& source) {
  const GridAxis* axes[3] = {&layout.grid.X, &layout.grid.Y, &layout.grid.N};
  const char* names[3] = {"X", "Y", "N"};
  for (int a = 0; a < 3; ++a) {
    const GridAxis& ax = *axes[a];
    const std::string p = std::string("grid.") + names[a];
    Require(ax.points >= 2 && ax.points <= 1025, lines.grid[a][2], source, p + ".points", std::to_string(ax.points),
            "must be in [2, 1025]");
    if (ax.automatic) {
      std::string unlimited;
      for (const Thruster& t : layout.thrusters) {
        if (!t.limited() && unlimited.empty()) unlimited = t.name;
      }
      Require(unlimited.empty(), lines.grid_axis[a], source, p, "(no min/max)",
              "min and max may be left out only when every thruster has max_thrust (thruster \"" + unlimited +
                  "\" is unlimited, so the attainable set has no bounding box)");
      continue;
    }
    const std::string min_text = lines.grid_text[a][0].empty() ? FormatValue(ax.min) : lines.grid_text[a][0];
    const std::string max_text = lines.grid_text[a][1].empty() ? FormatValue(ax.max) : lines.grid_text[a][1];
    Require(std::isfinite(ax.min) && ax.min < 0.0, lines.grid[a][0], source, p + ".min", min_text,
            "must be finite and < 0 (the grid box must contain tau = 0 inside)");
    Require(std::isfinite(ax.max) && ax.max > 0.0, lines.grid[a][1], source, p + ".max", max_text,
            "must be finite and > 0 (the grid box must contain tau = 0 inside)");
  }
}

// Every rule of a layout, in the order of the file's keys; `lines` points messages at the file's
// lines (empty for a layout built in code).
void ValidateWithLines(const Layout& layout, const Lines& lines, const std::string& source) {
  ValidateName(layout, lines, source);
  const int n = static_cast<int>(layout.thrusters.size());
  Require(n >= kMinLayoutThrusters && n <= kMaxLayoutThrusters, lines.thrusters, source, "thrusters",
          std::to_string(n) + " thrusters", "must have 2 to 16 azimuth thrusters");
  std::set<std::string> seen;
  for (int i = 0; i < n; ++i) {
    ValidateThruster(layout, i, lines, source, &seen);
    ValidateThrusterWeights(layout, i, lines, source);
    ValidatePieces(layout, i, lines, source);
  }
  const long combinations = CombinationCount(layout);
  Require(combinations <= kMaxEnumeratedCombinations, lines.thrusters, source, "thrusters",
          std::to_string(combinations) + " combinations of convex pieces",
          "must be at most " + std::to_string(kMaxEnumeratedCombinations) +
              " (the product over units of their pieces: fewer forbidden zones or sectors of at most 90 deg)");
  ValidateBiasedObjective(layout, lines, source);
  Require(layout.polygon_chords >= kMinPolygonChords && layout.polygon_chords <= kMaxPolygonChords,
          lines.polygon_chords, source, "polygon_chords", std::to_string(layout.polygon_chords),
          "must be in [" + std::to_string(kMinPolygonChords) + ", " + std::to_string(kMaxPolygonChords) +
              "] (chords of the inscribed thrust polygon per full turn)");
  ValidateGridAxes(layout, lines, source);
  ValidateRadial(layout, lines, source);
}

}  // namespace

const char* ToString(ThrusterType type) {
  switch (type) {
    case ThrusterType::kAzimuth: return "azimuth";
    case ThrusterType::kTunnel: return "tunnel";
    case ThrusterType::kAzimuth360: return "azimuth-360";
    case ThrusterType::kFixed: return "fixed";
  }
  return "unknown";
}

const char* ToString(GridKind kind) {
  switch (kind) {
    case GridKind::kBox: return "box";
    case GridKind::kShells: return "shells";
  }
  return "unknown";
}

const char* ToString(Radial radial) {
  switch (radial) {
    case Radial::kCubeNorm: return "cube-norm";
    case Radial::kCapacityFraction: return "capacity-fraction";
  }
  return "unknown";
}

double Grid::Scale(int a) const {
  const GridAxis& ax = a == 0 ? X : (a == 1 ? Y : N);
  return std::fmax(std::fabs(ax.min), std::fabs(ax.max));
}

std::vector<double> Grid::FaceValues() const {
  std::vector<double> v(static_cast<size_t>(face_points));
  for (int i = 0; i < face_points; ++i) {
    const double g = -1.0 + 2.0 * i / (face_points - 1);
    v[static_cast<size_t>(i)] = equiangular ? std::tan(kPi / 4.0 * g) : g;
  }
  // Exact ends and centre: the faces' edges are shared, and u = 0 is the axis direction.
  v.front() = -1.0;
  v.back() = 1.0;
  if (face_points % 2 == 1) v[static_cast<size_t>(face_points / 2)] = 0.0;
  // Mirror symmetry, exactly: u_i = -u_{M-1-i}.
  for (int i = 0; i < face_points / 2; ++i) v[static_cast<size_t>(face_points - 1 - i)] = -v[static_cast<size_t>(i)];
  return v;
}

const char* ToString(ObjectiveKind kind) {
  switch (kind) {
    case ObjectiveKind::kQuadratic: return "quadratic";
    case ObjectiveKind::kBiased: return "biased";
    case ObjectiveKind::kPower: return "power";
  }
  return "unknown";
}

const char* ToString(SaturationPolicy policy) {
  switch (policy) {
    case SaturationPolicy::kDirection: return "direction";
    case SaturationPolicy::kYawFirst: return "yaw-first";
    case SaturationPolicy::kLeastSquares: return "least-squares";
  }
  return "unknown";
}

double DegToRad(double deg) {
  // Exact for the multiples of 90 degrees, so that max_swing_deg: 90 is exactly pi/2 as a double.
  return deg * (kPi / 180.0);
}

double RadToDeg(double rad) { return rad * (180.0 / kPi); }

std::string CppIdentifier(const std::string& layout_name) {
  std::string id = layout_name;
  for (char& ch : id) {
    if (ch == '-') ch = '_';
  }
  return id;
}

std::vector<double> GridAxis::Values() const {
  std::vector<double> v(static_cast<size_t>(points));
  const double step = (max - min) / (points - 1);
  for (int i = 0; i < points; ++i) v[i] = min + i * step;
  v.back() = max;
  // Keep tau = 0 exactly on the grid when the evenly spaced axis passes through it. Interior nodes
  // only: an end is min or max exactly, even when it is tiny against the span (found by the layout
  // fuzzer: max 1 on an axis from -1.3e14 was snapped to 0).
  for (size_t i = 1; i + 1 < v.size(); ++i) {
    if (std::fabs(v[i]) < 1e-14 * (max - min)) v[i] = 0.0;
  }
  return v;
}

void ValidateLayout(const Layout& layout) { ValidateWithLines(layout, Lines{}, layout.source); }

namespace {

// ---------------------------------------------------------------- parsing, key by key

void ParseThruster(const YamlReader& r, const YAML::Node& item, int index, Layout* layout, Lines* lines) {
  const std::string p = "thrusters[" + std::to_string(index) + "]";
  // The type decides which keys a thruster has (docs/formats.md, thruster types).
  Thruster t;
  if (item.IsMap() && item["type"]) {
    const std::string type = r.String(item["type"], p + ".type");
    if (type == "azimuth") {
      t.type = ThrusterType::kAzimuth;
    } else if (type == "tunnel") {
      t.type = ThrusterType::kTunnel;
    } else if (type == "azimuth-360") {
      t.type = ThrusterType::kAzimuth360;
    } else if (type == "fixed") {
      t.type = ThrusterType::kFixed;
    } else {
      r.Fail(item["type"], p + ".type = '" + type + "'", "must be one of azimuth, tunnel, azimuth-360, fixed");
    }
  }
  std::set<std::string> keys = {"name", "x", "y", "mount_angle_deg", "thrust_coefficient"};
  if (t.type == ThrusterType::kAzimuth) keys.insert("max_swing_deg");
  std::set<std::string> allowed = keys;
  allowed.insert({"type", "max_thrust", "idle_thrust", "weight", "swing_weight"});
  const bool tunnel = t.type == ThrusterType::kTunnel;
  if (tunnel) allowed.insert({"max_reverse_thrust", "reverse_efficiency"});
  if (!t.fixed_axis()) allowed.insert("forbidden_zones");
  if (item.IsMap() && t.fixed_axis() && item["forbidden_zones"]) {
    r.Fail(item["forbidden_zones"], p + ".forbidden_zones",
           std::string("applies to types azimuth and azimuth-360 only (a ") + AxialNoun(t.type) +
               "'s axis is fixed: it has no directions to forbid)");
  }
  if (item.IsMap() && t.type != ThrusterType::kAzimuth && item["max_swing_deg"]) {
    r.Fail(item["max_swing_deg"], p + ".max_swing_deg = " + item["max_swing_deg"].Scalar(),
           t.fixed_axis() ? std::string("a ") + AxialNoun(t.type) +
                                " does not swing (leave max_swing_deg out: its axis is the mount)"
                          : std::string("an azimuth-360 turns freely (leave max_swing_deg out)"));
  }
  for (const char* key : {"max_reverse_thrust", "reverse_efficiency"}) {
    if (item.IsMap() && !tunnel && item[key]) {
      r.Fail(item[key], p + "." + key + " = " + item[key].Scalar(),
             t.type == ThrusterType::kFixed
                 ? std::string("a fixed unit does not reverse (its thrust is >= 0 along its mount; a unit that "
                               "also pushes astern is type tunnel, with its reverse rating)")
                 : std::string("applies to type tunnel only (this thruster is ") + ToString(t.type) + ")");
    }
  }
  r.CheckKeys(item, p, allowed, keys);
  t.name = r.String(item["name"], p + ".name");
  const std::string q = p + " (\"" + t.name + "\")";
  t.x = r.Number(item["x"], q + ".x");
  t.y = r.Number(item["y"], q + ".y");
  const double mount_deg = r.Number(item["mount_angle_deg"], q + ".mount_angle_deg");
  // -180 and 180 are the same direction; the stored angle is in (-pi, pi].
  t.mount_angle = DegToRad(mount_deg == -180.0 ? 180.0 : mount_deg);
  if (t.type == ThrusterType::kAzimuth) t.max_swing = DegToRad(r.Number(item["max_swing_deg"], q + ".max_swing_deg"));
  if (t.type == ThrusterType::kAzimuth360) t.max_swing = kPi;
  t.thrust_coefficient = r.Number(item["thrust_coefficient"], q + ".thrust_coefficient");
  if (item["max_thrust"]) t.max_thrust = r.Number(item["max_thrust"], q + ".max_thrust");
  if (item["idle_thrust"]) t.idle_thrust = r.Number(item["idle_thrust"], q + ".idle_thrust");
  if (item["weight"]) t.weight = r.Number(item["weight"], q + ".weight");
  if (item["swing_weight"]) t.swing_weight = r.Number(item["swing_weight"], q + ".swing_weight");
  if (tunnel) {
    t.max_reverse_thrust = item["max_reverse_thrust"] ? r.Number(item["max_reverse_thrust"], q + ".max_reverse_thrust")
                                                      : t.max_thrust;
    if (item["reverse_efficiency"]) t.reverse_efficiency = r.Number(item["reverse_efficiency"], q + ".reverse_efficiency");
  }
  std::vector<int> zone_lines;
  std::vector<std::string> zone_texts;
  if (item["forbidden_zones"]) {
    const YAML::Node zones = item["forbidden_zones"];
    if (!zones.IsSequence()) r.Fail(zones, q + ".forbidden_zones", "must be a list of {from_deg, to_deg}");
    int z = 0;
    for (const YAML::Node& zone : zones) {
      const std::string zp = q + ".forbidden_zones[" + std::to_string(z++) + "]";
      r.CheckKeys(zone, zp, {"from_deg", "to_deg"}, {"from_deg", "to_deg"});
      t.forbidden_zones.push_back({DegToRad(r.Number(zone["from_deg"], zp + ".from_deg")),
                                   DegToRad(r.Number(zone["to_deg"], zp + ".to_deg"))});
      zone_lines.push_back(LineOf(zone));
      zone_texts.push_back("{from_deg: " + zone["from_deg"].Scalar() + ", to_deg: " + zone["to_deg"].Scalar() + "}");
    }
  }
  lines->zones.push_back(zone_lines);
  lines->zone_text.push_back(zone_texts);
  layout->thrusters.push_back(t);
  lines->thruster.push_back({LineOf(item["name"]), LineOf(item["x"]), LineOf(item["y"]),
                             LineOf(item["mount_angle_deg"]), LineOf(item["max_swing_deg"]),
                             LineOf(item["thrust_coefficient"]), LineOf(item["max_thrust"]),
                             LineOf(item["idle_thrust"]), LineOf(item["weight"]), LineOf(item["swing_weight"]),
                             LineOf(item["type"]), LineOf(item["max_reverse_thrust"]),
                             LineOf(item["reverse_efficiency"])});
  lines->thruster_text.push_back({item["name"].Scalar(), item["x"].Scalar(), item["y"].Scalar(),
                                  item["mount_angle_deg"].Scalar(), item["max_swing_deg"] ? item["max_swing_deg"].Scalar() : "",
                                  item["thrust_coefficient"].Scalar(),
                                  item["max_thrust"] ? item["max_thrust"].Scalar() : "",
                                  item["idle_thrust"] ? item["idle_thrust"].Scalar() : "",
                                  item["weight"] ? item["weight"].Scalar() : "",
                                  item["swing_weight"] ? item["swing_weight"].Scalar() : "",
                                  item["type"] ? item["type"].Scalar() : "",
                                  item["max_reverse_thrust"] ? item["max_reverse_thrust"].Scalar() : "",
                                  item["reverse_efficiency"] ? item["reverse_efficiency"].Scalar() : ""});
}

void ParseThrusters(const YamlReader& r, const YAML::Node& root, Layout* layout, Lines* lines) {
  const YAML::Node list = root["thrusters"];
  if (!list.IsSequence()) r.Fail(list, "thrusters", "must be a list of thrusters");
  lines->thrusters = LineOf(list);
  int index = 0;
  for (const YAML::Node& item : list) ParseThruster(r, item, index++, layout, lines);
}

void ParseSaturationWeights(const YamlReader& r, const YAML::Node& w, const std::string& policy, Layout* layout) {
  std::string text = w.IsScalar() ? w.Scalar() : "";
  if (w.IsSequence()) {
    for (size_t a = 0; a < w.size(); ++a) text += (a == 0 ? "[" : ", ") + (w[a].IsScalar() ? w[a].Scalar() : "...");
    text += "]";
  }
  if (layout->saturation != SaturationPolicy::kLeastSquares) {
    r.Fail(w, "saturation.weights = " + text, "only the least-squares policy takes weights (policy is " + policy + ")");
  }
  if (!w.IsSequence() || w.size() != 3) {
    r.Fail(w, "saturation.weights = " + text, "must be three numbers [w_X, w_Y, w_N], each > 0");
  }
  for (size_t a = 0; a < 3; ++a) {
    const std::string p = "saturation.weights[" + std::to_string(a) + "]";
    const double v = r.Number(w[a], p);
    if (!(v > 0.0) || !(v <= 1e6)) {
      r.Fail(w[a], p + " = " + w[a].Scalar(), "must be > 0 and at most 1e6 (a dimensionless weight of the axis' miss)");
    }
    layout->saturation_weights[a] = v;
  }
}

void ParseSaturation(const YamlReader& r, const YAML::Node& root, Layout* layout) {
  if (!root["saturation"]) return;
  const YAML::Node sat = root["saturation"];
  r.CheckKeys(sat, "saturation", {"policy", "weights"}, {"policy"});
  const std::string policy = r.String(sat["policy"], "saturation.policy");
  if (policy == "direction") {
    layout->saturation = SaturationPolicy::kDirection;
  } else if (policy == "yaw-first") {
    layout->saturation = SaturationPolicy::kYawFirst;
  } else if (policy == "least-squares") {
    layout->saturation = SaturationPolicy::kLeastSquares;
  } else {
    r.Fail(sat["policy"], "saturation.policy = '" + policy + "'", "must be one of direction, yaw-first, least-squares");
  }
  if (sat["weights"]) ParseSaturationWeights(r, sat["weights"], policy, layout);
  if (layout->saturation != SaturationPolicy::kLeastSquares) return;
  for (const Thruster& t : layout->thrusters) {
    if (!t.limited()) {
      r.Fail(sat["policy"], "saturation.policy = 'least-squares'",
             "needs max_thrust on every thruster (the nearest attainable force of an unbounded set; \"" + t.name +
                 "\" has none)");
    }
  }
}

// `objective: KIND` or `objective: {kind: KIND, ...}`; biased needs a bias.
void ParseObjectiveKind(const YamlReader& r, const YAML::Node& obj, Layout* layout) {
  std::string kind;
  if (obj.IsScalar()) {
    kind = obj.Scalar();
  } else {
    r.CheckKeys(obj, "objective", {"kind", "bias", "pattern"}, {"kind"});
    kind = r.String(obj["kind"], "objective.kind");
  }
  if (kind == "quadratic") {
    layout->objective.kind = ObjectiveKind::kQuadratic;
  } else if (kind == "power") {
    layout->objective.kind = ObjectiveKind::kPower;
  } else if (kind == "biased") {
    layout->objective.kind = ObjectiveKind::kBiased;
    if (!obj.IsMap() || !obj["bias"]) {
      r.Fail(obj, "objective.bias", "missing required key (objective: {kind: biased, bias: <level in force units>})");
    }
  } else {
    r.Fail(obj, std::string(obj.IsScalar() ? "objective" : "objective.kind") + " = '" + kind + "'",
           "must be one of quadratic, biased, power");
  }
}

void ParseObjective(const YamlReader& r, const YAML::Node& root, Layout* layout, Lines* lines) {
  if (!root["objective"]) return;
  const YAML::Node obj = root["objective"];
  lines->objective = LineOf(obj);
  ParseObjectiveKind(r, obj, layout);
  if (!obj.IsMap()) return;
  for (const char* key : {"bias", "pattern"}) {
    if (obj[key] && layout->objective.kind != ObjectiveKind::kBiased) {
      r.Fail(obj[key], std::string("objective.") + key, "applies to objective kind biased only");
    }
  }
  if (obj["bias"]) {
    layout->objective.bias = r.Number(obj["bias"], "objective.bias");
    lines->objective_bias = LineOf(obj["bias"]);
    lines->objective_bias_text = obj["bias"].Scalar();
  }
  if (obj["pattern"]) {
    const YAML::Node pattern = obj["pattern"];
    if (!pattern.IsSequence()) r.Fail(pattern, "objective.pattern", "must be a list of numbers");
    int k = 0;
    for (const YAML::Node& v : pattern) {
      layout->objective.pattern.push_back(r.Number(v, "objective.pattern[" + std::to_string(k++) + "]"));
    }
  }
}

void ParsePolygonChords(const YamlReader& r, const YAML::Node& root, Layout* layout, Lines* lines) {
  if (!root["polygon_chords"]) return;
  layout->polygon_chords = r.Integer(root["polygon_chords"], "polygon_chords");
  lines->polygon_chords = LineOf(root["polygon_chords"]);
}

// redundancy_groups: [{name, thrusters: [NAME, ...]}, ...] (docs/capability.md#redundancy-groups): each member a
// thruster of the layout, in one group at most; a group name neither repeated nor the name of a
// thruster outside it (the thrusters in no group become groups named after themselves).
void ParseRedundancyGroups(const YamlReader& r, const YAML::Node& root, Layout* layout) {
  if (!root["redundancy_groups"]) return;
  const YAML::Node list = root["redundancy_groups"];
  if (!list.IsSequence() || list.size() == 0) {
    r.Fail(list, "redundancy_groups", "must be a non-empty list of {name, thrusters: [thruster names]}");
  }
  std::map<std::string, int> index;
  for (size_t i = 0; i < layout->thrusters.size(); ++i) index[layout->thrusters[i].name] = static_cast<int>(i);
  std::map<int, std::string> owner;  // thruster -> its group
  std::set<std::string> names;
  for (size_t k = 0; k < list.size(); ++k) {
    const YAML::Node item = list[k];
    const std::string p = "redundancy_groups[" + std::to_string(k) + "]";
    r.CheckKeys(item, p, {"name", "thrusters"}, {"name", "thrusters"});
    RedundancyGroup g;
    g.name = r.String(item["name"], p + ".name");
    bool name_ok = !g.name.empty() && g.name[0] >= 'a' && g.name[0] <= 'z';
    for (char ch : g.name) {
      name_ok = name_ok && ((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-');
    }
    if (!name_ok) r.Fail(item["name"], p + ".name = '" + g.name + "'", "must match [a-z][a-z0-9_-]* (it names CSV columns)");
    if (!names.insert(g.name).second) r.Fail(item["name"], p + ".name = '" + g.name + "'", "duplicate group name");
    const YAML::Node members = item["thrusters"];
    if (!members.IsSequence() || members.size() == 0) {
      r.Fail(members, p + ".thrusters", "must be a non-empty list of thruster names");
    }
    for (size_t m = 0; m < members.size(); ++m) {
      const std::string q = p + ".thrusters[" + std::to_string(m) + "]";
      const std::string member = r.String(members[m], q);
      const auto it = index.find(member);
      if (it == index.end()) r.Fail(members[m], q + " = '" + member + "'", "is not a thruster of the layout");
      const auto [at, fresh] = owner.emplace(it->second, g.name);
      if (!fresh) {
        r.Fail(members[m], q + " = '" + member + "'",
               "is already in group '" + at->second + "' (one failure group per thruster)");
      }
      g.thrusters.push_back(it->second);
    }
    std::sort(g.thrusters.begin(), g.thrusters.end());
    layout->redundancy_groups.push_back(g);
  }
  // A thruster in no group is its own group, named after it: no file group may take that name.
  for (size_t k = 0; k < layout->redundancy_groups.size(); ++k) {
    const RedundancyGroup& g = layout->redundancy_groups[k];
    const auto it = index.find(g.name);
    if (it != index.end() && owner.count(it->second) == 0) {
      r.Fail(list[k]["name"], "redundancy_groups[" + std::to_string(k) + "].name = '" + g.name + "'",
             "is the name of a thruster in no group (which forms its own group of that name)");
    }
  }
}

void ParseGridKind(const YamlReader& r, const YAML::Node& grid, Layout* layout, Lines* lines) {
  if (!grid["kind"]) return;
  lines->grid_kind = LineOf(grid["kind"]);
  const std::string kind = r.String(grid["kind"], "grid.kind");
  if (kind == "box") {
    layout->grid.kind = GridKind::kBox;
  } else if (kind == "shells") {
    layout->grid.kind = GridKind::kShells;
  } else {
    r.Fail(grid["kind"], "grid.kind = '" + kind + "'", "must be one of box, shells");
  }
}

// grid.face_points, grid.shells, grid.face_spacing, grid.radial: shell grids only.
void ParseShellKeys(const YamlReader& r, const YAML::Node& grid, Layout* layout, Lines* lines) {
  for (const char* key : {"face_points", "shells", "face_spacing", "radial"}) {
    if (grid[key] && layout->grid.kind != GridKind::kShells) {
      r.Fail(grid[key], std::string("grid.") + key, "applies to grid.kind shells only");
    }
  }
  if (grid["face_points"]) {
    layout->grid.face_points = r.Integer(grid["face_points"], "grid.face_points");
    if (layout->grid.face_points < 2 || layout->grid.face_points > 257) {
      r.Fail(grid["face_points"], "grid.face_points = " + grid["face_points"].Scalar(), "must be in [2, 257]");
    }
  }
  if (grid["shells"]) {
    layout->grid.shells = r.Integer(grid["shells"], "grid.shells");
    if (layout->grid.shells < 1 || layout->grid.shells > 257) {
      r.Fail(grid["shells"], "grid.shells = " + grid["shells"].Scalar(), "must be in [1, 257]");
    }
  }
  if (grid["face_spacing"]) {
    const std::string spacing = r.String(grid["face_spacing"], "grid.face_spacing");
    if (spacing != "equiangular" && spacing != "uniform") {
      r.Fail(grid["face_spacing"], "grid.face_spacing = '" + spacing + "'", "must be one of equiangular, uniform");
    }
    layout->grid.equiangular = spacing == "equiangular";
  }
  if (grid["radial"]) {
    lines->grid_radial = LineOf(grid["radial"]);
    const std::string radial = r.String(grid["radial"], "grid.radial");
    if (radial != "cube-norm" && radial != "capacity-fraction") {
      r.Fail(grid["radial"], "grid.radial = '" + radial + "'", "must be one of cube-norm, capacity-fraction");
    }
    layout->grid.radial = radial == "capacity-fraction" ? Radial::kCapacityFraction : Radial::kCubeNorm;
  }
}

// grid.X, grid.Y or grid.N (a = 0, 1, 2): min and max (both or neither), points for box grids.
void ParseGridAxis(const YamlReader& r, const YAML::Node& grid, int a, Layout* layout, Lines* lines) {
  const char* names[3] = {"X", "Y", "N"};
  GridAxis* axes[3] = {&layout->grid.X, &layout->grid.Y, &layout->grid.N};
  const YAML::Node ax = grid[names[a]];
  if (!ax) return;
  const bool shells = layout->grid.kind == GridKind::kShells;
  const std::string p = std::string("grid.") + names[a];
  if (shells && ax.IsMap() && ax["points"]) {
    r.Fail(ax["points"], p + ".points", "does not apply to grid.kind shells (use grid.face_points, grid.shells)");
  }
  r.CheckKeys(ax, p, {"min", "max", "points"}, shells ? std::set<std::string>{} : std::set<std::string>{"points"});
  lines->grid_axis[a] = LineOf(ax);
  if (static_cast<bool>(ax["min"]) != static_cast<bool>(ax["max"])) {
    r.Fail(ax, p, std::string("give both min and max, or neither (") + (ax["min"] ? "max" : "min") + " missing)");
  }
  if (!shells) {
    axes[a]->points = r.Integer(ax["points"], p + ".points");
    lines->grid[a][2] = LineOf(ax["points"]);
  }
  axes[a]->automatic = !ax["min"];
  if (axes[a]->automatic) return;
  axes[a]->min = r.Number(ax["min"], p + ".min");
  axes[a]->max = r.Number(ax["max"], p + ".max");
  lines->grid[a][0] = LineOf(ax["min"]);
  lines->grid[a][1] = LineOf(ax["max"]);
  lines->grid_text[a][0] = ax["min"].Scalar();
  lines->grid_text[a][1] = ax["max"].Scalar();
}

void ParseGrid(const YamlReader& r, const YAML::Node& root, Layout* layout, Lines* lines) {
  bool all_limited = !layout->thrusters.empty();
  for (const Thruster& t : layout->thrusters) all_limited = all_limited && t.limited();
  // With every thruster limited the box defaults to the attainable set's bounding box.
  for (GridAxis* ax : {&layout->grid.X, &layout->grid.Y, &layout->grid.N}) ax->automatic = all_limited;
  if (!root["grid"]) {
    // No grid named: a fully limited layout gets capacity-fraction shells (docs/formats.md), any
    // other the default box.
    if (all_limited && layout->saturation == SaturationPolicy::kLeastSquares) {
      // The least-squares policy's targets are not radial: a box on the attainable set's bounding box.
      layout->grid.defaulted = true;
      for (GridAxis* ax : {&layout->grid.X, &layout->grid.Y, &layout->grid.N}) ax->points = kDefaultLeastSquaresBoxPoints;
    } else if (all_limited) {
      layout->grid.kind = GridKind::kShells;
      layout->grid.radial = Radial::kCapacityFraction;
      layout->grid.defaulted = true;
      layout->grid.face_points = kDefaultCapacityFacePoints;
      // A biased table stores the level rho = 0 besides: one level less keeps it within the budget.
      layout->grid.shells = kDefaultCapacityShells - (layout->objective.kind == ObjectiveKind::kBiased ? 1 : 0);
    }
    return;
  }
  const YAML::Node grid = root["grid"];
  r.CheckKeys(grid, "grid", {"X", "Y", "N", "kind", "face_points", "shells", "face_spacing", "radial"}, {});
  ParseGridKind(r, grid, layout, lines);
  if (layout->grid.kind == GridKind::kShells && layout->saturation == SaturationPolicy::kLeastSquares) {
    r.Fail(grid["kind"], "grid.kind = shells", "the least-squares saturation policy needs a box grid (its targets are not radial)");
  }
  ParseShellKeys(r, grid, layout, lines);
  for (int a = 0; a < 3; ++a) ParseGridAxis(r, grid, a, layout, lines);
}

}  // namespace

// document -> top-level keys -> name -> thrusters -> saturation -> objective -> polygon -> groups -> grid
// -> validate. A new top-level key (a vessel model, failure configurations) joins as a step.
Layout ParseLayout(const std::string& yaml_text, const std::string& source) {
  YamlReader r(source);
  const YAML::Node root = ParseYamlDocument(yaml_text, source, "layout file");
  r.CheckKeys(root, "",
              {"name", "description", "thrusters", "grid", "saturation", "polygon_chords", "objective",
               "redundancy_groups"},
              {"name", "thrusters"});
  Layout layout;
  const size_t slash = source.find_last_of('/');
  layout.source = slash == std::string::npos ? source : source.substr(slash + 1);
  Lines lines;
  layout.name = r.String(root["name"], "name");
  lines.name = LineOf(root["name"]);
  if (root["description"]) layout.description = r.String(root["description"], "description");
  ParseThrusters(r, root, &layout, &lines);
  ParseSaturation(r, root, &layout);
  ParseObjective(r, root, &layout, &lines);
  ParsePolygonChords(r, root, &layout, &lines);
  ParseRedundancyGroups(r, root, &layout);
  ParseGrid(r, root, &layout, &lines);
  ValidateWithLines(layout, lines, source);
  return layout;
}

Layout WithLeastSquaresSaturation(const Layout& layout) {
  if (!layout.all_limited()) {
    throw InputError(layout.source + ": the least-squares saturation policy needs max_thrust on every thruster");
  }
  Layout out = layout.grid.kind == GridKind::kShells ? WithDefaultBox(layout, kDefaultLeastSquaresBoxPoints) : layout;
  out.saturation = SaturationPolicy::kLeastSquares;
  return out;
}

Layout WithDefaultBox(const Layout& layout, int points) {
  Layout out = layout;
  out.grid = Grid{};
  out.grid.defaulted = true;
  for (GridAxis* a : {&out.grid.X, &out.grid.Y, &out.grid.N}) {
    a->automatic = true;
    a->points = points;
  }
  return out;
}

Layout LoadLayout(const std::string& path) { return ParseLayout(ReadTextFile(path, "layout file"), path); }

}  // namespace thrustlut
