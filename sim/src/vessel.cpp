// Vessel files (docs/vessels.md#vessel-file): parsing and validation.
#include "thrustlut/sim/vessel.hpp"

#include <Eigen/Dense>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "environment_internal.hpp"
#include "sim_internal.hpp"

namespace thrustlut::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Relative asymmetry |m_ij - m_ji| / max|m| above which a mass matrix is not symmetric (a file
// rounding its entries to 9 or more digits passes).
constexpr double kSymmetryTolerance = 1e-9;
// An eigenvalue of D's symmetric part below -this * max|D| is negative (round-off of a file's digits).
constexpr double kSemiDefiniteTolerance = 1e-12;
using detail::NonNegative;
using detail::Num;
using detail::Positive;
using detail::ToEigen;

using Matrix = double[3][3];

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void ReadMatrix(const YamlReader& r, const YAML::Node& node, const std::string& path, Matrix out) {
  if (!node.IsSequence() || node.size() != 3) r.Fail(node, path, "must be a 3x3 matrix: three rows of three numbers");
  for (size_t i = 0; i < 3; ++i) {
    const YAML::Node row = node[i];
    const std::string rp = path + "[" + std::to_string(i) + "]";
    if (!row.IsSequence() || row.size() != 3) r.Fail(row, rp, "must be a row of three numbers");
    for (size_t j = 0; j < 3; ++j) out[i][j] = r.Number(row[j], rp + "[" + std::to_string(j) + "]");
  }
}

void ValidateMass(const YamlReader& r, const YAML::Node& node, const Matrix m) {
  const Eigen::Matrix3d e = ToEigen(m);
  const double scale = e.cwiseAbs().maxCoeff();
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      if (std::fabs(m[i][j] - m[j][i]) > kSymmetryTolerance * scale) {
        r.Fail(node, "mass_matrix[" + std::to_string(i) + "][" + std::to_string(j) + "] = " + Num(m[i][j]),
               "must equal mass_matrix[" + std::to_string(j) + "][" + std::to_string(i) + "] = " + Num(m[j][i]) +
                   " (M = M_RB + M_A is symmetric)");
      }
    }
  }
  const Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (e + e.transpose()));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (e + e.transpose()));
  if (llt.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0)) {
    r.Fail(node, "mass_matrix", "must be positive definite (smallest eigenvalue " + Num(eig.eigenvalues().minCoeff()) + ")");
  }
}

void ValidateDamping(const YamlReader& r, const YAML::Node& node, const Matrix d) {
  const Eigen::Matrix3d e = ToEigen(d);
  const double scale = e.cwiseAbs().maxCoeff();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (e + e.transpose()));
  const double low = eig.eigenvalues().minCoeff();
  if (low < -kSemiDefiniteTolerance * scale) {
    r.Fail(node, "damping_matrix",
           "its symmetric part must be positive semi-definite (smallest eigenvalue " + Num(low) +
               "): negative damping feeds energy into the vessel");
  }
}

double Unit(const YamlReader& r, const YAML::Node& node, std::string* name) {
  *name = r.String(node, "force_unit");
  if (*name == "N") return 1.0;
  if (*name == "kN") return 1e3;
  if (*name == "MN") return 1e6;
  r.Fail(node, "force_unit = '" + *name + "'", "must be N, kN or MN (the layout's force unit)");
}

void ParseDimensions(const YamlReader& r, const YAML::Node& node, Vessel* v) {
  r.CheckKeys(node, "dimensions", {"length", "beam", "draught", "frontal_wind_area", "lateral_wind_area", "lateral_area_centre_x"}, {});
  if (node["length"]) v->length = Positive(r, node["length"], "dimensions.length");
  if (node["beam"]) v->beam = Positive(r, node["beam"], "dimensions.beam");
  if (node["draught"]) v->draught = Positive(r, node["draught"], "dimensions.draught");
  if (node["frontal_wind_area"]) v->frontal_wind_area = Positive(r, node["frontal_wind_area"], "dimensions.frontal_wind_area");
  if (node["lateral_wind_area"]) v->lateral_wind_area = Positive(r, node["lateral_wind_area"], "dimensions.lateral_wind_area");
  if (node["lateral_area_centre_x"]) v->lateral_area_centre_x = r.Number(node["lateral_area_centre_x"], "dimensions.lateral_area_centre_x");
}

void ParseWindTable(const YamlReader& r, const YAML::Node& node, WindModel* w, const std::string& path = "wind_model.coefficients") {
  if (!node.IsSequence() || node.size() < 2) r.Fail(node, path, "must list at least two rows [gamma_deg, C_X, C_Y, C_N]");
  for (size_t k = 0; k < node.size(); ++k) {
    const std::string rp = path + "[" + std::to_string(k) + "]";
    const YAML::Node row = node[k];
    if (!row.IsSequence() || row.size() != 4) r.Fail(row, rp, "must be [gamma_deg, C_X, C_Y, C_N]");
    const double g = r.Number(row[0], rp + "[0]");
    if (g < -180.0 || g >= 360.0) r.Fail(row[0], rp + "[0] = " + row[0].Scalar(), "must be in [-180, 360) deg");
    if (!w->table_deg.empty() && !(g > w->table_deg.back())) {
      r.Fail(row[0], rp + "[0] = " + row[0].Scalar(), "must be larger than the row before (" + Num(w->table_deg.back()) + "): directions increase");
    }
    if (!w->table_deg.empty() && g - w->table_deg.front() >= 360.0) {
      r.Fail(row[0], rp + "[0] = " + row[0].Scalar(), "must be less than 360 deg after the first row (the table is periodic)");
    }
    w->table_deg.push_back(g);
    w->table_cx.push_back(r.Number(row[1], rp + "[1]"));
    w->table_cy.push_back(r.Number(row[2], rp + "[2]"));
    w->table_cn.push_back(r.Number(row[3], rp + "[3]"));
  }
}

void ParseWind(const YamlReader& r, const YAML::Node& node, Vessel* v) {
  r.CheckKeys(node, "wind_model", {"model", "vessel_type", "coefficients"}, {"model"});
  const std::string model = r.String(node["model"], "wind_model.model");
  WindModel& w = v->wind;
  if (model == "none") {
    w.kind = WindModel::Kind::kNone;
  } else if (model == "blendermann") {
    if (!node["vessel_type"]) r.Fail(node, "wind_model.vessel_type", "missing required key (model blendermann)");
    w.vessel_type = r.String(node["vessel_type"], "wind_model.vessel_type");
    std::string names;
    for (const BlendermannType& t : BlendermannTypes()) {
      names += (names.empty() ? "" : ", ") + std::string(t.name);
      if (Lower(w.vessel_type) == t.name) {
        w.kind = WindModel::Kind::kBlendermann;
        w.cdt = t.cdt;
        w.cdl_af_bow = t.cdl_af_bow;
        w.cdl_af_stern = t.cdl_af_stern;
        w.delta = t.delta;
        w.kappa = t.kappa;
      }
    }
    if (w.kind != WindModel::Kind::kBlendermann) {
      r.Fail(node["vessel_type"], "wind_model.vessel_type = '" + w.vessel_type + "'", "must be one of: " + names);
    }
  } else if (model == "table") {
    if (!node["coefficients"]) r.Fail(node, "wind_model.coefficients", "missing required key (model table)");
    w.kind = WindModel::Kind::kTable;
    ParseWindTable(r, node["coefficients"], &w);
  } else {
    r.Fail(node["model"], "wind_model.model = '" + model + "'", "must be blendermann, table or none");
  }
  if (model != "blendermann" && node["vessel_type"]) r.Fail(node["vessel_type"], "wind_model.vessel_type", "only with model blendermann");
  if (model != "table" && node["coefficients"]) r.Fail(node["coefficients"], "wind_model.coefficients", "only with model table");
  if (w.kind != WindModel::Kind::kNone) {
    if (v->frontal_wind_area <= 0.0 || v->lateral_wind_area <= 0.0 || v->length <= 0.0) {
      r.Fail(node, "wind_model", "needs dimensions.length, frontal_wind_area and lateral_wind_area");
    }
  }
}

void ParseCurrentModel(const YamlReader& r, const YAML::Node& node, Vessel* v) {
  r.CheckKeys(node, "current_model", {"coefficients"}, {"coefficients"});
  v->current.kind = WindModel::Kind::kTable;
  ParseWindTable(r, node["coefficients"], &v->current, "current_model.coefficients");
  if (v->length <= 0.0 || v->beam <= 0.0 || v->draught <= 0.0) {
    r.Fail(node, "current_model", "needs dimensions.length, beam and draught (the loads are on L T and B T)");
  }
}

const std::set<std::string> kDynamicsKeys = {"slew_rate_deg_s", "azimuth_gain_1_s", "thrust_time_constant_s", "thrust_rate_per_s",
                                             "reduce_thrust_while_turning"};

void ParseDynamicsBlock(const YamlReader& r, const YAML::Node& node, const std::string& path, ThrusterDynamics* d) {
  if (node["slew_rate_deg_s"]) d->slew_rate = Positive(r, node["slew_rate_deg_s"], path + ".slew_rate_deg_s") * kPi / 180.0;
  if (node["azimuth_gain_1_s"]) d->azimuth_gain = Positive(r, node["azimuth_gain_1_s"], path + ".azimuth_gain_1_s");
  if (node["thrust_time_constant_s"]) d->thrust_time_constant = Positive(r, node["thrust_time_constant_s"], path + ".thrust_time_constant_s");
  if (node["thrust_rate_per_s"]) d->thrust_rate = Positive(r, node["thrust_rate_per_s"], path + ".thrust_rate_per_s");
  if (node["reduce_thrust_while_turning"]) {
    d->reduce_while_turning = r.Bool(node["reduce_thrust_while_turning"], path + ".reduce_thrust_while_turning");
  }
}

void ParseDynamics(const YamlReader& r, const YAML::Node& node, Vessel* v) {
  std::set<std::string> allowed = kDynamicsKeys;
  allowed.insert("thrusters");
  ThrusterDynamics base;
  if (node) {
    r.CheckKeys(node, "thruster_dynamics", allowed, {});
    ParseDynamicsBlock(r, node, "thruster_dynamics", &base);
  }
  v->dynamics.assign(v->layout.thrusters.size(), base);
  if (!node || !node["thrusters"]) return;
  const YAML::Node per = node["thrusters"];
  if (!per.IsMap()) r.Fail(per, "thruster_dynamics.thrusters", "must map thruster names to their dynamics");
  std::set<std::string> seen;
  for (const auto& kv : per) {
    if (!kv.first.IsScalar()) r.Fail(kv.first, "thruster_dynamics.thrusters", "keys must be thruster names");
    const std::string name = kv.first.Scalar();
    if (!seen.insert(name).second) r.Fail(kv.first, "thruster_dynamics.thrusters." + name, "duplicate key");
    const std::string path = "thruster_dynamics.thrusters." + name;
    size_t i = 0;
    while (i < v->layout.thrusters.size() && v->layout.thrusters[i].name != name) ++i;
    if (i == v->layout.thrusters.size()) r.Fail(kv.first, path, "no thruster of this name in layout " + v->layout_path);
    r.CheckKeys(kv.second, path, kDynamicsKeys, {});
    ParseDynamicsBlock(r, kv.second, path, &v->dynamics[i]);
  }
}

}  // namespace

// The vessel file; with `hull_only` its layout key is read as a string but not followed, and its
// thruster dynamics (which name the layout's thrusters) are left out.
Vessel ParseVesselFile(const std::string& yaml_text, const std::string& source, const std::string& base_dir,
                       bool hull_only) {
  const YamlReader r(source);
  const YAML::Node root = ParseYamlDocument(yaml_text, source, "vessel file");
  r.CheckKeys(root, "",
              {"name", "description", "force_unit", "layout", "mass_matrix", "damping_matrix", "quadratic_damping",
               "dimensions", "wind_model", "current_model", "thruster_dynamics"},
              {"name", "layout", "mass_matrix", "damping_matrix"});
  Vessel v;
  v.source = source;
  v.name = r.String(root["name"], "name");
  if (root["description"]) v.description = r.String(root["description"], "description");
  if (root["force_unit"]) v.force_unit_newtons = Unit(r, root["force_unit"], &v.force_unit);
  ReadMatrix(r, root["mass_matrix"], "mass_matrix", v.mass);
  ValidateMass(r, root["mass_matrix"], v.mass);
  ReadMatrix(r, root["damping_matrix"], "damping_matrix", v.damping);
  ValidateDamping(r, root["damping_matrix"], v.damping);
  if (root["quadratic_damping"]) {
    const YAML::Node q = root["quadratic_damping"];
    if (!q.IsSequence() || q.size() != 3) r.Fail(q, "quadratic_damping", "must be three numbers (surge, sway, yaw)");
    for (size_t a = 0; a < 3; ++a) v.quadratic_damping[a] = NonNegative(r, q[a], "quadratic_damping[" + std::to_string(a) + "]");
  }
  if (root["dimensions"]) ParseDimensions(r, root["dimensions"], &v);
  if (root["wind_model"]) ParseWind(r, root["wind_model"], &v);
  if (root["current_model"]) ParseCurrentModel(r, root["current_model"], &v);
  const std::string layout = r.String(root["layout"], "layout");
  if (hull_only) return v;
  const std::filesystem::path p = std::filesystem::path(layout).is_absolute() ? std::filesystem::path(layout)
                                                                                : std::filesystem::path(base_dir) / layout;
  v.layout_path = p.lexically_normal().string();
  if (!std::filesystem::is_regular_file(p)) r.Fail(root["layout"], "layout = '" + layout + "'", "no such file (" + v.layout_path + ")");
  v.layout = LoadLayout(v.layout_path);
  ParseDynamics(r, root["thruster_dynamics"], &v);
  return v;
}

Vessel ParseVessel(const std::string& yaml_text, const std::string& source, const std::string& base_dir) {
  return ParseVesselFile(yaml_text, source, base_dir, false);
}

Vessel ParseHull(const std::string& yaml_text, const std::string& source) {
  return ParseVesselFile(yaml_text, source, "", true);
}

Vessel WithLayout(const Vessel& vessel, const std::string& layout_path) {
  Vessel v = vessel;
  v.layout = LoadLayout(layout_path);
  v.layout_path = layout_path;
  bool same = v.layout.thrusters.size() == vessel.layout.thrusters.size();
  for (size_t i = 0; same && i < v.layout.thrusters.size(); ++i) same = v.layout.thrusters[i].name == vessel.layout.thrusters[i].name;
  if (!same) {
    std::string a, b;
    for (const Thruster& t : vessel.layout.thrusters) a += (a.empty() ? "" : ", ") + t.name;
    for (const Thruster& t : v.layout.thrusters) b += (b.empty() ? "" : ", ") + t.name;
    throw InputError(layout_path + ": thrusters (" + b + ") are not vessel '" + vessel.name + "'s (" + a + ", from " +
                     vessel.layout_path + "): the vessel file's thruster dynamics name them");
  }
  return v;
}

Vessel LoadVessel(const std::string& path) {
  const std::string text = ReadTextFile(path, "vessel file");
  return ParseVessel(text, path, std::filesystem::path(path).parent_path().string());
}

Vessel LoadHull(const std::string& path) { return ParseHull(ReadTextFile(path, "vessel file"), path); }

}  // namespace thrustlut::sim
