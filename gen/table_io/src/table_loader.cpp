// LoadTable: a table file read and checked into a Table, step by step in the order of the file's
// sections (format, layout, allocation, grid, per-node arrays, hash). Each step fails with the
// first thing wrong in its section, so the order of the steps decides which error a file with
// several faults reports: keep it. A new section (another table in the file) joins as a step.
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "table_loader.hpp"
#include "thrustlut/pieces.hpp"

namespace thrustlut {
namespace table_io_internal {
namespace {

RowMatrix ToMatrix(const std::vector<double>& v, hsize_t rows, hsize_t cols) {
  RowMatrix m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (size_t k = 0; k < v.size(); ++k) m.data()[k] = v[k];
  return m;
}

GridAxis AxisOf(const std::vector<double>& v) {
  GridAxis a;
  a.min = v.front();
  a.max = v.back();
  a.points = static_cast<int>(v.size());
  return a;
}

std::string PerThruster(hsize_t n) { return std::to_string(n) + " thrusters, from /layout/x"; }

// ---------------------------------------------------------------- format and provenance

// The `format` attribute checked, the `format_version` attribute as it is (tables and sets).
long ReadAnyFormatVersion(const FileReader& r) {
  const std::string format = r.StringAttribute("format");
  if (format != kTableFormatName) {
    r.Fail("attribute 'format'", "is '" + format + "', must be '" + kTableFormatName + "' (not a thrustlut table)");
  }
  return r.IntAttribute("format_version");
}

long ReadFormatVersion(const FileReader& r) {
  const long version = ReadAnyFormatVersion(r);
  if (version == kTableSetFormatVersion) {
    r.Fail("attribute 'format_version'", "is 3: the file is a combination set (several tables, for a layout with "
                                         "forbidden zones or wide sectors): read it with LoadTableSet");
  }
  if (version == kFailureSetFormatVersion) {
    r.Fail("attribute 'format_version'", "is 4: the file is a failure set (the intact table and one per redundancy "
                                         "group failure): read it with LoadFailureSet");
  }
  if (version == kCombinationFailureSetFormatVersion) {
    r.Fail("attribute 'format_version'", "is 5: the file is a failure set of combination sets (a layout with forbidden "
                                         "zones or wide sectors, one set per redundancy group failure): read it with "
                                         "LoadFailureSet");
  }
  if (version != 1 && version != kTableFormatVersion) {
    r.Fail("attribute 'format_version'", "is " + std::to_string(version) + ", this thrustlut reads versions 1 and " +
                                             std::to_string(kTableFormatVersion) + " (and 3, combination sets; 4 and 5, failure sets; regenerate the table)");
  }
  return version;
}

void ReadProvenance(const FileReader& r, const std::string& path, Table* t) {
  t->layout.name = r.StringAttribute("layout_name");
  if (r.HasAttribute("layout_description")) t->layout.description = r.StringAttribute("layout_description");
  t->layout_sha256 = r.StringAttribute("layout_sha256");
  t->generator = r.StringAttribute("generator");
  t->solver = r.StringAttribute("solver");
  const size_t slash = path.find_last_of('/');
  t->layout.source = slash == std::string::npos ? path : path.substr(slash + 1);
}

// ---------------------------------------------------------------- layout

// /layout's per-thruster datasets, before they become Thrusters; version 1 stored neither limits
// nor weights, which keep their defaults.
struct ThrusterArrays {
  std::vector<std::string> names;
  std::vector<double> x, y, mount, swing, k, tmax, idle, weight, swing_weight, reverse, efficiency;
  std::vector<std::int8_t> type;
};

ThrusterArrays ReadGeometry(const FileReader& r) {
  ThrusterArrays a;
  Dims dx;
  a.x = r.Doubles("/layout/x", {}, "", &dx);
  const hsize_t n = dx[0];
  if (n < static_cast<hsize_t>(kMinLayoutThrusters) || n > static_cast<hsize_t>(kMaxLayoutThrusters)) {
    r.Fail("/layout/x", "has " + std::to_string(n) + " thrusters, must have 2 to 16");
  }
  const std::string per_thruster = PerThruster(n);
  a.names = r.Strings("/layout/names", {n}, per_thruster);
  a.y = r.Doubles("/layout/y", {n}, per_thruster);
  a.mount = r.Doubles("/layout/mount_angle", {n}, per_thruster);
  a.swing = r.Doubles("/layout/max_swing", {n}, per_thruster);
  a.k = r.Doubles("/layout/thrust_coefficient", {n}, per_thruster);
  a.tmax.assign(n, std::numeric_limits<double>::infinity());
  a.idle.assign(n, 0.0);
  a.weight.assign(n, 1.0);
  a.swing_weight.assign(n, 1.0);
  a.type.assign(n, 0);
  a.reverse.assign(n, 0.0);
  a.efficiency.assign(n, 1.0);
  return a;
}

// Version 2: the saturation policy, the objective kind and the polygon's chords per turn.
void ReadPolicies(const FileReader& r, Layout* layout) {
  const std::string policy = r.StringAttribute("saturation_policy");
  if (policy == "direction") {
    layout->saturation = SaturationPolicy::kDirection;
  } else if (policy == "yaw-first") {
    layout->saturation = SaturationPolicy::kYawFirst;
  } else if (policy == "least-squares") {
    layout->saturation = SaturationPolicy::kLeastSquares;
    const std::vector<double> w = r.Doubles("/layout/saturation_weights", {3}, "the least-squares policy's (w_X, w_Y, w_N)");
    for (size_t a = 0; a < 3; ++a) {
      if (!(w[a] > 0.0 && w[a] <= 1e6)) {
        r.Fail("/layout/saturation_weights", "element " + std::to_string(a) + " must be in (0, 1e6]");
      }
      layout->saturation_weights[a] = w[a];
    }
  } else {
    r.Fail("attribute 'saturation_policy'", "is '" + policy + "', must be direction, yaw-first or least-squares");
  }
  const std::string objective = r.StringAttribute("objective");
  if (objective == "quadratic") {
    layout->objective.kind = ObjectiveKind::kQuadratic;
  } else if (objective == "biased") {
    layout->objective.kind = ObjectiveKind::kBiased;
  } else if (objective == "power") {
    layout->objective.kind = ObjectiveKind::kPower;
  } else {
    r.Fail("attribute 'objective'", "is '" + objective + "', must be quadratic, biased or power");
  }
  layout->polygon_chords = static_cast<int>(r.IntAttribute("polygon_chords"));
}

// Version 2: thrust limits and the objective's weights (written only when used).
void ReadLimitsAndWeights(const FileReader& r, ThrusterArrays* a) {
  const hsize_t n = a->x.size();
  const std::string per_thruster = PerThruster(n);
  a->tmax = r.Doubles("/layout/max_thrust", {n}, per_thruster, nullptr, /*allow_inf=*/true);
  a->idle = r.Doubles("/layout/idle_thrust", {n}, per_thruster);
  if (r.Exists("/layout/weight")) a->weight = r.Doubles("/layout/weight", {n}, per_thruster);
  if (r.Exists("/layout/swing_weight")) a->swing_weight = r.Doubles("/layout/swing_weight", {n}, per_thruster);
  // Thruster types: all three datasets or none (every thruster an azimuth).
  if (r.Exists("/layout/type") || r.Exists("/layout/max_reverse_thrust") || r.Exists("/layout/reverse_efficiency")) {
    a->type = r.Integers<std::int8_t>("/layout/type", {n}, per_thruster, H5T_NATIVE_INT8);
    a->reverse = r.Doubles("/layout/max_reverse_thrust", {n}, per_thruster);
    a->efficiency = r.Doubles("/layout/reverse_efficiency", {n}, per_thruster);
    for (hsize_t i = 0; i < n; ++i) {
      if (a->type[i] < 0 || a->type[i] > 3) {
        r.Fail("/layout/type", "element " + std::to_string(i) + " is " + std::to_string(a->type[i]) +
                                   ", must be 0 (azimuth), 1 (tunnel), 2 (azimuth-360) or 3 (fixed)");
      }
    }
  }
}

// Version 2, objective biased: the level and the bias pattern B (docs/allocation.md#biased-tables).
void ReadBiasedObjective(const FileReader& r, hsize_t n, Table* t) {
  if (t->layout.objective.kind != ObjectiveKind::kBiased) return;
  const std::string per_thruster = PerThruster(n);
  t->layout.objective.bias = r.Doubles("/objective/bias", {1}, "one level")[0];
  t->bias_pattern = r.Doubles("/objective/bias_pattern", {n, 2}, per_thruster + " and 2 components");
  if (r.Exists("/objective/layout_pattern")) {
    t->layout.objective.pattern = r.Doubles("/objective/layout_pattern", {n, 2}, per_thruster + " and 2 components");
  }
}

void AddThrusters(const ThrusterArrays& a, Layout* layout) {
  for (size_t i = 0; i < a.x.size(); ++i) {
    Thruster th;
    th.name = a.names[i];
    th.x = a.x[i];
    th.y = a.y[i];
    th.mount_angle = a.mount[i];
    th.max_swing = a.swing[i];
    th.thrust_coefficient = a.k[i];
    th.max_thrust = a.tmax[i];
    th.idle_thrust = a.idle[i];
    th.weight = a.weight[i];
    th.swing_weight = a.swing_weight[i];
    th.type = static_cast<ThrusterType>(a.type[i]);
    th.max_reverse_thrust = a.reverse[i];
    th.reverse_efficiency = a.efficiency[i];
    layout->thrusters.push_back(th);
  }
}

// The stored layout, checked by the rules a layout file obeys; returns the number of thrusters.
hsize_t ReadLayout(const FileReader& r, bool v2, Table* t) {
  ThrusterArrays a = ReadGeometry(r);
  const hsize_t n = a.x.size();
  if (v2) {
    ReadPolicies(r, &t->layout);
    ReadLimitsAndWeights(r, &a);
    ReadBiasedObjective(r, n, t);
    for (hsize_t i = 0; i < n; ++i) {
      if (!(a.tmax[i] > 0.0)) r.Fail("/layout/max_thrust", "element " + std::to_string(i) + " must be > 0 (inf = unlimited)");
    }
  }
  AddThrusters(a, &t->layout);
  // The grid kind takes part in the layout's rules (a biased table without limits is a shell table).
  const std::string kind = v2 ? r.StringAttribute("kind", "/grid") : "box";
  if (kind == "shells" || kind == "capacity-shells") {
    t->layout.grid.kind = GridKind::kShells;
  } else if (kind != "box") {
    r.Fail("/grid attribute 'kind'", "is '" + kind + "', must be box, shells or capacity-shells");
  }
  if (kind != "box" && t->layout.saturation == SaturationPolicy::kLeastSquares) {
    r.Fail("/grid attribute 'kind'", "is '" + kind + "': the least-squares saturation policy needs a box grid");
  }
  if (kind == "capacity-shells") {
    const std::string radial = r.StringAttribute("radial", "/grid");
    if (radial != "capacity-fraction") {
      r.Fail("/grid attribute 'radial'", "is '" + radial + "', must be capacity-fraction for kind capacity-shells");
    }
    t->layout.grid.radial = Radial::kCapacityFraction;
  }
  try {
    ValidateLayout(t->layout);
  } catch (const InputError& e) {
    r.Fail("/layout", e.what());
  }
  return n;
}

// ---------------------------------------------------------------- allocation

// A~, P, V2, G and h; the polygon rows follow from the layout, and the stored G and h must have as
// many (version 1 had no limits: h = 0).
void ReadAllocation(const FileReader& r, bool v2, hsize_t n, Table* t) {
  // m = 2n - 3 - tunnels (a tunnel's T~y is not a variable; docs/allocation.md#thruster-types).
  const hsize_t m = static_cast<hsize_t>(t->layout.null_dim());
  const AllocationModel shape(t->layout, RowMatrix::Zero(2 * static_cast<Eigen::Index>(n), 3),
                              RowMatrix::Zero(2 * static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(m)));
  for (hsize_t i = 0; i < n; ++i) t->chords.push_back(shape.chords(static_cast<int>(i)));
  const std::string two_n = "2n = " + std::to_string(2 * n) + ", " +
                            (m == 2 * n - 3 ? "2n-3" : "2n-3-tunnels") + " = " + std::to_string(m);
  t->A = ToMatrix(r.Doubles("/allocation/A", {3, 2 * n}, two_n), 3, 2 * n);
  t->P = ToMatrix(r.Doubles("/allocation/P", {2 * n, 3}, two_n), 2 * n, 3);
  t->V2 = ToMatrix(r.Doubles("/allocation/V2", {2 * n, m}, two_n), 2 * n, m);
  const hsize_t rows = static_cast<hsize_t>(shape.G().rows());
  const std::string rows_why = two_n + ", " + std::to_string(rows) + " rows: 2n sector rows and the chords of /layout";
  t->G = ToMatrix(r.Doubles("/allocation/G", {rows, 2 * n}, v2 ? rows_why : two_n), rows, 2 * n);
  t->h = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows));
  if (!v2) return;
  const std::vector<double> h = r.Doubles("/allocation/h", {rows}, rows_why);
  t->h = Eigen::VectorXd::Map(h.data(), static_cast<Eigen::Index>(rows));
  const std::vector<std::int32_t> chords =
      r.Integers<std::int32_t>("/layout/chords", {n}, PerThruster(n), H5T_NATIVE_INT32);
  for (hsize_t i = 0; i < n; ++i) {
    if (chords[i] != t->chords[i]) {
      r.Fail("/layout/chords", "element " + std::to_string(i) + " is " + std::to_string(chords[i]) +
                                   ", the layout gives " + std::to_string(t->chords[i]));
    }
  }
}

// ---------------------------------------------------------------- grid

// /grid/X, Y, N: the node values of a box table, {min, max} of a shell table's box.
void ReadAxes(const FileReader& r, Table* t) {
  t->axis_x = r.Doubles("/grid/X", {}, "");
  t->axis_y = r.Doubles("/grid/Y", {}, "");
  t->axis_n = r.Doubles("/grid/N", {}, "");
  const std::pair<const char*, const std::vector<double>*> axes[3] = {
      {"/grid/X", &t->axis_x}, {"/grid/Y", &t->axis_y}, {"/grid/N", &t->axis_n}};
  for (const auto& [name, v] : axes) {
    if (v->size() < 2) r.Fail(name, "must have at least 2 points");
    for (size_t i = 1; i < v->size(); ++i) {
      if (!((*v)[i] > (*v)[i - 1])) r.Fail(name, "must be strictly increasing (element " + std::to_string(i) + ")");
    }
    if (!(v->front() < 0.0 && v->back() > 0.0)) r.Fail(name, "range must contain 0 inside (min < 0 < max)");
    // As the runtime view requires: every difference of axis values (cell widths) stays finite.
    if (!std::isfinite(v->back() - v->front())) r.Fail(name, "span max - min must be finite");
  }
  t->layout.grid.X = AxisOf(t->axis_x);
  t->layout.grid.Y = AxisOf(t->axis_y);
  t->layout.grid.N = AxisOf(t->axis_n);
  if (!t->is_shells()) return;
  for (const auto& [name, v] : axes) {
    if (v->size() != 2) r.Fail(name, "has " + std::to_string(v->size()) + " values; a shell table stores {min, max}");
  }
}

void ReadFaceAxis(const FileReader& r, Table* t) {
  t->face_axis = r.Doubles("/grid/face", {}, "");
  if (t->face_axis.size() < 2) r.Fail("/grid/face", "has " + std::to_string(t->face_axis.size()) + " points: M must be >= 2");
  if (t->face_axis.front() != -1.0 || t->face_axis.back() != 1.0) {
    r.Fail("/grid/face", "must run from exactly -1 to exactly 1 (the faces' edges are shared)");
  }
  for (size_t i = 1; i < t->face_axis.size(); ++i) {
    if (!(t->face_axis[i] > t->face_axis[i - 1])) {
      r.Fail("/grid/face", "must be strictly increasing (element " + std::to_string(i) + ")");
    }
  }
}

// Levels kappa of the (|tau| : b) ratio of a bias-shell table: exactly 0, ..., exactly 1, ...,
// exactly 2, and the reference bias level they are relative to.
void ReadBiasRatioShells(const FileReader& r, Table* t) {
  bool one = false;
  for (size_t q = 0; q < t->shells.size(); ++q) {
    one = one || t->shells[q] == 1.0;
    if (q > 0 && !(t->shells[q] > t->shells[q - 1])) {
      r.Fail("/grid/shells", "levels must be strictly increasing (element " + std::to_string(q) + ")");
    }
  }
  if (t->shells.front() != 0.0 || t->shells.back() != 2.0 || !one) {
    r.Fail("/grid/shells", "bias-ratio levels must run from exactly 0 through exactly 1 to exactly 2");
  }
  t->bias_reference = r.Doubles("/objective/bias_reference", {1}, "one level")[0];
  if (!(t->bias_reference > 0.0) || !std::isfinite(t->bias_reference)) {
    r.Fail("/objective/bias_reference", "must be finite and > 0");
  }
}

void ReadShellLevels(const FileReader& r, Table* t) {
  t->shells = r.Doubles("/grid/shells", {}, "");
  if (t->shells.empty()) r.Fail("/grid/shells", "must hold at least one shell level");
  if (t->is_bias_shells()) {
    ReadBiasRatioShells(r, t);
    return;
  }
  // Capacity shells of a biased objective store rho = 0 (the bias allocation at tau = 0) as level 0.
  const bool zero_level = t->is_capacity_shells() && t->layout.objective.kind == ObjectiveKind::kBiased;
  for (size_t q = 0; q < t->shells.size(); ++q) {
    const bool ok = q == 0 && zero_level ? t->shells[0] == 0.0 : t->shells[q] > (q == 0 ? 0.0 : t->shells[q - 1]);
    if (!ok) {
      r.Fail("/grid/shells", zero_level ? "capacity-fraction levels of a biased table must be exactly 0, then > 0 and "
                                          "strictly increasing (element " + std::to_string(q) + ")"
                                        : "levels must be > 0 and strictly increasing (element " + std::to_string(q) + ")");
    }
  }
  if (zero_level && t->shells.size() < 2) r.Fail("/grid/shells", "a biased capacity-shell table needs a level after 0");
}

// Capacity shells: levels rho up to exactly 1, and a capacity c > 0 per face node [6][M][M].
void ReadCapacities(const FileReader& r, Table* t) {
  if (t->shells.back() != 1.0) r.Fail("/grid/shells", "capacity-fraction levels must end at exactly 1 (the boundary)");
  const size_t m = t->face_axis.size();
  t->capacity = r.Doubles("/grid/capacity", {6, m, m}, "6 faces, M x M face points from /grid/face");
  for (size_t q = 0; q < t->capacity.size(); ++q) {
    if (!(t->capacity[q] > 1e-300 && t->capacity[q] < 1e300)) {
      r.Fail("/grid/capacity", "element " + std::to_string(q) + " must be finite and > 0 (a direction's capacity)");
    }
  }
}

// Shell tables: face points, shell levels, the scale S per axis and the face spacing.
void ReadShellGrid(const FileReader& r, Table* t) {
  ReadFaceAxis(r, t);
  ReadShellLevels(r, t);
  const std::vector<double> scale = r.Doubles("/grid/scale", {3}, "S_X, S_Y, S_N");
  for (int a = 0; a < 3; ++a) {
    t->scale_axes[a] = scale[static_cast<size_t>(a)];
    if (!(t->scale_axes[a] > 0.0)) r.Fail("/grid/scale", "element " + std::to_string(a) + " must be > 0");
    if (t->scale_axes[a] != t->layout.grid.Scale(a)) {
      r.Fail("/grid/scale", "element " + std::to_string(a) + " is not max(|min|, max) of its /grid axis");
    }
  }
  if (t->is_capacity_shells()) ReadCapacities(r, t);
  t->layout.grid.face_points = static_cast<int>(t->face_axis.size());
  t->layout.grid.shells = static_cast<int>(t->shells.size());
  t->layout.grid.equiangular = r.StringAttribute("face_spacing", "/grid") == "equiangular";
}

// ---------------------------------------------------------------- per-node arrays

// The shape every per-node dataset starts with, and the reason messages give for it.
struct NodeShape {
  Dims nodes;
  std::string why;
};

NodeShape NodeShapeOf(const Table& t) {
  if (t.is_shells()) {
    return {{6, t.face_axis.size(), t.face_axis.size(), t.shells.size()},
            "6 faces, M x M face points from /grid/face, K shells from /grid/shells"};
  }
  return {{t.axis_x.size(), t.axis_y.size(), t.axis_n.size()}, "the grid sizes from /grid/X, /grid/Y, /grid/N"};
}

// Everything the per-node arrays of the loaded Table take (T, c, target, scale, the records;
// format v1 also reads c), from the declared grid, before any of them is read.
void RequireNodesWithinLimit(const FileReader& r, bool v2, hsize_t n, const Dims& nodes) {
  const hsize_t m = 2 * n - 3;
  std::uint64_t declared = 1;
  for (hsize_t d : nodes) declared = SaturatingMultiply(declared, d);
  const std::uint64_t per_node = 8 * (2 * n + m + 3 + 1 + 3) + 1 + 1 + 4 + (v2 ? 0 : 8 * m);
  r.RequireWithinLimit("/table", "the grid " + DimsText(nodes) + " of " + std::to_string(n) + " thrusters needs " +
                                   std::to_string(declared) + " nodes x " + std::to_string(per_node) + " bytes",
                       SaturatingMultiply(declared, per_node));
}

void ReadNodeArrays(const FileReader& r, bool v2, hsize_t n, const NodeShape& shape, Table* t) {
  const Dims& nodes = shape.nodes;
  if (v2) {
    Dims tdims = nodes;
    tdims.push_back(2 * n);
    Dims targetdims = nodes;
    targetdims.push_back(3);
    t->T = r.Doubles("/table/T", tdims, shape.why + " and 2n = " + std::to_string(2 * n));
    t->scale = r.Doubles("/table/scale", nodes, shape.why);
    t->target = r.Doubles("/table/target", targetdims, shape.why + " and 3 force components");
  } else {
    ReadV1NodeArrays(r, nodes, shape.why, t);
  }
  t->status = r.Integers<std::int8_t>("/table/status", nodes, shape.why, H5T_NATIVE_INT8);
  t->path = r.Integers<std::int8_t>("/table/path", nodes, shape.why, H5T_NATIVE_INT8);
  t->iterations = r.Integers<std::int32_t>("/table/iterations", nodes, shape.why, H5T_NATIVE_INT32);
  t->objective = r.Doubles("/table/objective", nodes, shape.why);
  t->max_violation = r.Doubles("/table/max_violation", nodes, shape.why);
  t->kkt_residual = r.Doubles("/table/kkt_residual", nodes, shape.why);
}

void CheckStatus(const FileReader& r, bool v2, const Table& t) {
  const int top = v2 && t.layout.limited() ? 2 : 1;
  for (size_t i = 0; i < t.status.size(); ++i) {
    if (t.status[i] < 0 || t.status[i] > top) {
      r.Fail("/table/status", "element " + std::to_string(i) + " is " + std::to_string(t.status[i]) +
                                  (top == 2 ? ": must be 0 (optimal), 1 (infeasible) or 2 (saturated)"
                                            : ": must be 0 (optimal) or 1 (infeasible)" +
                                                  std::string(v2 ? " (2, saturated, needs a thruster with max_thrust)" : "")));
    }
  }
}

void CheckLayoutHash(const FileReader& r, bool v2, const Table& t) {
  const std::string hash = v2 ? LayoutSha256(t.layout) : LayoutSha256V1(t.layout);
  if (hash != t.layout_sha256) {
    r.Fail("attribute 'layout_sha256'", "is " + t.layout_sha256 + " but the stored /layout hashes to " + hash +
                                            " (the layout was changed or the table belongs to another layout)");
  }
}

}  // namespace

Table LoadTableFrom(const std::string& path, const LoadOptions& options, const std::string* image,
                    const std::string& prefix) {
  FileReader r(path, options, image);
  r.SetPrefix(prefix);
  const long version = ReadFormatVersion(r);
  const bool v2 = version == 2;
  Table t;
  t.loaded_version = static_cast<int>(version);
  ReadProvenance(r, path, &t);
  const hsize_t n = ReadLayout(r, v2, &t);
  ReadAllocation(r, v2, n, &t);
  ReadAxes(r, &t);
  if (t.is_shells()) ReadShellGrid(r, &t);
  const NodeShape shape = NodeShapeOf(t);
  RequireNodesWithinLimit(r, v2, n, shape.nodes);
  ReadNodeArrays(r, v2, n, shape, &t);
  CheckStatus(r, v2, t);
  if (!v2) ComputeV1Objective(&t);
  CheckLayoutHash(r, v2, t);
  t.SyncThrusterArrays();
  t.SyncCoefficients();
  return t;
}

namespace {

// The set's layout: table 0's with each thruster's own mount, swing and type, and the zones.
Layout ReadSetLayout(const FileReader& r, const Table& first, const std::string& path) {
  const hsize_t n = static_cast<hsize_t>(first.thrusters());
  const std::string per_thruster = PerThruster(n) + " of /tables/0";
  const std::vector<std::string> names = r.Strings("/set/names", {n}, per_thruster);
  const std::vector<double> mount = r.Doubles("/set/mount_angle", {n}, per_thruster);
  const std::vector<double> swing = r.Doubles("/set/max_swing", {n}, per_thruster);
  const std::vector<std::int8_t> type = r.Integers<std::int8_t>("/set/type", {n}, per_thruster, H5T_NATIVE_INT8);
  const std::vector<double> weight = r.Doubles("/set/weight", {n}, per_thruster);
  const std::vector<double> swing_weight = r.Doubles("/set/swing_weight", {n}, per_thruster);
  Layout layout = first.layout;
  layout.name = r.StringAttribute("layout_name");
  layout.description = r.HasAttribute("layout_description") ? r.StringAttribute("layout_description") : "";
  const size_t slash = path.find_last_of('/');
  layout.source = slash == std::string::npos ? path : path.substr(slash + 1);
  for (hsize_t i = 0; i < n; ++i) {
    Thruster& t = layout.thrusters[i];
    if (names[i] != t.name) r.Fail("/set/names", "element " + std::to_string(i) + " is '" + names[i] + "', /tables/0 has '" + t.name + "'");
    if (type[i] < 0 || type[i] > 3) r.Fail("/set/type", "element " + std::to_string(i) + " must be 0, 1, 2 or 3");
    t.mount_angle = mount[i];
    t.max_swing = swing[i];
    t.type = static_cast<ThrusterType>(type[i]);
    t.weight = weight[i];
    t.swing_weight = swing_weight[i];
  }
  // Zones: [Z] owner thruster, from and to (rad); absent without zones.
  if (r.Exists("/set/zone_from") || r.Exists("/set/zone_to") || r.Exists("/set/zone_thruster")) {
    Dims dz;
    const std::vector<double> from = r.Doubles("/set/zone_from", {}, "", &dz);
    const std::string per_zone = std::to_string(dz[0]) + " zones, from /set/zone_from";
    const std::vector<double> to = r.Doubles("/set/zone_to", dz, per_zone);
    const std::vector<std::int32_t> owner = r.Integers<std::int32_t>("/set/zone_thruster", dz, per_zone, H5T_NATIVE_INT32);
    for (size_t z = 0; z < from.size(); ++z) {
      if (owner[z] < 0 || static_cast<hsize_t>(owner[z]) >= n) {
        r.Fail("/set/zone_thruster", "element " + std::to_string(z) + " is " + std::to_string(owner[z]) +
                                         ", must be a thruster index below " + std::to_string(n));
      }
      layout.thrusters[static_cast<size_t>(owner[z])].forbidden_zones.push_back({from[z], to[z]});
    }
  }
  try {
    ValidateLayout(layout);
  } catch (const InputError& e) {
    r.Fail("/set", e.what());
  }
  return layout;
}

}  // namespace

namespace {

// The node utilisation of a combination set's box tables (/tables/<k>/utilisation below the
// reader's prefix): in every box table or in none, one value >= 0 (or +inf) per node.
void ReadSetUtilisation(const FileReader& r, const TableSet& set, std::vector<double>* out) {
  out->clear();
  int stored = 0, box = 0;
  for (size_t k = 0; k < set.tables.size(); ++k) {
    const std::string u = "/tables/" + std::to_string(k) + "/utilisation";
    const Table& t = set.tables[k];
    if (!t.is_shells()) ++box;
    if (!r.Exists(u)) continue;
    if (t.is_shells()) r.Fail(u, "a shell table takes no utilisation (box tables only)");
    ++stored;
    const std::vector<double> v = r.Doubles(u, {static_cast<hsize_t>(t.nodes())}, "one per node of the table", nullptr,
                                            /*allow_inf=*/true);
    for (size_t j = 0; j < v.size(); ++j) {
      if (!(v[j] >= 0.0)) r.Fail(u, "element " + std::to_string(j) + " is " + std::to_string(v[j]) + ": must be >= 0");
    }
    out->insert(out->end(), v.begin(), v.end());
  }
  if (stored != 0 && stored != box) r.Fail("/tables", "every box table has a utilisation, or none does");
}

}  // namespace

TableSet LoadTableSetFrom(const std::string& path, const LoadOptions& options, const std::string* image,
                          const std::string& prefix, std::vector<double>* utilisation) {
  FileReader r(path, options, image);
  r.SetPrefix(prefix);
  const long version = ReadAnyFormatVersion(r);
  if (version != kTableSetFormatVersion) {
    r.Fail("attribute 'format_version'", "is " + std::to_string(version) + ": not a combination set (version 3): read it with LoadTable");
  }
  if (r.StringAttribute("kind") != "combination-set") r.Fail("attribute 'kind'", "must be 'combination-set'");
  TableSet set;
  set.loaded_version = static_cast<int>(version);
  set.generator = r.StringAttribute("generator");
  set.enumerated = r.IntAttribute("combinations_enumerated");
  int count = 0;
  while (count <= kMaxCombinationTables && r.Exists("/tables/" + std::to_string(count))) ++count;
  if (count == 0 || count > kMaxCombinationTables) {
    r.Fail("/tables", "must hold 1 to " + std::to_string(kMaxCombinationTables) + " tables /tables/0, /tables/1, ...");
  }
  if (set.enumerated < count || set.enumerated > kMaxEnumeratedCombinations) {
    r.Fail("attribute 'combinations_enumerated'", "is " + std::to_string(set.enumerated) + ", must be in [" +
                                                      std::to_string(count) + ", " + std::to_string(kMaxEnumeratedCombinations) + "]");
  }
  for (int k = 0; k < count; ++k) {
    set.tables.push_back(LoadTableFrom(path, options, image, prefix + "/tables/" + std::to_string(k)));
  }
  const hsize_t n = static_cast<hsize_t>(set.tables[0].thrusters());
  set.layout = ReadSetLayout(r, set.tables[0], path);
  set.layout_sha256 = r.StringAttribute("layout_sha256");
  if (LayoutSha256(set.layout) != set.layout_sha256) {
    r.Fail("attribute 'layout_sha256'", "is " + set.layout_sha256 + " but the stored /set layout hashes to " +
                                            LayoutSha256(set.layout) + " (the layout was changed)");
  }
  // Each table serves one combination: its layout is exactly that combination's (so its pieces lie
  // inside the layout's allowed sets), its hash says so.
  const std::vector<std::int8_t> combination =
      r.Integers<std::int8_t>("/set/combination", {static_cast<hsize_t>(count), n},
                              std::to_string(count) + " tables in /tables, " + PerThruster(n), H5T_NATIVE_INT8);
  for (int k = 0; k < count; ++k) {
    std::vector<int> c;
    for (hsize_t i = 0; i < n; ++i) {
      const int p = combination[static_cast<size_t>(k) * n + i];
      const Thruster& t = set.layout.thrusters[i];
      const int pieces = t.pieced() ? static_cast<int>(Pieces(t).size()) : 1;
      if (p < 0 || p >= pieces) {
        r.Fail("/set/combination", "table " + std::to_string(k) + ", thruster " + std::to_string(i) + ": piece " +
                                       std::to_string(p) + " must be in [0, " + std::to_string(pieces) + ")");
      }
      c.push_back(p);
    }
    const std::string expected = LayoutSha256(CombinationLayout(set.layout, c));
    if (set.tables[static_cast<size_t>(k)].layout_sha256 != expected) {
      r.Fail("/tables/" + std::to_string(k), "its layout is not the combination /set/combination gives it (hash " +
                                                 set.tables[static_cast<size_t>(k)].layout_sha256 + ", expected " + expected + ")");
    }
    set.combinations.push_back(c);
  }
  if (utilisation != nullptr) ReadSetUtilisation(r, set, utilisation);
  return set;
}

FailureSet LoadFailureSetFrom(const std::string& path, const LoadOptions& options, const std::string* image) {
  FileReader r(path, options, image);
  const long version = ReadAnyFormatVersion(r);
  if (version != kFailureSetFormatVersion && version != kCombinationFailureSetFormatVersion) {
    r.Fail("attribute 'format_version'", "is " + std::to_string(version) + ": not a failure set (version 4 or 5)");
  }
  // Version 5: each configuration's combination set, as a format-3 file's root holds it.
  const bool pieced = version == kCombinationFailureSetFormatVersion;
  if (r.StringAttribute("kind") != "failure-set") r.Fail("attribute 'kind'", "must be 'failure-set'");
  FailureSet set;
  set.generator = r.StringAttribute("generator");
  const long declared = r.IntAttribute("configurations");
  if (declared < 1 || declared > kMaxConfigurations) {
    r.Fail("attribute 'configurations'", "is " + std::to_string(declared) + ", must be in [1, " +
                                             std::to_string(kMaxConfigurations) + "]");
  }
  const hsize_t count = static_cast<hsize_t>(declared);
  const std::vector<std::string> names = r.Strings("/configurations/names", {count}, "one per configuration");
  const std::vector<std::int8_t> authority =
      r.Integers<std::int8_t>("/configurations/authority", {count}, "one per configuration", H5T_NATIVE_INT8);
  const std::vector<std::string> lost = r.Strings("/configurations/lost", {count}, "one per configuration");
  if (authority[0] != 1) r.Fail("/configurations/authority", "configuration 0 (intact) must have a table");
  std::vector<double> intact_u;
  const TableSet intact_set = pieced ? LoadTableSetFrom(path, options, image, "/tables/0", &intact_u) : TableSet{};
  const Table intact = pieced ? Table{} : LoadTableFrom(path, options, image, "/tables/0");
  const Layout& intact_layout = pieced ? intact_set.layout : intact.layout;
  const hsize_t n = static_cast<hsize_t>(intact_layout.thrusters.size());
  const std::vector<std::int8_t> active = r.Integers<std::int8_t>(
      "/configurations/active", {count, n}, std::to_string(count) + " configurations, " + PerThruster(n), H5T_NATIVE_INT8);
  set.layout = intact_layout;
  bool box_u = false, box_without_u = false;  // (format 5) configurations whose box tables have u, and have none
  for (hsize_t k = 0; k < count; ++k) {
    FailureConfiguration c;
    c.name = names[k];
    c.authority = authority[k] == 1;
    c.lost = lost[k];
    std::vector<std::string> working;
    for (hsize_t i = 0; i < n; ++i) {
      const std::int8_t a = active[k * n + i];
      if (a != 0 && a != 1) r.Fail("/configurations/active", "entries must be 0 or 1");
      if (a == 0) c.failed.push_back(static_cast<int>(i));
      if (a == 1) working.push_back(intact_layout.thrusters[i].name);
    }
    if (k == 0 && !c.failed.empty()) r.Fail("/configurations/active", "configuration 0 (intact) must have every thruster");
    if (k > 0 && c.failed.empty()) r.Fail("/configurations/active", "configuration " + std::to_string(k) + " fails no thruster");
    const std::string group = "/tables/" + std::to_string(k);
    if (c.authority && pieced) {
      if (k == 0) {
        c.set = intact_set;
        c.utilisation = intact_u;
      } else {
        c.set = LoadTableSetFrom(path, options, image, group, &c.utilisation);
      }
      std::vector<std::string> got;
      for (const Thruster& t : c.set.layout.thrusters) got.push_back(t.name);
      if (got != working) r.Fail(group, "its thrusters are not configuration " + std::to_string(k) + "'s working ones");
      bool box = false;
      for (const Table& t : c.set.tables) box = box || !t.is_shells();
      box_u = box_u || (box && !c.utilisation.empty());
      box_without_u = box_without_u || (box && c.utilisation.empty());
      if (box_u && box_without_u) r.Fail(group, "every box table of the set has a utilisation, or none does");
    } else if (c.authority) {
      c.table = k == 0 ? intact : LoadTableFrom(path, options, image, group);
      std::vector<std::string> got;
      for (const Thruster& t : c.table.layout.thrusters) got.push_back(t.name);
      if (got != working) r.Fail(group, "its thrusters are not configuration " + std::to_string(k) + "'s working ones");
      const std::string u = group + "/utilisation";
      if (r.Exists(u)) {
        if (c.table.is_shells()) r.Fail(u, "a shell table takes no utilisation (box tables only)");
        const hsize_t nodes = static_cast<hsize_t>(c.table.nodes());
        c.utilisation = r.Doubles(u, {nodes}, "one per node of the table", nullptr, /*allow_inf=*/true);
        for (size_t j = 0; j < c.utilisation.size(); ++j) {
          if (!(c.utilisation[j] >= 0.0)) {
            r.Fail(u, "element " + std::to_string(j) + " is " + std::to_string(c.utilisation[j]) + ": must be >= 0");
          }
        }
      }
      if (k > 0 && c.utilisation.empty() != set.configurations[0].utilisation.empty()) {
        r.Fail(u, "every table with authority has a utilisation, or none does");
      }
    } else if (r.Exists(group)) {
      r.Fail(group, "configuration " + std::to_string(k) + " has no authority and must have no table");
    }
    if (k > 0) set.layout.redundancy_groups.push_back({c.name, c.failed});
    set.configurations.push_back(std::move(c));
  }
  set.layout_sha256 = r.StringAttribute("layout_sha256");
  if (LayoutSha256(set.layout) != set.layout_sha256) {
    r.Fail("attribute 'layout_sha256'", "is " + set.layout_sha256 + " but the intact table's layout hashes to " +
                                            LayoutSha256(set.layout));
  }
  return set;
}

int ReadFileVersion(const std::string& path, const LoadOptions& options, const std::string* image) {
  const FileReader r(path, options, image);
  return static_cast<int>(ReadAnyFormatVersion(r));
}

}  // namespace table_io_internal

bool LoadOptions::IsValid(std::string* why) const {
  if (max_bytes == 0) {
    if (why != nullptr) *why = "max_bytes = 0 must be > 0";
    return false;
  }
  if (!(isolate_seconds > 0.0) || !(isolate_seconds <= 86400.0)) {
    if (why != nullptr) *why = "isolate_seconds = " + std::to_string(isolate_seconds) + " must be in (0, 86400]";
    return false;
  }
  return true;
}

TableSet LoadTableSet(const std::string& path, const LoadOptions& options) {
  using table_io_internal::LoadTableSetFrom;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("LoadOptions: " + why);
  if (!options.isolate) return LoadTableSetFrom(path, options, nullptr);
  const std::string image = table_io_internal::ReadWholeFile(path, options.max_bytes);
  table_io_internal::ProbeInChild(path, options, image, table_io_internal::ProbeKind::kSet);
  return LoadTableSetFrom(path, options, &image);
}

FailureSet LoadFailureSet(const std::string& path, const LoadOptions& options) {
  using table_io_internal::LoadFailureSetFrom;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("LoadOptions: " + why);
  if (!options.isolate) return LoadFailureSetFrom(path, options, nullptr);
  const std::string image = table_io_internal::ReadWholeFile(path, options.max_bytes);
  table_io_internal::ProbeInChild(path, options, image, table_io_internal::ProbeKind::kFailureSet);
  return LoadFailureSetFrom(path, options, &image);
}

int TableFileVersion(const std::string& path, const LoadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("LoadOptions: " + why);
  if (!options.isolate) return table_io_internal::ReadFileVersion(path, options, nullptr);
  // A file from elsewhere is read whole in a child first, as LoadTable does; only then here.
  const std::string image = table_io_internal::ReadWholeFile(path, options.max_bytes);
  table_io_internal::ProbeInChild(path, options, image, table_io_internal::ProbeKind::kAny);
  return table_io_internal::ReadFileVersion(path, options, &image);
}

Table LoadTable(const std::string& path, const LoadOptions& options) {
  using table_io_internal::LoadTableFrom;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("LoadOptions: " + why);
  if (!options.isolate) return LoadTableFrom(path, options, nullptr);
  const std::string image = table_io_internal::ReadWholeFile(path, options.max_bytes);
  table_io_internal::ProbeInChild(path, options, image);
  return LoadTableFrom(path, options, &image);
}

}  // namespace thrustlut
