// The capability environment file (docs/capability.md#environment-file): load tables, or the
// models of a vessel file (sim/vessels), and the analysis' settings.
#include <cmath>
#include <cstdio>
#include <string>

#include "thrustlut/capability/capability.hpp"
#include "thrustlut/sim/environment.hpp"
#include "thrustlut/sim/vessel.hpp"
#include "thrustlut/yaml_reader.hpp"

namespace thrustlut::capability {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kGravity = 9.81;  // m/s^2

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

double Bounded(const YamlReader& r, const YAML::Node& node, const std::string& path, double lo, double hi,
               bool lo_open, const std::string& rule) {
  const double v = r.Number(node, path);
  if (lo_open ? !(v > lo) : !(v >= lo)) r.Fail(node, path + " = " + node.Scalar(), rule);
  if (!(v <= hi)) r.Fail(node, path + " = " + node.Scalar(), rule);
  return v;
}

// rows [[direction_deg, X, Y, N], ...]: directions strictly increasing, spanning less than one turn
// (or exactly one, the last row repeating the first).
LoadTable ParseRows(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence() || node.size() < 2) {
    r.Fail(node, path, "must be a list of at least two rows [direction_deg, X, Y, N]");
  }
  LoadTable t;
  for (size_t k = 0; k < node.size(); ++k) {
    const YAML::Node row = node[k];
    const std::string p = path + "[" + std::to_string(k) + "]";
    if (!row.IsSequence() || row.size() != 4) r.Fail(row, p, "must be a row [direction_deg, X, Y, N] (4 numbers)");
    const double d = r.Number(row[0], p + "[0]");
    if (!t.deg.empty() && !(d > t.deg.back())) {
      r.Fail(row[0], p + "[0] = " + row[0].Scalar(),
             "directions must increase strictly (the previous row has " + Num(t.deg.back()) + ")");
    }
    t.deg.push_back(d);
    t.x.push_back(r.Number(row[1], p + "[1]"));
    t.y.push_back(r.Number(row[2], p + "[2]"));
    t.n.push_back(r.Number(row[3], p + "[3]"));
  }
  const double span = t.deg.back() - t.deg.front();
  if (span > 360.0) {
    r.Fail(node, path, "directions span " + Num(span) + " deg: must be within one turn (360 deg)");
  }
  if (span == 360.0) {
    if (t.x.back() != t.x.front() || t.y.back() != t.y.front() || t.n.back() != t.n.front()) {
      r.Fail(node[node.size() - 1], path + "[" + std::to_string(node.size() - 1) + "]",
             "the row one turn after the first must repeat its loads (the table is periodic)");
    }
    t.deg.pop_back();
    t.x.pop_back();
    t.y.pop_back();
    t.n.pop_back();
  }
  return t;
}

// A table of a model's load at 1-deg steps (exact at whole degrees).
template <typename F>
LoadTable Tabulate(F load) {
  LoadTable t;
  for (int d = 0; d < 360; ++d) {
    double tau[3];
    load(d * kDeg, tau);
    t.deg.push_back(d);
    t.x.push_back(tau[0]);
    t.y.push_back(tau[1]);
    t.n.push_back(tau[2]);
  }
  return t;
}

const sim::Vessel& NeedVessel(const YamlReader& r, const YAML::Node& node, const std::string& path,
                              const sim::Vessel* vessel) {
  if (vessel == nullptr) r.Fail(node, path, "needs the top-level key `vessel` (a vessel file giving the model)");
  return *vessel;
}

void ParseWind(const YamlReader& r, const YAML::Node& w, const sim::Vessel* vessel, CapabilityEnvironment* env) {
  r.CheckKeys(w, "wind", {"reference_speed", "loads", "model"}, {});
  if (w["model"]) {
    const std::string model = r.String(w["model"], "wind.model");
    if (model != "vessel") r.Fail(w["model"], "wind.model = '" + model + "'", "must be vessel (the vessel file's wind model)");
    if (w["loads"] || w["reference_speed"]) r.Fail(w, "wind", "give either model: vessel or loads with reference_speed");
    const sim::Vessel& v = NeedVessel(r, w["model"], "wind.model", vessel);
    if (v.wind.kind == sim::WindModel::Kind::kNone) {
      r.Fail(w["model"], "wind.model", "the vessel file " + v.source + " has no wind_model");
    }
    env->wind_from_vessel = true;
    env->wind_reference_speed = 1.0;
    env->wind = Tabulate([&v](double from, double tau[3]) { sim::WindLoad(v, sim::Wind{1.0, from, false}, 0.0, 0.0, 0.0, tau); });
    return;
  }
  if (!w["loads"]) r.Fail(w, "wind.loads", "missing required key (rows [direction_deg, X, Y, N] at reference_speed)");
  if (!w["reference_speed"]) r.Fail(w, "wind.reference_speed", "missing required key (m/s: the wind speed of the loads)");
  env->wind_reference_speed =
      Bounded(r, w["reference_speed"], "wind.reference_speed", 0.0, 100.0, true, "must be in (0, 100] m/s");
  env->wind = ParseRows(r, w["loads"], "wind.loads");
}

void ParseCurrent(const YamlReader& r, const YAML::Node& c, const sim::Vessel* vessel, CapabilityEnvironment* env) {
  r.CheckKeys(c, "current", {"loads", "speed"}, {});
  if (static_cast<bool>(c["loads"]) == static_cast<bool>(c["speed"])) {
    r.Fail(c, "current", "give exactly one of loads (rows at the current's speed) and speed (with the vessel's model)");
  }
  if (c["loads"]) {
    env->current = ParseRows(r, c["loads"], "current.loads");
    return;
  }
  env->current_speed = Bounded(r, c["speed"], "current.speed", 0.0, 10.0, false, "must be in [0, 10] m/s");
  const sim::Vessel& v = NeedVessel(r, c["speed"], "current.speed", vessel);
  const double speed = env->current_speed;
  env->current = Tabulate([&v, speed](double from, double tau[3]) {
    const sim::Current cur{speed, from + kPi};  // it comes from `from`: the water goes the other way
    if (v.current.kind == sim::WindModel::Kind::kTable) {
      sim::CurrentLoad(v, cur, 0.0, tau);
      return;
    }
    // No current coefficients: the damping of the relative velocity, the vessel at rest (nu_r = -nu_c).
    double nu[3] = {0.0, 0.0, 0.0};
    sim::CurrentInBody(cur, 0.0, nu);
    for (int a = 0; a < 3; ++a) {
      tau[a] = v.quadratic_damping[a] * std::fabs(nu[a]) * nu[a];
      for (int b = 0; b < 3; ++b) tau[a] += v.damping[a][b] * nu[b];
    }
  });
}

void ParseDrift(const YamlReader& r, const YAML::Node& d, CapabilityEnvironment* env) {
  r.CheckKeys(d, "wave_drift", {"loads", "reference_hs", "hs"}, {"loads", "reference_hs", "hs"});
  env->drift = ParseRows(r, d["loads"], "wave_drift.loads");
  env->drift_reference_hs = Bounded(r, d["reference_hs"], "wave_drift.reference_hs", 0.0, 30.0, true, "must be in (0, 30] m");
  const YAML::Node hs = d["hs"];
  if (hs.IsScalar()) {
    const std::string name = r.String(hs, "wave_drift.hs");
    if (name != "pierson-moskowitz") {
      r.Fail(hs, "wave_drift.hs = '" + name + "'", "must be pierson-moskowitz or a table [[wind_speed, Hs], ...]");
    }
    env->pierson_moskowitz = true;
    return;
  }
  if (!hs.IsSequence() || hs.size() < 2) {
    r.Fail(hs, "wave_drift.hs", "must be pierson-moskowitz or a table of at least two rows [wind_speed, Hs]");
  }
  for (size_t k = 0; k < hs.size(); ++k) {
    const std::string p = "wave_drift.hs[" + std::to_string(k) + "]";
    if (!hs[k].IsSequence() || hs[k].size() != 2) r.Fail(hs[k], p, "must be a row [wind_speed, Hs]");
    const double v = r.Number(hs[k][0], p + "[0]");
    const double h = r.Number(hs[k][1], p + "[1]");
    if (v < 0.0 || (!env->hs_wind.empty() && !(v > env->hs_wind.back()))) {
      r.Fail(hs[k][0], p + "[0] = " + hs[k][0].Scalar(), "wind speeds must be >= 0 and increase strictly");
    }
    if (h < 0.0 || (!env->hs_value.empty() && h < env->hs_value.back())) {
      r.Fail(hs[k][1], p + "[1] = " + hs[k][1].Scalar(), "Hs must be >= 0 and must not decrease with the wind");
    }
    env->hs_wind.push_back(v);
    env->hs_value.push_back(h);
  }
}

}  // namespace

Eigen::Vector3d LoadTable::At(double from_deg) const {
  if (deg.empty()) return Eigen::Vector3d::Zero();
  const size_t rows = deg.size();
  const double g = deg[0] + std::fmod(std::fmod(from_deg - deg[0], 360.0) + 360.0, 360.0);  // [deg0, deg0 + 360)
  // The interval [deg[k], deg[k + 1]) holding g; the last one wraps round to deg[0] + 360.
  size_t k = rows - 1, next = 0;
  double end = deg[0] + 360.0;
  for (size_t j = 0; j + 1 < rows; ++j) {
    if (g < deg[j + 1]) {
      k = j;
      next = j + 1;
      end = deg[j + 1];
      break;
    }
  }
  const double f = (g - deg[k]) / (end - deg[k]);
  return Eigen::Vector3d(x[k] + f * (x[next] - x[k]), y[k] + f * (y[next] - y[k]), n[k] + f * (n[next] - n[k]));
}

double CapabilityEnvironment::Hs(double v) const {
  if (drift.empty()) return 0.0;
  // Pierson-Moskowitz's fully developed sea: Hs = 0.21 U^2 / g (U at 19.5 m; here the 10-m wind,
  // an approximation stated in docs/capability.md).
  if (pierson_moskowitz) return 0.21 * v * v / kGravity;
  if (v <= hs_wind.front()) return hs_value.front();
  for (size_t k = 0; k + 1 < hs_wind.size(); ++k) {
    if (v <= hs_wind[k + 1]) {
      return hs_value[k] + (hs_value[k + 1] - hs_value[k]) * (v - hs_wind[k]) / (hs_wind[k + 1] - hs_wind[k]);
    }
  }
  return hs_value.back();  // beyond the table: its last sea state
}

Eigen::Vector3d CapabilityEnvironment::Load(double from_deg, double v) const {
  Eigen::Vector3d tau = current.At(from_deg);
  if (!wind.empty()) tau += wind.At(from_deg) * (v / wind_reference_speed) * (v / wind_reference_speed);
  if (!drift.empty()) {
    const double r = Hs(v) / drift_reference_hs;
    tau += drift.At(from_deg) * r * r;
  }
  return dynamic_allowance * tau;
}

bool CapabilityEnvironment::QuadraticInSpeed() const { return drift.empty(); }

CapabilityEnvironment ParseCapabilityEnvironment(const std::string& yaml_text, const std::string& source,
                                                 const std::string& base_dir) {
  YamlReader r(source);
  const YAML::Node root = ParseYamlDocument(yaml_text, source, "capability environment file");
  r.CheckKeys(root, "",
              {"description", "vessel", "wind", "current", "wave_drift", "dynamic_allowance", "thrust_reserve",
               "heading_step_deg", "max_wind_speed", "resolution"},
              {"wind"});
  CapabilityEnvironment env;
  env.source = source;
  sim::Vessel vessel;
  const sim::Vessel* v = nullptr;
  if (root["vessel"]) {
    const std::string rel = r.String(root["vessel"], "vessel");
    env.vessel = !rel.empty() && rel[0] == '/' ? rel : base_dir + rel;
    // Only the hull's models: the analysed layout is the command's, whatever layout the vessel
    // file names (its layout is not read, so its errors are not the analysis').
    vessel = sim::LoadHull(env.vessel);
    v = &vessel;
  }
  if (root["dynamic_allowance"]) {
    env.dynamic_allowance =
        Bounded(r, root["dynamic_allowance"], "dynamic_allowance", 1.0, 10.0, false, "must be in [1, 10] (DNV: 1.25)");
  }
  if (root["thrust_reserve"]) {
    env.thrust_reserve = Bounded(r, root["thrust_reserve"], "thrust_reserve", 0.0, 0.9, false, "must be in [0, 0.9]");
  }
  if (root["heading_step_deg"]) {
    env.heading_step_deg = Bounded(r, root["heading_step_deg"], "heading_step_deg", 0.0, 90.0, true, "must be in (0, 90]");
    const double count = 360.0 / env.heading_step_deg;
    if (std::fabs(count - std::round(count)) > 1e-9) {
      r.Fail(root["heading_step_deg"], "heading_step_deg = " + root["heading_step_deg"].Scalar(), "must divide 360");
    }
  }
  if (root["max_wind_speed"]) {
    env.max_wind_speed = Bounded(r, root["max_wind_speed"], "max_wind_speed", 0.0, 100.0, true, "must be in (0, 100] m/s");
  }
  if (root["resolution"]) {
    env.resolution = Bounded(r, root["resolution"], "resolution", 1e-4, 5.0, false, "must be in [1e-4, 5] m/s");
  }
  ParseWind(r, root["wind"], v, &env);
  if (root["current"]) ParseCurrent(r, root["current"], v, &env);
  if (root["wave_drift"]) ParseDrift(r, root["wave_drift"], &env);
  return env;
}

CapabilityEnvironment LoadCapabilityEnvironment(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  return ParseCapabilityEnvironment(ReadTextFile(path, "capability environment file"), path, dir);
}

}  // namespace thrustlut::capability
