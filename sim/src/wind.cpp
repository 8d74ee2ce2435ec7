// Wind load coefficients of Blendermann (1994) (docs/vessels.md#wind).
//
// Source: W. Blendermann, "Parameter identification of wind loads on ships", Journal of Wind
// Engineering and Industrial Aerodynamics 51 (1994) 339-351, Table 2; the values as Fossen's MSS
// toolbox tabulates them (GNC/blendermann94.m, BDATA, which averages the drilling vessel's ranges).
// Per type: CD_t (transverse drag), CD_l,AF at the bow and the stern (longitudinal drag on the
// frontal area, head and following wind), delta (cross-force parameter), kappa (rolling moment).
#include <cmath>

#include "thrustlut/sim/environment.hpp"

namespace thrustlut::sim {

const std::vector<BlendermannType>& BlendermannTypes() {
  static const std::vector<BlendermannType> types = {
      {"car carrier", 0.95, 0.55, 0.60, 0.80, 1.2},
      {"cargo vessel, loaded", 0.85, 0.65, 0.55, 0.40, 1.7},
      {"cargo vessel, container on deck", 0.85, 0.55, 0.50, 0.40, 1.4},
      {"container ship, loaded", 0.90, 0.55, 0.55, 0.40, 1.4},
      {"destroyer", 0.85, 0.60, 0.65, 0.65, 1.1},
      {"diving support vessel", 0.90, 0.60, 0.80, 0.55, 1.7},
      {"drilling vessel", 1.00, 0.85, 0.925, 0.10, 1.7},  // ranges 0.70-1.00 and 0.75-1.10: midpoints
      {"ferry", 0.90, 0.45, 0.50, 0.80, 1.1},
      {"fishing vessel", 0.95, 0.70, 0.70, 0.40, 1.1},
      {"liquefied natural gas tanker", 0.70, 0.60, 0.65, 0.50, 1.1},
      {"offshore supply vessel", 0.90, 0.55, 0.80, 0.55, 1.2},
      {"passenger liner", 0.90, 0.40, 0.40, 0.80, 1.2},
      {"research vessel", 0.85, 0.55, 0.65, 0.60, 1.4},
      {"speed boat", 0.90, 0.55, 0.60, 0.60, 1.1},
      {"tanker, loaded", 0.70, 0.90, 0.55, 0.40, 3.1},
      {"tanker, in ballast", 0.70, 0.75, 0.55, 0.40, 2.2},
      {"tender", 0.85, 0.55, 0.55, 0.65, 1.1},
  };
  return types;
}

void BlendermannCoefficients(const WindModel& w, double frontal_area, double lateral_area, double centre_x, double length,
                             double gamma, double c[3]) {
  constexpr double kHalfPi = 1.57079632679489661923;
  // gamma: where the relative wind comes from, clockwise from the bow (starboard +pi/2), in (-pi, pi].
  const double cdl_af = std::fabs(gamma) <= kHalfPi ? w.cdl_af_bow : w.cdl_af_stern;
  const double cdl = cdl_af * frontal_area / lateral_area;
  const double s2 = std::sin(2.0 * gamma);
  const double den = 1.0 - 0.5 * w.delta * (1.0 - cdl / w.cdt) * s2 * s2;
  // A head wind pushes aft, a wind from starboard pushes to port (hence the minus signs in this
  // clockwise "coming from" convention).
  c[0] = -cdl_af * std::cos(gamma) / den;
  c[1] = -w.cdt * std::sin(gamma) / den;
  // The lateral force's centre moves forward in bow winds and aft in stern winds (0.18 per rad of
  // |gamma| from abeam); |gamma| keeps the moment antisymmetric for a symmetric hull.
  c[2] = (centre_x / length - 0.18 * (std::fabs(gamma) - kHalfPi)) * c[1];
}

}  // namespace thrustlut::sim
