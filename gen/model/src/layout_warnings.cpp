// Unit slips in a layout (issue 19): see thrustlut/layout_warnings.hpp.
#include "thrustlut/layout_warnings.hpp"

#include "thrustlut/pieces.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "thrustlut/allocation_model.hpp"

namespace thrustlut {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string UnitField(const Layout& layout, int i, const char* field) {
  return "thrusters[" + std::to_string(i) + "] (\"" + layout.thrusters[static_cast<size_t>(i)].name + "\")." + field;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One value per unit (NaN: the unit does not have it); each unit is compared with the median of
// the others that have it, so that with two units both are named rather than the smaller one.
void RatioRule(const Layout& layout, const std::vector<double>& values, LayoutWarningKind kind, const char* field,
               std::vector<LayoutWarning>* out) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isnan(values[i])) continue;
    std::vector<double> others;
    for (size_t j = 0; j < values.size(); ++j) {
      if (j != i && !std::isnan(values[j])) others.push_back(values[j]);
    }
    if (others.empty()) continue;
    const double median = Median(others);
    const double ratio = values[i] > median ? values[i] / median : median / values[i];
    if (!(ratio > kUnitSlipRatio)) continue;
    LayoutWarning w{kind, {static_cast<int>(i)}, UnitField(layout, static_cast<int>(i), field), Num(values[i]), "", values[i],
                    median};
    std::ostringstream r;
    r.precision(3);
    r << ratio << "x " << (values[i] > median ? "the" : "below the") << " median " << Num(median)
      << " of the other units that have it (more than " << kUnitSlipRatio << "x: "
      << (kind == LayoutWarningKind::kMaxThrustRatio ? "N among kN, or kN among N?)" : "a unit slip?)");
    w.rule = r.str();
    out->push_back(w);
  }
}

// Within 0.1 % of k pi / 12, k = 1..12 (a multiple of 15 deg written in radians).
bool RadianFraction(double v) {
  const double a = std::fabs(v);
  if (a == 0.0) return false;
  const double k = std::round(a / (kPi / 12));
  return k >= 1 && k <= 12 && std::fabs(a - k * kPi / 12) <= 1e-3 * a;
}

void RadiansRule(const Layout& layout, std::vector<LayoutWarning>* out) {
  double largest = 0.0;
  for (const Thruster& t : layout.thrusters) {
    largest = std::max({largest, std::fabs(RadToDeg(t.mount_angle)), RadToDeg(t.max_swing)});
  }
  if (largest > 0.0 && largest < 2 * kPi) {
    LayoutWarning w{LayoutWarningKind::kRadians, {}, "thrusters[*].mount_angle_deg, max_swing_deg", "", "", largest,
                    2 * kPi};
    std::ostringstream v;
    for (size_t i = 0; i < layout.thrusters.size(); ++i) {
      const Thruster& t = layout.thrusters[i];
      w.units.push_back(static_cast<int>(i));
      v << (i == 0 ? "" : ", ") << t.name << " (" << Num(RadToDeg(t.mount_angle)) << ", " << Num(RadToDeg(t.max_swing))
        << ")";
    }
    w.value = v.str();
    w.rule = "every angle of the layout is below 2 pi = 6.28 (largest " + Num(largest) +
             "): degrees expected, are these radians?";
    out->push_back(w);
    return;
  }
  // One unit: an angle within its radian range (|mount| <= pi, swing <= pi/2) that is a multiple of
  // 15 deg written in radians.
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const Thruster& t = layout.thrusters[i];
    const double mount = RadToDeg(t.mount_angle);
    const double swing = RadToDeg(t.max_swing);
    const bool m = std::fabs(mount) <= kPi + 1e-9 && RadianFraction(mount);
    const bool w_ = swing <= kPi / 2 + 1e-9 && RadianFraction(swing);
    if (!m && !w_) continue;
    const char* field = m && w_ ? "mount_angle_deg, max_swing_deg" : (m ? "mount_angle_deg" : "max_swing_deg");
    std::string value = m && w_ ? Num(mount) + ", " + Num(swing) : Num(m ? mount : swing);
    std::string as = m && w_ ? Num(RadToDeg(mount)) + " and " + Num(RadToDeg(swing)) + " deg"
                             : Num(RadToDeg(m ? mount : swing)) + " deg";
    LayoutWarning w{LayoutWarningKind::kRadians, {static_cast<int>(i)}, UnitField(layout, static_cast<int>(i), field),
                    value, "", m ? std::fabs(mount) : swing, m ? kPi : kPi / 2};
    w.rule = std::string(m && w_ ? "both read" : "reads") + " as a multiple of 15 deg in radians (" + as +
             "): degrees expected, are these radians?";
    out->push_back(w);
  }
}

// A tunnel rated in reverse below 1e-6 of ahead: a unit slip (N among kN), or a unit that does not
// reverse at all, which is type fixed (docs/allocation.md#thruster-types).
void ReverseRule(const Layout& layout, std::vector<LayoutWarning>* out) {
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const Thruster& t = layout.thrusters[i];
    if (t.type != ThrusterType::kTunnel || !(t.max_reverse_thrust < kReverseRatingFraction * t.max_thrust)) continue;
    LayoutWarning w{LayoutWarningKind::kReverseRating, {static_cast<int>(i)},
                    UnitField(layout, static_cast<int>(i), "max_reverse_thrust"), Num(t.max_reverse_thrust), "",
                    t.max_reverse_thrust, t.max_thrust};
    std::ostringstream r;
    r.precision(3);
    r << Num(t.max_reverse_thrust / t.max_thrust) << " of its max_thrust " << Num(t.max_thrust) << " (below "
      << kReverseRatingFraction << ": a unit slip? A unit that does not reverse is type fixed)";
    w.rule = r.str();
    out->push_back(w);
  }
}

void BoxRule(const Layout& layout, std::vector<LayoutWarning>* out) {
  // A least-squares layout may be one-sided on purpose (stern units that only push ahead): the
  // policy exists for such sets, so their lopsided box is no sign of a unit slip.
  if (layout.saturation == SaturationPolicy::kLeastSquares) return;
  const char* names[3] = {"X", "Y", "N"};
  double lo[3], hi[3];
  std::string box;
  if (layout.all_limited()) {
    // A non-convex layout's attainable set is the union of its combinations' (pieces.hpp).
    Eigen::Vector3d mn = Eigen::Vector3d::Zero(), mx = Eigen::Vector3d::Zero();
    for (const std::vector<int>& c : EnumerateCombinations(layout)) {
      const AllocationModel model(CombinationLayout(layout, c));
      mn = mn.cwiseMin(model.AttainableMin());
      mx = mx.cwiseMax(model.AttainableMax());
    }
    for (int a = 0; a < 3; ++a) lo[a] = mn(a), hi[a] = mx(a);
    box = "attainable box";
  } else {
    const GridAxis* axes[3] = {&layout.grid.X, &layout.grid.Y, &layout.grid.N};
    for (int a = 0; a < 3; ++a) lo[a] = axes[a]->min, hi[a] = axes[a]->max;
    box = "grid box";
  }
  for (int a = 0; a < 3; ++a) {
    const double small = std::min(std::fabs(lo[a]), std::fabs(hi[a]));
    const double large = std::max(std::fabs(lo[a]), std::fabs(hi[a]));
    if (!(large > kLopsidedRatio * small)) continue;
    // Round-off from zero (forward-only units cannot push astern at all): a layout property, said
    // as such, not a factor of 1e16.
    const bool one_sided = small <= kOneSidedFraction * large;
    LayoutWarning w{LayoutWarningKind::kLopsidedBox, {}, std::string(box == "grid box" ? "grid." : "attainable ") + names[a],
                    "[" + Num(lo[a]) + ", " + Num(hi[a]) + "]", "", std::fabs(lo[a]), std::fabs(hi[a])};
    std::ostringstream r;
    r.precision(3);
    if (one_sided) {
      const bool negative = std::fabs(lo[a]) < std::fabs(hi[a]);
      r << "the " << box << " is one-sided: the layout cannot push " << (negative ? "-" : "+") << names[a]
        << " at all (units that push one way only?); demands there are unattainable: give them "
           "saturation: {policy: least-squares} (docs/allocation.md#least-squares-saturation), or check the "
           "units' angles";
    } else {
      r << "the " << box << " is lopsided: |min| and |max| differ by " << Num(large / small) << "x (more than "
        << kLopsidedRatio << "x: one unit's thrust, position or angle mistyped?)";
    }
    w.rule = r.str();
    out->push_back(w);
  }
}

}  // namespace

const char* ToString(LayoutWarningKind kind) {
  switch (kind) {
    case LayoutWarningKind::kMaxThrustRatio: return "max_thrust";
    case LayoutWarningKind::kThrustCoefficientRatio: return "thrust_coefficient";
    case LayoutWarningKind::kRadians: return "radians";
    case LayoutWarningKind::kLopsidedBox: return "lopsided box";
    case LayoutWarningKind::kReverseRating: return "reverse rating";
  }
  return "?";
}

std::string LayoutWarning::Text() const { return field + " = " + value + ": " + rule; }

std::vector<LayoutWarning> FindLayoutWarnings(const Layout& layout) {
  std::vector<LayoutWarning> out;
  const double nan = std::nan("");
  std::vector<double> thrust, k;
  for (const Thruster& t : layout.thrusters) {
    thrust.push_back(t.limited() ? t.max_thrust : nan);
    k.push_back(t.thrust_coefficient);
  }
  RatioRule(layout, thrust, LayoutWarningKind::kMaxThrustRatio, "max_thrust", &out);
  RatioRule(layout, k, LayoutWarningKind::kThrustCoefficientRatio, "thrust_coefficient", &out);
  RadiansRule(layout, &out);
  ReverseRule(layout, &out);
  BoxRule(layout, &out);
  return out;
}

}  // namespace thrustlut
