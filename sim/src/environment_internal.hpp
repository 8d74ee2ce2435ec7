// Internal to thrustlut_sim: the environment's keys, read inside an environment file or inline in
// a scenario (and its events).
#pragma once

#include <string>

#include "thrustlut/sim/environment.hpp"
#include "thrustlut/yaml_reader.hpp"

namespace thrustlut::sim::detail {

/// `current: {speed, towards_deg | from_deg}` at `path`.
Current ParseCurrent(const YamlReader& r, const YAML::Node& node, const std::string& path);
/// `wind: {speed, from_deg | towards_deg}` at `path`.
Wind ParseWind(const YamlReader& r, const YAML::Node& node, const std::string& path);
/// `wave_drift: {mean, from_deg | towards_deg, spread, time_constant_s}` at `path`.
WaveDrift ParseWaveDrift(const YamlReader& r, const YAML::Node& node, const std::string& path);
/// A mapping with optional `current`, `wind` and `wave_drift`.
Environment ParseEnvironmentNode(const YamlReader& r, const YAML::Node& node, const std::string& path);

}  // namespace thrustlut::sim::detail
