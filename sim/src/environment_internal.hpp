// Internal to thrustlut_sim: what the readers of vessel, environment and scenario files share, and
// the environment's keys, read inside an environment file or inline in a scenario (and its events).
#pragma once

#include <cstdio>
#include <string>

#include "thrustlut/sim/environment.hpp"
#include "thrustlut/yaml_reader.hpp"

namespace thrustlut::sim::detail {

/// A number as messages quote it (10 significant digits).
inline std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// A number that must be > 0 (>= 0): InputError "file:line: path = value: must be > 0" otherwise.
inline double Positive(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  const double v = r.Number(node, path);
  if (!(v > 0.0)) r.Fail(node, path + " = " + node.Scalar(), "must be > 0");
  return v;
}
inline double NonNegative(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  const double v = r.Number(node, path);
  if (v < 0.0) r.Fail(node, path + " = " + node.Scalar(), "must be >= 0");
  return v;
}

/// `current: {speed, towards_deg | from_deg}` at `path`.
Current ParseCurrent(const YamlReader& r, const YAML::Node& node, const std::string& path);
/// `wind: {speed, from_deg | towards_deg}` at `path`.
Wind ParseWind(const YamlReader& r, const YAML::Node& node, const std::string& path);
/// `wave_drift: {mean, from_deg | towards_deg, spread, time_constant_s}` at `path`.
WaveDrift ParseWaveDrift(const YamlReader& r, const YAML::Node& node, const std::string& path);
/// A mapping with optional `current`, `wind` and `wave_drift`.
Environment ParseEnvironmentNode(const YamlReader& r, const YAML::Node& node, const std::string& path);

}  // namespace thrustlut::sim::detail
