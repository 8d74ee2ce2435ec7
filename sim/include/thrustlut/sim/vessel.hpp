// A vessel for the DP loop (docs/vessels.md): its 3-DOF model, dimensions, wind model, thruster
// layout and thruster dynamics, read from a vessel file (YAML) and validated like a layout.
//
// Units are the layout's: force unit F (force_unit: N, kN or MN), metres, seconds. The mass matrix
// is then in F s^2/m (kN: tonnes) and F m s^2 for yaw, linear damping in F s/m, F s, F m s; the
// wind model needs metres and the force unit's size in newtons.
#pragma once

#include <string>
#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut::sim {

/// Wind load coefficients (docs/vessels.md#wind).
struct WindModel {
  enum class Kind { kNone, kBlendermann, kTable };
  Kind kind = Kind::kNone;
  std::string vessel_type;  ///< Blendermann (1994) row, as named in kBlendermannTypes
  /// Blendermann row, copied from the table (or a table of the user's).
  double cdt = 0.0, cdl_af_bow = 0.0, cdl_af_stern = 0.0, delta = 0.0, kappa = 0.0;
  /// Kind::kTable: rows of (relative wind angle gamma deg "coming from", clockwise from the bow,
  /// C_X, C_Y, C_N), increasing in gamma over [0, 360) or [-180, 180), periodic, linear between
  /// rows. Loads X = q C_X A_F, Y = q C_Y A_L, N = q C_N A_L L (q = rho_a V^2 / 2).
  std::vector<double> table_deg, table_cx, table_cy, table_cn;
};

/// One row of Blendermann's (1994) table of wind load parameters.
struct BlendermannType {
  const char* name;
  double cdt, cdl_af_bow, cdl_af_stern, delta, kappa;
};
/// The vessel types of Blendermann (1994) that the vessel file may name (docs/vessels.md#wind).
const std::vector<BlendermannType>& BlendermannTypes();

/// Thruster dynamics in the vessel's terms (docs/vessels.md#thruster-dynamics).
struct ThrusterDynamics {
  double slew_rate = 0.0;              ///< rad/s, largest azimuth turning rate (0: no limit)
  double azimuth_gain = 20.0;          ///< 1/s, the angle loop's gain below the rate limit
  double thrust_time_constant = 1.0;   ///< s, first-order thrust response
  double thrust_rate = 0.0;            ///< fraction of max_thrust per s, largest thrust rate (0: no limit)
  /// The thrust command times max(0, cos(theta_cmd - theta)) while an azimuth turns (the local
  /// control's usual interlock), so that it does not push the wrong way on its way round.
  bool reduce_while_turning = true;
};

struct Vessel {
  std::string name, description;
  std::string source;  ///< file the vessel was read from (messages)
  double force_unit_newtons = 1.0;  ///< 1 N of the file's force unit
  std::string force_unit = "N";
  double mass[3][3] = {};           ///< M = M_RB + M_A (surge, sway, yaw)
  double damping[3][3] = {};        ///< linear D
  double quadratic_damping[3] = {};  ///< per axis: -d |nu_r| nu_r (0: none)
  double length = 0.0, beam = 0.0, draught = 0.0;   ///< m (0: not given)
  double frontal_wind_area = 0.0, lateral_wind_area = 0.0;  ///< m^2 (0: not given)
  double lateral_area_centre_x = 0.0;  ///< m, centroid of the lateral wind area forward of midships
  WindModel wind;
  /// Current load coefficients (docs/vessels.md#current-coefficients): when given (kind kTable), the
  /// current acts as the load q_w (C_X B T, C_Y L T, C_N L^2 T) at its own speed and angle, and the
  /// damping acts on the vessel's own velocity; otherwise the current acts through the damping of
  /// the relative velocity. The table's rows as WindModel's.
  WindModel current;
  std::string layout_path;  ///< as resolved (relative to the vessel file)
  Layout layout;
  std::vector<ThrusterDynamics> dynamics;  ///< one per thruster of the layout
};

/// Reads and validates a vessel file and the layout it names. InputError "file:line: field =
/// value: rule" on bad input: an M that is not symmetric positive definite, a D whose symmetric
/// part is not positive semi-definite, unknown keys, a missing layout, ...
Vessel LoadVessel(const std::string& path);
/// The same from text; the layout path is taken relative to `base_dir`.
Vessel ParseVessel(const std::string& yaml_text, const std::string& source, const std::string& base_dir);

/// The hull alone: a vessel file read and validated like LoadVessel, except that its `layout` is
/// not followed (layout and layout_path stay empty) and its thruster_dynamics are not read, for an
/// analysis that brings its own layout (capability LAYOUT --environment ENV, docs/capability.md).
Vessel LoadHull(const std::string& path);
Vessel ParseHull(const std::string& yaml_text, const std::string& source);

/// The vessel with another thruster layout (same thruster names in the same order, so that the
/// vessel file's thruster dynamics still apply); InputError naming both files otherwise.
Vessel WithLayout(const Vessel& vessel, const std::string& layout_path);

/// Air density used by the wind models, kg/m^3 (dry air at 15 degC, sea level; ISO 2533).
inline constexpr double kAirDensity = 1.226;
/// Sea water density used by the current coefficients, kg/m^3.
inline constexpr double kWaterDensity = 1025.0;

}  // namespace thrustlut::sim
