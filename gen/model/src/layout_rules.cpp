// The rules shared by the layout parser, and those of non-convex allowed sets: forbidden zones and
// sectors wider than 90 deg (docs/allocation.md#combinations).
#include <cmath>
#include <iomanip>
#include <sstream>

#include "layout_internal.hpp"
#include "thrustlut/pieces.hpp"

namespace thrustlut::layout_internal {

std::string FormatValue(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

void Require(bool ok, int line, const std::string& source, const std::string& path, const std::string& value,
             const std::string& rule) {
  if (ok) return;
  std::ostringstream s;
  s << source;
  if (line > 0) s << ":" << line;
  s << ": " << path << " = " << value << ": " << rule;
  throw InputError(s.str());
}

// Thruster i's field `field` (in the order of Lines::thruster): its line, and its number as the
// file wrote it (a layout built in code has neither: no line, the value rendered).
int ThrusterLine(const Lines& lines, size_t i, int field) {
  return i < lines.thruster.size() ? lines.thruster[i][field] : 0;
}
std::string ThrusterText(const Lines& lines, size_t i, int field, double value) {
  return i < lines.thruster_text.size() ? lines.thruster_text[i][field] : FormatValue(value);
}

// "thrusters[i] ("NAME")", as messages name a thruster.
std::string ThrusterPath(const Layout& layout, int i) {
  return "thrusters[" + std::to_string(i) + "] (\"" + layout.thrusters[i].name + "\")";
}

namespace {

// The line of thruster i's zone z, and its text "{from_deg: A, to_deg: B}".
int ZoneLine(const Lines& lines, size_t i, size_t z) {
  return i < lines.zones.size() && z < lines.zones[i].size() ? lines.zones[i][z] : 0;
}
std::string ZoneText(const Lines& lines, size_t i, size_t z, const ForbiddenZone& zone) {
  if (i < lines.zone_text.size() && z < lines.zone_text[i].size()) return lines.zone_text[i][z];
  return "{from_deg: " + FormatValue(RadToDeg(zone.from)) + ", to_deg: " + FormatValue(RadToDeg(zone.to)) + "}";
}
// Degrees for a message: 3 decimals are what a layout gives.
std::string Degrees(double rad) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << RadToDeg(rad);
  return s.str();
}

// Thruster i's forbidden zones and wide sector (docs/allocation.md#combinations): each zone a proper
// arc, no two overlapping, something left to thrust along and no sliver, an objective that does not
// depend on the mounting frame (the pieces have their own frames).
}  // namespace

void ValidatePieces(const Layout& layout, int i, const Lines& lines, const std::string& source) {
  const Thruster& t = layout.thrusters[i];
  const std::string p = ThrusterPath(layout, i);
  const size_t ui = static_cast<size_t>(i);
  for (size_t z = 0; z < t.forbidden_zones.size(); ++z) {
    const ForbiddenZone& zone = t.forbidden_zones[z];
    const std::string path = p + ".forbidden_zones[" + std::to_string(z) + "]";
    Require(std::isfinite(zone.from) && std::isfinite(zone.to) && std::fabs(zone.from) <= 2 * kPi &&
                std::fabs(zone.to) <= 2 * kPi,
            ZoneLine(lines, ui, z), source, path, ZoneText(lines, ui, z, zone), "from_deg and to_deg must be finite and in [-360, 360]");
    Require(std::remainder(zone.to - zone.from, 2 * kPi) != 0.0, ZoneLine(lines, ui, z), source, path, ZoneText(lines, ui, z, zone),
            "from_deg and to_deg must be different directions (a zone runs from from_deg to to_deg in the positive "
            "sense, x towards y; it cannot be empty or a full turn)");
    for (size_t w = 0; w < z; ++w) {
      const ForbiddenZone& other = t.forbidden_zones[w];
      // Two arcs overlap when one's start lies strictly inside the other.
      const double a = std::fmod(std::fmod(zone.from - other.from, 2 * kPi) + 2 * kPi, 2 * kPi);
      const double b = std::fmod(std::fmod(other.from - zone.from, 2 * kPi) + 2 * kPi, 2 * kPi);
      Require(!(a < other.width() || b < zone.width()), ZoneLine(lines, ui, z), source, path, ZoneText(lines, ui, z, zone),
              "overlaps forbidden_zones[" + std::to_string(w) + "] " + ZoneText(lines, ui, w, other) +
                  " (merge them into one zone)");
    }
  }
  if (!t.pieced()) return;
  const std::vector<Arc> arcs = AllowedArcs(t);
  const int zone_line = t.forbidden_zones.empty() ? ThrusterLine(lines, ui, 4) : ZoneLine(lines, ui, 0);
  Require(!arcs.empty(), zone_line, source, p + ".forbidden_zones", std::to_string(t.forbidden_zones.size()) + " zones",
          "leave no direction to thrust along (they cover the whole of the unit's sector)");
  for (const Arc& arc : arcs) {
    Require(!(RadToDeg(arc.width) < 2 * kMinSwingDeg), zone_line, source, p + ".forbidden_zones",
            std::to_string(t.forbidden_zones.size()) + " zones",
            "leave an allowed arc of " + Degrees(arc.width) + " deg from " + Degrees(arc.start) + " deg, below 0.2" +
                " (a sliver the exact solver cannot certify: widen the gap or join the zones)");
  }
  Require(layout.objective.kind == ObjectiveKind::kQuadratic, ThrusterLine(lines, ui, 10), source, p,
          t.forbidden_zones.empty() ? "max_swing_deg " + FormatValue(RadToDeg(t.max_swing)) : "forbidden_zones",
          std::string("objective ") + ToString(layout.objective.kind) +
              " is not supported with a non-convex allowed set (a wide sector or forbidden zones) yet: use quadratic");
  Require(t.swing_weight == 1.0, ThrusterLine(lines, ui, 9), source, p + ".swing_weight",
          ThrusterText(lines, ui, 9, t.swing_weight),
          "must be 1 on a unit with a non-convex allowed set (its pieces have their own mounting frames)");
}

}  // namespace thrustlut::layout_internal
