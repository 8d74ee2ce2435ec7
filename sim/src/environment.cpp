// The environment (docs/vessels.md#environment): current and wind, their files, the wind loads.
#include "thrustlut/sim/environment.hpp"

#include <cmath>
#include <random>

#include "environment_internal.hpp"

namespace thrustlut::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// A direction given as `towards_deg` or `from_deg` (exactly one): returns the "towards" angle, rad.
double Towards(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  const bool to = static_cast<bool>(node["towards_deg"]);
  const bool from = static_cast<bool>(node["from_deg"]);
  if (to == from) r.Fail(node, path, "give exactly one of towards_deg (where it goes) and from_deg (where it comes from)");
  const double deg = r.Number(to ? node["towards_deg"] : node["from_deg"], path + (to ? ".towards_deg" : ".from_deg"));
  return to ? deg * kDeg : std::remainder(deg * kDeg + kPi, 2.0 * kPi);
}

double Speed(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  if (!node["speed"]) r.Fail(node, path + ".speed", "missing required key (m/s)");
  const double v = r.Number(node["speed"], path + ".speed");
  if (v < 0.0) r.Fail(node["speed"], path + ".speed = " + node["speed"].Scalar(), "must be >= 0 m/s");
  if (v > 100.0) r.Fail(node["speed"], path + ".speed = " + node["speed"].Scalar(), "must be <= 100 m/s");
  return v;
}

// Periodic linear interpolation in a coefficient table (rows increasing, within 360 deg).
double Interpolate(const std::vector<double>& deg, const std::vector<double>& value, double gamma_deg) {
  const size_t n = deg.size();
  double g = deg[0] + std::fmod(std::fmod(gamma_deg - deg[0], 360.0) + 360.0, 360.0);  // in [deg0, deg0 + 360)
  for (size_t k = 0; k + 1 < n; ++k) {
    if (g <= deg[k + 1]) return value[k] + (value[k + 1] - value[k]) * (g - deg[k]) / (deg[k + 1] - deg[k]);
  }
  const double span = deg[0] + 360.0 - deg[n - 1];  // the wrap-around interval
  return value[n - 1] + (value[0] - value[n - 1]) * (g - deg[n - 1]) / span;
}

}  // namespace

namespace detail {

Current ParseCurrent(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  r.CheckKeys(node, path, {"speed", "towards_deg", "from_deg"}, {"speed"});
  Current c;
  c.speed = Speed(r, node, path);
  c.towards = Towards(r, node, path);
  return c;
}

Wind ParseWind(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  r.CheckKeys(node, path, {"speed", "towards_deg", "from_deg", "gusts"}, {"speed"});
  Wind w;
  w.speed = Speed(r, node, path);
  if (node["gusts"]) {
    const std::string g = r.String(node["gusts"], path + ".gusts");
    if (g != "norsok" && g != "none") r.Fail(node["gusts"], path + ".gusts = '" + g + "'", "must be norsok or none");
    w.gusts = g == "norsok";
  }
  w.from = std::remainder(Towards(r, node, path) + kPi, 2.0 * kPi);
  return w;
}

WaveDrift ParseWaveDrift(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  r.CheckKeys(node, path, {"mean", "towards_deg", "from_deg", "spread", "time_constant_s"}, {"mean"});
  WaveDrift d;
  d.mean = r.Number(node["mean"], path + ".mean");
  if (d.mean < 0.0) r.Fail(node["mean"], path + ".mean = " + node["mean"].Scalar(), "must be >= 0 (force units; the direction says where it pushes)");
  d.from = std::remainder(Towards(r, node, path) + kPi, 2.0 * kPi);
  if (node["spread"]) {
    d.spread = r.Number(node["spread"], path + ".spread");
    if (d.spread < 0.0) r.Fail(node["spread"], path + ".spread = " + node["spread"].Scalar(), "must be >= 0 (force units)");
  }
  if (node["time_constant_s"]) {
    d.time_constant = r.Number(node["time_constant_s"], path + ".time_constant_s");
    if (!(d.time_constant > 0.0)) {
      r.Fail(node["time_constant_s"], path + ".time_constant_s = " + node["time_constant_s"].Scalar(), "must be > 0 s");
    }
  }
  return d;
}

Environment ParseEnvironmentNode(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  r.CheckKeys(node, path, {"current", "wind", "wave_drift"}, {});
  Environment e;
  const std::string prefix = path.empty() ? "" : path + ".";
  if (node["current"]) e.current = ParseCurrent(r, node["current"], prefix + "current");
  if (node["wind"]) e.wind = ParseWind(r, node["wind"], prefix + "wind");
  if (node["wave_drift"]) e.drift = ParseWaveDrift(r, node["wave_drift"], prefix + "wave_drift");
  return e;
}

}  // namespace detail

Environment ParseEnvironment(const std::string& yaml_text, const std::string& source) {
  const YamlReader r(source);
  return detail::ParseEnvironmentNode(r, ParseYamlDocument(yaml_text, source, "environment file"), "");
}

Environment LoadEnvironment(const std::string& path) { return ParseEnvironment(ReadTextFile(path, "environment file"), path); }

double FroyaSpectrum(double f, double u0) {
  // NORSOK N-003 (2007) §6.3 / DNV-RP-C205 (2010) §2.3.2.14, the Froya spectrum at z = 10 m:
  // S(f) = 320 (u0/10)^2 / (1 + f~^n)^(5/(3n)), f~ = 172 f (u0/10)^-0.75, n = 0.468.
  constexpr double kN = 0.468;
  const double u = u0 / 10.0;
  const double ft = 172.0 * f * std::pow(u, -0.75);
  return 320.0 * u * u / std::pow(1.0 + std::pow(ft, kN), 5.0 / (3.0 * kN));
}

GustSeries::GustSeries(double mean_speed, unsigned seed) {
  if (!(mean_speed > 0.0)) return;
  // Log-spaced bands over [kLowest, kHighest]: amplitude sqrt(2 S(f_k) df_k) at the band's centre,
  // phases uniform from the standard's mt19937_64 (the same on every platform).
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  const double ratio = std::pow(kHighest / kLowest, 1.0 / kHarmonics);
  for (int k = 0; k < kHarmonics; ++k) {
    const double lo = kLowest * std::pow(ratio, k), hi = lo * ratio, f = std::sqrt(lo * hi);
    omega_.push_back(2.0 * kPi * f);
    amplitude_.push_back(std::sqrt(2.0 * FroyaSpectrum(f, mean_speed) * (hi - lo)));
    phase_.push_back(2.0 * kPi * static_cast<double>(rng() >> 11) * 0x1.0p-53);
  }
}

double GustSeries::operator()(double t) const {
  double v = 0.0;
  for (size_t k = 0; k < omega_.size(); ++k) v += amplitude_[k] * std::cos(omega_[k] * t + phase_[k]);
  return v;
}

double GustSeries::variance() const {
  double v = 0.0;
  for (double a : amplitude_) v += 0.5 * a * a;
  return v;
}

void CurrentInBody(const Current& c, double psi, double out[2]) {
  // Earth-frame velocity V (cos beta, sin beta), rotated into the body frame by R(psi)^T.
  const double rel = c.towards - psi;
  out[0] = c.speed * std::cos(rel);
  out[1] = c.speed * std::sin(rel);
}

void WindCoefficients(const Vessel& v, double gamma, double c[3]) {
  const WindModel& w = v.wind;
  c[0] = c[1] = c[2] = 0.0;
  if (w.kind == WindModel::Kind::kTable) {
    const double g = gamma / kDeg;
    c[0] = Interpolate(w.table_deg, w.table_cx, g);
    c[1] = Interpolate(w.table_deg, w.table_cy, g);
    c[2] = Interpolate(w.table_deg, w.table_cn, g);
  } else if (w.kind == WindModel::Kind::kBlendermann) {
    BlendermannCoefficients(w, v.frontal_wind_area, v.lateral_wind_area, v.lateral_area_centre_x, v.length, gamma, c);
  }
}

void CurrentLoad(const Vessel& v, const Current& c, double psi, double tau[3]) {
  tau[0] = tau[1] = tau[2] = 0.0;
  if (v.current.kind != WindModel::Kind::kTable || c.speed == 0.0) return;
  const double gamma = std::remainder(c.towards + kPi - psi, 2.0 * kPi);  // where it comes from, from the bow
  const double g = gamma / kDeg;
  const double q = 0.5 * kWaterDensity * c.speed * c.speed / v.force_unit_newtons;
  tau[0] = q * Interpolate(v.current.table_deg, v.current.table_cx, g) * v.beam * v.draught;
  tau[1] = q * Interpolate(v.current.table_deg, v.current.table_cy, g) * v.length * v.draught;
  tau[2] = q * Interpolate(v.current.table_deg, v.current.table_cn, g) * v.length * v.length * v.draught;
}

void WindLoad(const Vessel& v, const Wind& w, double psi, double u, double v_sway, double tau[3]) {
  tau[0] = tau[1] = tau[2] = 0.0;
  if (v.wind.kind == WindModel::Kind::kNone || w.speed == 0.0) return;
  // The air's velocity relative to the ship, in the body frame: the wind blows towards from + pi.
  const double rel = w.from + kPi - psi;
  const double ax = w.speed * std::cos(rel) - u;
  const double ay = w.speed * std::sin(rel) - v_sway;
  const double speed2 = ax * ax + ay * ay;
  if (speed2 == 0.0) return;
  const double gamma = std::atan2(-ay, -ax);  // where the relative wind comes from, clockwise from the bow
  double c[3];
  WindCoefficients(v, gamma, c);
  const double q = 0.5 * kAirDensity * speed2 / v.force_unit_newtons;  // dynamic pressure in force units per m^2
  tau[0] = q * c[0] * v.frontal_wind_area;
  tau[1] = q * c[1] * v.lateral_wind_area;
  tau[2] = q * c[2] * v.lateral_wind_area * v.length;
}

}  // namespace thrustlut::sim
