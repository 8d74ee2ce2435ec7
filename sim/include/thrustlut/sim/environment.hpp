// The weather acting on a vessel (docs/vessels.md#environment): a constant current acting through
// the relative velocity and a mean wind through the vessel's wind model. Directions are in the earth
// frame (x north, y east, angles from x towards y, i.e. clockwise seen from above); each key says
// its convention in its name: a current `towards_deg` (where the water goes, as MSS's beta_Vc) or
// `from_deg`; a wind `from_deg` (where it comes from, as weather is reported) or `towards_deg`.
#pragma once

#include <string>
#include <vector>

#include "thrustlut/sim/vessel.hpp"

namespace thrustlut::sim {

struct Current {
  double speed = 0.0;    ///< m/s
  double towards = 0.0;  ///< rad, earth frame: the direction the water moves
};

struct Wind {
  double speed = 0.0;  ///< m/s, mean (one hour), 10 m above the sea
  double from = 0.0;   ///< rad, earth frame: the direction the wind comes from
  /// Gusts along the mean direction from the NORSOK N-003 (Froya) spectrum (docs/vessels.md#gusts).
  bool gusts = false;
};

/// The NORSOK N-003 / DNV-RP-C205 (Froya) wind spectrum at 10 m: one-sided density of the
/// longitudinal gust speed, (m/s)^2/Hz, at frequency f (Hz) for the one-hour mean u0 (m/s).
double FroyaSpectrum(double f, double u0);

/// A gust time series: a sum of harmonics with the spectrum's variance in each band and random
/// phases from `seed` (docs/vessels.md#gusts). Deterministic: the same seed, the same series.
class GustSeries {
 public:
  GustSeries() = default;
  GustSeries(double mean_speed, unsigned seed);
  /// The gust speed (m/s, zero mean) at time t.
  double operator()(double t) const;
  /// The series' variance, (m/s)^2: the sum of its harmonics' (the spectrum over the band).
  double variance() const;
  static constexpr int kHarmonics = 200;
  static constexpr double kLowest = 1.0 / 3600.0;  ///< Hz: the one-hour mean's period
  static constexpr double kHighest = 0.5;          ///< Hz: faster gusts the hull does not follow

 private:
  std::vector<double> omega_, amplitude_, phase_;
};

/// Slowly varying second-order wave drift (docs/vessels.md#wave-drift): a force in the earth
/// frame along the waves' direction of travel, its magnitude the mean plus a first-order
/// Gauss-Markov process (standard deviation `spread`, correlation time `time_constant`), seeded.
struct WaveDrift {
  double mean = 0.0;             ///< force units
  double from = 0.0;             ///< rad, earth frame: where the waves come from
  double spread = 0.0;           ///< force units, standard deviation of the slow variation
  double time_constant = 100.0;  ///< s
};

struct Environment {
  Current current;
  Wind wind;
  WaveDrift drift;
};

/// Reads an environment file (keys `current`, `wind`, `wave_drift`; docs/vessels.md#environment).
Environment LoadEnvironment(const std::string& path);
Environment ParseEnvironment(const std::string& yaml_text, const std::string& source);

/// The current's velocity in the body frame at heading psi: (u_c, v_c), m/s.
void CurrentInBody(const Current& c, double psi, double out[2]);

/// Wind load on the vessel in the body frame, force units (X, Y, N), at heading psi moving with
/// body velocity (u, v): the relative wind's speed and angle through the vessel's wind model.
/// Zero when the vessel has no wind model. A load on the hull: thrust balances it (environment_loads.hpp).
void WindLoad(const Vessel& v, const Wind& w, double psi, double u, double v_sway, double tau[3]);

/// The current's load on the hull, body frame (environment_loads.hpp), from the vessel's current
/// coefficients (force units; zero without them): q_w = rho_w V_c^2 / 2 at its angle, coming from, from the bow.
void CurrentLoad(const Vessel& v, const Current& c, double psi, double tau[3]);

/// Blendermann's (1994) coefficients (C_X, C_Y, C_N) at relative wind angle gamma (rad, "coming
/// from", clockwise from the bow); centre_x is the lateral area's centroid forward of midships, m.
/// Loads X = q C_X A_F, Y = q C_Y A_L, N = q C_N A_L L.
void BlendermannCoefficients(const WindModel& w, double frontal_area, double lateral_area, double centre_x, double length,
                             double gamma, double c[3]);

/// Wind load coefficients (C_X, C_Y, C_N) of the vessel's model at relative wind angle gamma
/// (rad, "coming from", clockwise from the bow).
void WindCoefficients(const Vessel& v, double gamma, double c[3]);

}  // namespace thrustlut::sim
