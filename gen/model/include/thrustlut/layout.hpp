// Thruster layout files (YAML): parsing and validation. docs/allocation.md#frame, docs/formats.md.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace thrustlut {

/// Bad user input (layout file, table file, command-line value). The CLI exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a thruster's allowed set is (docs/allocation.md#thruster-types). Each type's set is convex
/// as such; an azimuth's sector wider than 90 deg (swing up to 180) and forbidden zones make it a
/// union of convex pieces, which a combination-table set serves (docs/allocation.md#combinations).
enum class ThrusterType : std::int8_t {
  kAzimuth = 0,     ///< swings |theta| <= theta_bar <= pi about its mount, thrust >= 0 (default)
  kTunnel = 1,      ///< fixed axis along the mount, thrust of either sign: T~y = 0 exactly
  kAzimuth360 = 2,  ///< any direction (no sector); with max_thrust the inscribed polygon
  kFixed = 3,       ///< fixed axis along the mount, thrust >= 0 only (a shaft without rudder): T~y = 0
};
/// "azimuth", "tunnel", "azimuth-360", "fixed".
const char* ToString(ThrusterType type);

/// A set of thrust directions a unit must not point into (its wash would hit another unit or the
/// hull), body frame, rad: from `from` to `to` in the positive sense (x towards y), width in (0, 2 pi).
struct ForbiddenZone {
  double from = 0.0;
  double to = 0.0;
  /// The zone's angular width, rad, in (0, 2 pi): (to - from) reduced to one turn.
  double width() const;
};

/// One thruster. Angles in radians (the YAML file gives degrees).
struct Thruster {
  std::string name;
  double x = 0.0;                   ///< m, forward positive
  double y = 0.0;                   ///< m, starboard positive
  double mount_angle = 0.0;         ///< delta_i0, rad, in (-pi, pi]
  /// theta_bar_i, rad: in (0, pi] for an azimuth (beyond pi/2 not convex), 0 for a tunnel, pi for an
  /// azimuth-360.
  double max_swing = 0.0;
  /// Its thrust lies on its mount axis (tunnel, fixed): T~y = 0 exactly, T~x in
  /// [-max_reverse_thrust, max_thrust] (a fixed unit's reverse rating is 0).
  bool fixed_axis() const { return type == ThrusterType::kTunnel || type == ThrusterType::kFixed; }
  double thrust_coefficient = 0.0;  ///< k_i in T = k n|n|, > 0
  /// Largest thrust T_max,i (force units, > 0); infinity = unlimited (key absent).
  double max_thrust = std::numeric_limits<double>::infinity();
  /// Absolute deadband (force units, >= 0): below it the runtime commands zero thrust, angle held.
  double idle_thrust = 0.0;
  /// Weight w_i of the thruster in the quadratic and biased objectives (sum_i w_i |T~_i - b B_i|^2);
  /// > 0, default 1. A larger weight makes the unit less preferred.
  double weight = 1.0;
  /// Swing weight s_i: the weight of the thrust component across the mount direction (mounting-frame
  /// T~_iy) relative to the component along it, in the quadratic and biased objectives
  /// (w_i [(T~_ix - b B_ix)^2 + s_i (T~_iy - b B_iy)^2]); > 0, default 1. A larger s_i makes the unit
  /// resist turning off its mount direction (docs/allocation.md#swing-weight).
  double swing_weight = 1.0;
  // Thruster types (docs/allocation.md#thruster-types), last so that aggregate initialisers keep
  // their meaning.
  ThrusterType type = ThrusterType::kAzimuth;
  /// Tunnel: the largest reverse thrust (force units, > 0; the layout's default is max_thrust);
  /// 0 for the other types (a fixed unit's: it cannot reverse).
  double max_reverse_thrust = 0.0;
  /// Tunnel: thrust per n|n| in reverse relative to forward (> 0, default 1): reverse thrust is
  /// k e n|n| for n < 0. 1 for the other types.
  double reverse_efficiency = 1.0;
  /// Azimuth and azimuth-360: thrust directions it must not take (docs/allocation.md#combinations).
  std::vector<ForbiddenZone> forbidden_zones{};
  bool limited() const { return max_thrust < std::numeric_limits<double>::infinity(); }
  /// Its allowed set is not convex (a zone, or an azimuth's swing beyond 90 deg): it is served by
  /// convex pieces, one per table of a combination set.
  bool pieced() const;
};

/// What a table stores for a demand beyond the attainable set (docs/allocation.md#saturation).
enum class SaturationPolicy : std::int8_t {
  kDirection = 0,  ///< s * tau with the largest attainable s in [0, 1]
  kYawFirst = 1,   ///< keep N when (0, 0, N) is attainable, shrink (X, Y) by the largest factor
  /// the attainable force nearest tau in the weighted norm |W (p - tau)| (W = diag(w_a / F_a), F_a
  /// the attainable set's extent on axis a), then the objective's optimum for it
  /// (docs/allocation.md#least-squares-saturation); box grids of fully limited layouts only
  kLeastSquares = 2,
};
/// "direction", "yaw-first", "least-squares".
const char* ToString(SaturationPolicy policy);

/// One grid axis: `points` evenly spaced values from `min` to `max` (min < 0 < max).
struct GridAxis {
  double min = -1.0;
  double max = 1.0;
  int points = 33;
  /// min and max were left out of the layout: the generator sets them to the attainable set's
  /// bounding box (only allowed when every thruster is limited).
  bool automatic = false;
  /// The node values; the first is exactly min and the last exactly max.
  std::vector<double> Values() const;
};

/// How the table's nodes are laid out (docs/formats.md, "grid kinds").
enum class GridKind : std::int8_t {
  kBox = 0,     ///< tensor grid in (X, Y, N): `points` per axis
  kShells = 1,  ///< directions on the faces of the cube |tau_a| / S_a <= 1 times cube-norm shells
};
/// "box", "shells".
const char* ToString(GridKind kind);

/// What a shell table's radial coordinate measures (YAML grid.radial, docs/formats.md).
enum class Radial : std::int8_t {
  kCubeNorm = 0,          ///< levels of the cube norm max_a |tau_a| / S_a (the shells of old)
  /// Levels of the fraction rho of each direction's capacity c(p) (the direction policy's factor
  /// of the far point along p); the outer level rho = 1 is the attainable set's boundary.
  kCapacityFraction = 1,
};
/// "cube-norm", "capacity-fraction".
const char* ToString(Radial radial);

/// The grid a limited layout gets when its file names no grid (every thruster limited, objective
/// not biased): capacity-fraction shells of this size (6 M^2 K nodes, 8,664; docs/results.md#capacity-shells).
inline constexpr int kDefaultCapacityFacePoints = 19;
inline constexpr int kDefaultCapacityShells = 4;  ///< biased: 3, plus its stored level rho = 0

struct Grid {
  GridAxis X, Y, N;
  GridKind kind = GridKind::kBox;
  /// Shells: points per face coordinate (M x M per face), in [2, 257].
  int face_points = 17;
  /// Shells with thrust limits: cube-norm levels s_1 < ... < s_K (K in [1, 257]); without limits one
  /// shell at s = 1 and homogeneity serve every magnitude.
  int shells = 8;
  /// Shells: face coordinates u = tan(pi g / 4), g uniform in [-1, 1] (equiangular), or u uniform.
  bool equiangular = true;
  /// Shells: what the levels measure (capacity-fraction needs every thruster limited).
  Radial radial = Radial::kCubeNorm;
  /// True when the layout file named no grid and a fully limited layout got the default capacity shells.
  bool defaulted = false;
  /// Shells: the scale S_a = max(|min_a|, |max_a|) of each axis.
  double Scale(int a) const;
  /// Shells: the face coordinate values, -1 .. 1.
  std::vector<double> FaceValues() const;
};

/// What the node problem minimises (docs/allocation.md#objectives).
enum class ObjectiveKind : std::int8_t {
  kQuadratic = 0,  ///< sum_i w_i |T~_i|^2 (paper 001)
  kBiased = 1,     ///< sum_i w_i |T~_i - b B_i|^2, B a bias allocation (A~ B = 0, inside every sector)
  kPower = 2,      ///< sum_i |T~_i|^(3/2) / sqrt(k_i), proportional to the shaft power
};
/// "quadratic", "biased", "power".
const char* ToString(ObjectiveKind kind);

struct Objective {
  ObjectiveKind kind = ObjectiveKind::kQuadratic;
  /// Biased: the level b (force units, >= 0): b B has largest thrust b, since B is normalised to a
  /// largest thrust of 1.
  double bias = 0.0;
  /// Biased: an explicit bias allocation B in mounting-frame components (T1x, T1y, ..., Tnx, Tny),
  /// normalised when used; empty = computed from the layout (BiasPattern).
  std::vector<double> pattern;
  bool is_default() const { return kind == ObjectiveKind::kQuadratic; }
};

/// Thrusters that one failure takes out together: a switchboard, an engine room
/// (docs/capability.md#redundancy-groups). Layout key `redundancy_groups`.
struct RedundancyGroup {
  std::string name;            ///< [a-z][a-z0-9_-]*, unique among the groups
  std::vector<int> thrusters;  ///< indices into Layout::thrusters, increasing, at least one
};

inline constexpr int kDefaultPolygonChords = 64;  // loses at most 0.12 % of capacity
inline constexpr int kMinPolygonChords = 8;
inline constexpr int kMaxPolygonChords = 1024;
/// Points per axis of the box a least-squares layout without a grid gets (on the attainable box).
inline constexpr int kDefaultLeastSquaresBoxPoints = 25;

/// A validated layout.
struct Layout {
  std::string name;         ///< [a-z][a-z0-9_-]*: file stem and (with '-' -> '_') C++ namespace
  std::string description;  ///< free text, may be empty
  std::vector<Thruster> thrusters;
  Grid grid;
  SaturationPolicy saturation = SaturationPolicy::kDirection;
  /// least-squares: the dimensionless weights (w_X, w_Y, w_N) of each axis' miss, measured in units of
  /// that axis' attainable extent (YAML saturation.weights; 1 each by default).
  std::array<double, 3> saturation_weights{{1.0, 1.0, 1.0}};
  /// Chords of the inscribed thrust polygon per full turn (each limited thruster's arc gets
  /// ceil(chords * 2 theta_bar / 2 pi) of them); capacity lost at worst: 1 - cos(pi / chords).
  int polygon_chords = kDefaultPolygonChords;
  Objective objective;
  std::string source;  ///< file name (without folder) it was read from, for banners and messages
  /// The groups the file names (`redundancy_groups`), in its order; empty when it names none.
  std::vector<RedundancyGroup> redundancy_groups;

  /// The single failures to analyse: the file's groups, then one group per thruster that is in
  /// none, named after that thruster (so without the key, each thruster is its own group).
  std::vector<RedundancyGroup> FailureGroups() const {
    std::vector<RedundancyGroup> groups = redundancy_groups;
    std::vector<bool> grouped(thrusters.size(), false);
    for (const RedundancyGroup& g : redundancy_groups) {
      for (int i : g.thrusters) grouped[static_cast<size_t>(i)] = true;
    }
    for (size_t i = 0; i < thrusters.size(); ++i) {
      if (!grouped[i]) groups.push_back({thrusters[i].name, {static_cast<int>(i)}});
    }
    return groups;
  }

  /// True when some thruster has a max_thrust (the table then saturates).
  bool limited() const {
    for (const Thruster& t : thrusters) {
      if (t.limited()) return true;
    }
    return false;
  }
  /// True when some thruster is not of type azimuth (then the types are stored and hashed).
  bool typed() const {
    for (const Thruster& t : thrusters) {
      if (t.type != ThrusterType::kAzimuth) return true;
    }
    return false;
  }
  /// True when some thruster's allowed set is not convex (Thruster::pieced): the layout is served by
  /// a set of combination tables (docs/allocation.md#combinations).
  bool pieced() const {
    for (const Thruster& t : thrusters) {
      if (t.pieced()) return true;
    }
    return false;
  }
  /// Number of fixed-axis thrusters (tunnels, fixed): each removes its T~y from the variables.
  int tunnels() const {
    int count = 0;
    for (const Thruster& t : thrusters) count += t.fixed_axis() ? 1 : 0;
    return count;
  }
  /// Null-space dimension m = 2n - 3 - tunnels (docs/allocation.md#thruster-types).
  int null_dim() const { return 2 * static_cast<int>(thrusters.size()) - 3 - tunnels(); }
  /// True when some thruster's weight or swing weight is not 1.
  bool weighted() const {
    for (const Thruster& t : thrusters) {
      if (t.weight != 1.0 || t.swing_weight != 1.0) return true;
    }
    return false;
  }
  /// True when some thruster's swing weight is not 1.
  bool swing_weighted() const {
    for (const Thruster& t : thrusters) {
      if (t.swing_weight != 1.0) return true;
    }
    return false;
  }
  /// The objective's weight per thrust component, (w_i, w_i s_i) for thruster i in the order of T~.
  std::vector<double> component_weights() const {
    std::vector<double> w;
    w.reserve(2 * thrusters.size());
    for (const Thruster& t : thrusters) {
      w.push_back(t.weight);
      w.push_back(t.weight * t.swing_weight);
    }
    return w;
  }
  bool all_limited() const {
    for (const Thruster& t : thrusters) {
      if (!t.limited()) return false;
    }
    return !thrusters.empty();
  }
};

inline constexpr int kMinLayoutThrusters = 2;
inline constexpr int kMaxLayoutThrusters = 16;

/// Reads and validates a layout file. Throws InputError "file:line: field = value: rule".
/// Does not check the rank of the allocation matrix (AllocationModel does).
Layout LoadLayout(const std::string& path);

/// Same, from YAML text; `source` (a path) names it in messages; Layout::source is its file name.
Layout ParseLayout(const std::string& yaml_text, const std::string& source);

/// Checks every range rule of an already built layout (used for layouts read from table files).
/// Throws InputError naming `source`, the field, the value and the rule.
void ValidateLayout(const Layout& layout);

/// The layout with the default box grid: `points` per axis, every axis automatic (the generator
/// sets it to the attainable set's bounding box, symmetric about 0 under least-squares).
Layout WithDefaultBox(const Layout& layout, int points);

/// The layout under the least-squares saturation policy (docs/allocation.md#least-squares-saturation),
/// its weights kept: a box grid stays; shells give way to the default box (automatic axes,
/// kDefaultLeastSquaresBoxPoints per axis), since the policy's targets are not radial. Every
/// thruster must be limited (InputError otherwise).
Layout WithLeastSquaresSaturation(const Layout& layout);

/// The C++ identifier the layout name becomes ('-' replaced by '_').
std::string CppIdentifier(const std::string& layout_name);

/// Degrees to radians as every component converts them.
double DegToRad(double deg);
double RadToDeg(double rad);

}  // namespace thrustlut
