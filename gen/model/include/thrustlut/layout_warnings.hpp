// Unit slips in a layout (issue 19): values that are valid but look mistyped — one unit's force in N
// among units in kN, angles in radians, a lopsided attainable box. docs/user-guide.md#unit-slips.
// Detection only; the CLI prints the findings (generate, check) and --strict makes them errors.
#pragma once

#include <string>
#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut {

/// A unit's max_thrust or thrust_coefficient differs from the median of the other units that have
/// it by more than this factor (either way).
inline constexpr double kUnitSlipRatio = 100.0;
/// An axis of the box whose larger |bound| exceeds the smaller by more than this factor is lopsided.
inline constexpr double kLopsidedRatio = 10.0;
/// An axis whose smaller |bound| is below this fraction of the larger is one-sided (the layout
/// cannot push that way at all, e.g. forward-only units), not lopsided by a slip.
inline constexpr double kOneSidedFraction = 1e-9;
/// A tunnel whose max_reverse_thrust is below this fraction of its max_thrust: a unit slip, or a
/// unit that does not reverse (type fixed).
inline constexpr double kReverseRatingFraction = 1e-6;

/// What a finding is about.
enum class LayoutWarningKind : int {
  kMaxThrustRatio = 0,          ///< max_thrust vs the median of the other limited units
  kThrustCoefficientRatio = 1,  ///< thrust_coefficient vs the median of the other units
  kRadians = 2,                 ///< angles that look like radians
  kLopsidedBox = 3,             ///< |min| and |max| of an axis of the box differ by more than 10x
  kReverseRating = 4,           ///< a tunnel's max_reverse_thrust below 1e-6 of its max_thrust
};
/// "max_thrust", "thrust_coefficient", "radians", "lopsided box", "reverse rating".
const char* ToString(LayoutWarningKind kind);

struct LayoutWarning {
  LayoutWarningKind kind;
  /// Indices into Layout::thrusters of the unit(s) concerned (empty for the box rule).
  std::vector<int> units;
  /// The field as in the layout file ("thrusters[1].max_thrust", "grid.X"), the value(s) and the
  /// rule, without the file name: "thrusters[1] (\"bow\").max_thrust = 100000: 667x the median 150
  /// of the other units that have it (more than 100x: N among kN?)".
  std::string field;
  std::string value;
  std::string rule;
  /// The numbers behind the rule: the unit's value and the reference it is compared with (the
  /// median; for the box |min| and |max|; for radians the largest angle in degrees and 2 pi).
  double observed = 0.0;
  double reference = 0.0;
  /// "field = value: rule".
  std::string Text() const;
};

/// Every unit slip found in a validated layout, in the order of the rules above. Radians: every angle
/// of the layout (|mount_angle_deg| and max_swing_deg of every unit) below 2 pi, some non-zero; or,
/// when not all are, a unit's angle within its radian range (|mount| <= pi, swing <= pi/2) and
/// within 0.1 % of a non-zero multiple of pi/12 (15 deg written in radians: 0.7854, 1.0472, 1.5708,
/// 3.1416). The box is the attainable set's bounding box when every
/// thruster is limited (AllocationModel; throws InputError for a rank-deficient layout, as
/// generation would), else the grid's axes.
std::vector<LayoutWarning> FindLayoutWarnings(const Layout& layout);

}  // namespace thrustlut
