// Shared fixtures of the generator tests (issue 2): layouts, broken layouts, and an independent
// reference implementation of the allocation model and the node QP (docs/allocation.md) that the
// tests hold the generator against. Nothing here calls the code under test except ParseLayout to
// turn YAML text into a Layout.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut::test {

inline constexpr double kPi = 3.14159265358979323846;

// ------------------------------------------------------------------------------------ layouts

/// The paper layout (paper 001 §3.1), written from the table in docs/allocation.md#paper-layout,
/// not copied from tables/layouts/kajiwara2009.yaml (a test checks that the two hash alike).
inline const char* kPaperYaml = R"(name: kajiwara2009
thrusters:
  - {name: aft-starboard, x: -0.8660254037844386, y: 0.5, mount_angle_deg: 120, max_swing_deg: 60, thrust_coefficient: 10}
  - {name: aft-port, x: -0.8660254037844386, y: -0.5, mount_angle_deg: -120, max_swing_deg: 60, thrust_coefficient: 10}
  - {name: bow, x: 1.0, y: 0.0, mount_angle_deg: 0, max_swing_deg: 90, thrust_coefficient: 10}
grid:
  X: {min: -1.0, max: 1.0, points: 5}
  Y: {min: -1.0, max: 1.0, points: 5}
  N: {min: -1.0, max: 1.0, points: 5}
)";

/// Four azimuths, two aft and two forward on diagonal mounts, 75 deg swing (m = 5). Block style on
/// purpose: kBadLayouts edit it line by line, and the line numbers below are the ones messages
/// must name.
inline const char* kQuadYaml = R"(name: test-quad
description: four azimuth thrusters
thrusters:
  - name: aft-port
    x: -1.0
    y: -0.5
    mount_angle_deg: -135
    max_swing_deg: 75
    thrust_coefficient: 8
  - name: aft-starboard
    x: -1.0
    y: 0.5
    mount_angle_deg: 135
    max_swing_deg: 75
    thrust_coefficient: 8
  - name: bow-port
    x: 1.0
    y: -0.4
    mount_angle_deg: -45
    max_swing_deg: 75
    thrust_coefficient: 5
  - name: bow-starboard
    x: 1.0
    y: 0.4
    mount_angle_deg: 45
    max_swing_deg: 75
    thrust_coefficient: 5
grid:
  X: {min: -1.0, max: 1.0, points: 5}
  Y: {min: -1.0, max: 1.0, points: 5}
  N: {min: -1.0, max: 1.0, points: 5}
)";

/// Two thrusters that can only push forward (each swings 30 deg about the bow direction): every
/// tau with X < 0 is infeasible, yet A~ has rank 3.
inline const char* kInfeasibleYaml = R"(name: forward-only
thrusters:
  - {name: port, x: -1.0, y: -0.5, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 10}
  - {name: starboard, x: -1.0, y: 0.5, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 10}
grid:
  X: {min: -1.0, max: 1.0, points: 5}
  Y: {min: -1.0, max: 1.0, points: 5}
  N: {min: -1.0, max: 1.0, points: 5}
)";

/// Three thrusters at one point: A~ has rank 2 (the moment row is a combination of the others).
inline const char* kOnePointYaml = R"(name: one-point
thrusters:
  - {name: a, x: 0.5, y: 0.25, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 10}
  - {name: b, x: 0.5, y: 0.25, mount_angle_deg: 120, max_swing_deg: 60, thrust_coefficient: 10}
  - {name: c, x: 0.5, y: 0.25, mount_angle_deg: -120, max_swing_deg: 60, thrust_coefficient: 10}
)";

/// A named layout for parameterised tests.
struct LayoutFixture {
  const char* name;  ///< gtest-safe name
  const char* yaml;
};
inline const LayoutFixture kPaper{"paper", kPaperYaml};
inline const LayoutFixture kQuad{"quad", kQuadYaml};

/// gtest prints parameters with this (readable test names, no pointer bytes).
inline void PrintTo(const LayoutFixture& f, std::ostream* os) { *os << f.name; }

inline Layout ParseFixture(const LayoutFixture& f) { return ParseLayout(f.yaml, std::string(f.name) + ".yaml"); }

// ------------------------------------------------------------------------------ broken layouts

/// One invalid layout: kQuadYaml with line `line` (1-based) replaced by `replacement` (nullptr:
/// deleted), or `text` as a whole file. The message must contain every string in `expect`.
struct BadLayout {
  const char* name;
  int line = 0;
  const char* replacement = nullptr;
  std::vector<std::string> expect;
  std::string text;  ///< the whole file, when `whole` is set
  bool whole = false;
};

inline void PrintTo(const BadLayout& b, std::ostream* os) { *os << b.name; }

inline std::vector<std::string> SplitLines(const std::string& s) {
  std::vector<std::string> lines;
  std::istringstream in(s);
  std::string l;
  while (std::getline(in, l)) lines.push_back(l);
  return lines;
}

/// kQuadYaml with one line replaced (or deleted when `replacement` is nullptr).
inline std::string EditQuad(int line, const char* replacement) {
  std::vector<std::string> lines = SplitLines(kQuadYaml);
  std::string out;
  for (size_t k = 0; k < lines.size(); ++k) {
    if (static_cast<int>(k) + 1 == line) {
      if (replacement != nullptr) out += std::string(replacement) + "\n";
    } else {
      out += lines[k] + "\n";
    }
  }
  return out;
}

inline std::string BadLayoutText(const BadLayout& b) { return b.whole ? b.text : EditQuad(b.line, b.replacement); }

inline std::string ManyThrusters(int n) {
  std::ostringstream s;
  s << "name: many\nthrusters:\n";
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    s << "  - {name: t" << i << ", x: " << std::cos(a) << ", y: " << std::sin(a)
      << ", mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}\n";
  }
  return s.str();
}

/// Every validation rule of issue 2 §2, each with the file, line, field, value and rule its
/// message must give. The file is called bad.yaml.
inline std::vector<BadLayout> BadLayouts() {
  std::vector<BadLayout> v;
  auto edit = [&](const char* name, int line, const char* replacement, std::vector<std::string> expect) {
    BadLayout b;
    b.name = name;
    b.line = line;
    b.replacement = replacement;
    b.expect = std::move(expect);
    v.push_back(b);
  };
  auto whole = [&](const char* name, std::string text, std::vector<std::string> expect) {
    BadLayout b;
    b.name = name;
    b.text = std::move(text);
    b.whole = true;
    b.expect = std::move(expect);
    v.push_back(b);
  };
  // YAML syntax.
  edit("SyntaxUnclosedFlow", 5, "    x: [-1.0", {"bad.yaml:", "YAML syntax error"});
  edit("SyntaxUnclosedFlowMap", 29, "  X: {min: -1.0, max: 1.0, points: 5", {"bad.yaml:30:4: YAML syntax error"});
  edit("SyntaxTab", 28, "\tgrid:", {"bad.yaml:28:1: YAML syntax error", "tab"});
  edit("SyntaxMapValue", 12, "    y: 0.5: 3", {"bad.yaml:12:11: YAML syntax error"});
  whole("EmptyFile", "", {"bad.yaml", "empty layout file"});
  whole("OnlyComments", "# a layout\n# to be written\n", {"bad.yaml", "empty layout file"});
  whole("RootNotAMap", "- a\n- b\n", {"bad.yaml:1:", "must be a mapping"});
  // Missing keys.
  edit("MissingName", 1, nullptr, {"bad.yaml:1: name: missing required key"});
  whole("MissingThrusters", "name: x\n", {"bad.yaml:1: thrusters: missing required key"});
  edit("MissingThrustCoefficient", 9, nullptr,
       {"bad.yaml:4:", "thrusters[0].thrust_coefficient", "missing required key"});
  edit("MissingGridMax", 29, "  X: {min: -1.0, points: 5}", {"bad.yaml:29:", "grid.X", "give both min and max"});
  edit("GridWithoutBoxUnlimited", 29, "  X: {points: 5}",
       {"bad.yaml:29:", "grid.X", "only when every thruster has max_thrust", "is unlimited"});
  edit("MaxThrustZero", 8, "    max_swing_deg: 75\n    max_thrust: 0",
       {"bad.yaml:9:", "max_thrust = 0:", "must be > 0"});
  edit("MaxThrustNan", 8, "    max_swing_deg: 75\n    max_thrust: .nan", {"bad.yaml:9:", "max_thrust", "must be finite"});
  edit("MaxThrustString", 8, "    max_swing_deg: 75\n    max_thrust: lots",
       {"bad.yaml:9:", "max_thrust = 'lots'", "must be a number"});
  edit("IdleThrustNegative", 8, "    max_swing_deg: 75\n    idle_thrust: -1",
       {"bad.yaml:9:", "idle_thrust = -1:", "must be finite and >= 0"});
  // Capacity shells (issue 19): grid.radial.
  edit("GridRadialUnknown", 28, "grid:\n  kind: shells\n  radial: outwards",
       {"bad.yaml:30:", "grid.radial = 'outwards'", "must be one of cube-norm, capacity-fraction"});
  edit("GridRadialOnBox", 28, "grid:\n  radial: capacity-fraction", {"bad.yaml:29:", "grid.radial", "applies to grid.kind shells only"});
  {
    const std::string base(kQuadYaml);
    whole("GridRadialUnlimited", base.substr(0, base.find("\ngrid:") + 1) + "grid:\n  kind: shells\n  radial: capacity-fraction\n",
          {"bad.yaml:30:", "grid.radial = capacity-fraction", "needs max_thrust on every thruster", "is unlimited"});
  }
  edit("UnknownPolicy", 28, "saturation: {policy: sideways}\ngrid:",
       {"bad.yaml:28:", "saturation.policy = 'sideways'", "must be one of direction, yaw-first"});
  edit("PolygonChordsTooFew", 28, "polygon_chords: 4\ngrid:", {"bad.yaml:28:", "polygon_chords = 4:", "must be in [8, 1024]"});
  // Unknown keys (typos must not be ignored).
  edit("UnknownThrusterKey", 8, "    max_swing_degs: 75",
       {"bad.yaml:8:", "thrusters[0].max_swing_degs", "unknown key"});
  edit("UnknownTopKey", 28, "gird:", {"bad.yaml:28:", "gird", "unknown key"});
  edit("UnknownAxisKey", 29, "  X: {min: -1.0, max: 1.0, point: 5}", {"bad.yaml:29:", "grid.X.point", "unknown key"});
  // A repeated key (a copy-paste slip) would silently keep one of the values.
  edit("DuplicateKey", 9, "    thrust_coefficient: 8\n    max_swing_deg: 80",
       {"bad.yaml:10:", "thrusters[0].max_swing_deg", "duplicate key"});
  edit("DuplicateTopKey", 2, "grid: {}", {"bad.yaml:28:", "grid", "duplicate key"});
  edit("UnknownAxis", 31, "  Z: {min: -1.0, max: 1.0, points: 5}", {"bad.yaml:31:", "grid.Z", "unknown key"});
  // Wrong types.
  edit("WordForNumber", 5, "    x: forward",
       {"bad.yaml:5: thrusters[0] (\"aft-port\").x = 'forward': must be a number"});
  edit("ListForNumber", 6, "    y: [1, 2]", {"bad.yaml:6:", "thrusters[0] (\"aft-port\").y", "must be a number"});
  edit("BoolForNumber", 15, "    thrust_coefficient: true",
       {"bad.yaml:15:", "thrusters[1] (\"aft-starboard\").thrust_coefficient", "'true'", "must be a number"});
  edit("FractionalPoints", 29, "  X: {min: -1.0, max: 1.0, points: 2.5}",
       {"bad.yaml:29: grid.X.points = '2.5': must be an integer"});
  edit("ListForName", 1, "name: [a, b]", {"bad.yaml:1:", "name", "must be a string"});
  whole("ThrusterNotAMap", "name: x\nthrusters:\n  - aft-port\n  - bow\n",
        {"bad.yaml:3:", "thrusters[0]", "must be a mapping"});
  whole("ThrustersNotAList", "name: x\nthrusters: 4\n", {"bad.yaml:2:", "thrusters", "must be a list"});
  // Non-finite numbers.
  edit("InfiniteX", 5, "    x: .inf", {"bad.yaml:5: thrusters[0] (\"aft-port\").x = .inf: must be finite"});
  edit("NanY", 12, "    y: .nan", {"bad.yaml:12:", "thrusters[1] (\"aft-starboard\").y", ".nan", "must be finite"});
  edit("InfiniteGridMax", 30, "  Y: {min: -1.0, max: .inf, points: 5}",
       {"bad.yaml:30:", "grid.Y.max", ".inf", "must be finite"});
  // Range rules.
  edit("NameUppercase", 1, "name: Test-Quad", {"bad.yaml:1:", "name = 'Test-Quad'", "must match [a-z]"});
  edit("NameSpace", 1, "name: test quad", {"bad.yaml:1:", "name = 'test quad'", "must match [a-z]"});
  edit("NameLeadingDigit", 1, "name: 4quad", {"bad.yaml:1:", "name = '4quad'", "must match [a-z]"});
  edit("NameKeyword", 1, "name: class", {"bad.yaml:1:", "name = 'class'", "C++ keyword"});
  edit("MountMinus190", 7, "    mount_angle_deg: -190",
       {"bad.yaml:7:", "thrusters[0] (\"aft-port\").mount_angle_deg = -190:", "must be in (-180, 180]"});
  edit("Mount200", 13, "    mount_angle_deg: 200",
       {"bad.yaml:13:", "thrusters[1] (\"aft-starboard\").mount_angle_deg = 200:", "must be in (-180, 180]"});
  edit("SwingZero", 8, "    max_swing_deg: 0",
       {"bad.yaml:8:", "thrusters[0] (\"aft-port\").max_swing_deg = 0:", "must be in (0, 180]"});
  edit("SwingNegative", 14, "    max_swing_deg: -10",
       {"bad.yaml:14:", "thrusters[1] (\"aft-starboard\").max_swing_deg = -10:", "must be in (0, 180]"});
  // A full sector width given instead of the swing each way: the message must quote 120, not a
  // degree-radian round trip of it.
  edit("Swing200", 20, "    max_swing_deg: 200",
       {"bad.yaml:20:", "thrusters[2] (\"bow-port\").max_swing_deg = 200:", "must be in (0, 180]"});
  edit("Swing180Point5", 26, "    max_swing_deg: 180.5",
       {"bad.yaml:26:", "thrusters[3] (\"bow-starboard\").max_swing_deg = 180.5:", "must be in (0, 180]"});
  edit("CoefficientZero", 9, "    thrust_coefficient: 0",
       {"bad.yaml:9:", "thrusters[0] (\"aft-port\").thrust_coefficient = 0:", "must be > 0"});
  edit("CoefficientNegative", 27, "    thrust_coefficient: -0.1",
       {"bad.yaml:27: thrusters[3] (\"bow-starboard\").thrust_coefficient = -0.1: must be > 0"});
  edit("GridMinZero", 29, "  X: {min: 0, max: 1.0, points: 5}", {"bad.yaml:29:", "grid.X.min = 0:", "< 0"});
  edit("GridMinPositive", 31, "  N: {min: 0.1, max: 1.0, points: 5}", {"bad.yaml:31:", "grid.N.min = 0.1:", "< 0"});
  edit("GridMaxNegative", 30, "  Y: {min: -1.0, max: -0.5, points: 5}", {"bad.yaml:30:", "grid.Y.max = -0.5:", "> 0"});
  edit("GridOnePoint", 31, "  N: {min: -1.0, max: 1.0, points: 1}",
       {"bad.yaml:31:", "grid.N.points = 1:", "must be in [2,"});
  // Thruster names and counts.
  edit("DuplicateName", 10, "  - name: aft-port",
       {"bad.yaml:10:", "thrusters[1] (\"aft-port\").name = 'aft-port'", "duplicate thruster name"});
  whole(
      "OneThruster",
      "name: x\nthrusters:\n  - {name: a, x: 1, y: 0, mount_angle_deg: 0, max_swing_deg: 20, thrust_coefficient: 1}\n",
      {"bad.yaml:3:", "thrusters = 1 thrusters", "must have 2 to 16"});
  whole("NoThrusters", "name: x\nthrusters: []\n", {"bad.yaml:2:", "thrusters = 0 thrusters", "must have 2 to 16"});
  whole("SeventeenThrusters", ManyThrusters(17), {"bad.yaml:3:", "thrusters = 17 thrusters", "must have 2 to 16"});
  return v;
}

// ------------------------------------------------------------ independent reference model

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

/// A~ (docs/allocation.md#allocation-matrix), written per column from the physics rather than as
/// [I; -y x] R: a unit force along the mount direction delta_i0 (column 2i) or across it (2i+1)
/// gives the body force (cos a, sin a) and the yaw moment x F_y - y F_x, with a = delta_i0 or
/// delta_i0 + pi/2.
inline Matrix ReferenceA(const Layout& l) {
  const int n = static_cast<int>(l.thrusters.size());
  Matrix A(3, 2 * n);
  for (int i = 0; i < n; ++i) {
    const Thruster& t = l.thrusters[static_cast<size_t>(i)];
    const double d = t.mount_angle;
    const double fx[2] = {std::cos(d), -std::sin(d)};  // cos(d + pi/2) = -sin d
    const double fy[2] = {std::sin(d), std::cos(d)};   // sin(d + pi/2) = cos d
    for (int k = 0; k < 2; ++k) {
      A(0, 2 * i + k) = fx[k];
      A(1, 2 * i + k) = fy[k];
      A(2, 2 * i + k) = t.x * fy[k] - t.y * fx[k];
    }
  }
  return A;
}

/// The sector half-planes (docs/allocation.md#sectors), both rows for every thruster (2n rows; for
/// theta_bar = pi/2 they coincide up to cos(pi/2) = 6e-17).
inline Matrix ReferenceG(const Layout& l) {
  const int n = static_cast<int>(l.thrusters.size());
  Matrix G = Matrix::Zero(2 * n, 2 * n);
  for (int i = 0; i < n; ++i) {
    const double b = l.thrusters[static_cast<size_t>(i)].max_swing;
    G(2 * i, 2 * i) = -std::sin(b);
    G(2 * i, 2 * i + 1) = std::cos(b);
    G(2 * i + 1, 2 * i) = -std::sin(b);
    G(2 * i + 1, 2 * i + 1) = -std::cos(b);
  }
  return G;
}

/// Answer of the brute-force oracle.
struct OracleAnswer {
  bool feasible = false;
  Vector T;            ///< the optimal T~ (2n)
  double norm2 = 0.0;  ///< |T~|^2
  int candidates = 0;  ///< feasible active subsets seen
};

/// Brute force on min |T~|^2 s.t. A~ T~ = tau, G T~ <= 0 (equivalent to the table QP, since
/// |T~|^2 = |P tau|^2 + |c|^2): every subset W of the 2n half-plane rows with 3 + |W| <= 2n,
/// the minimum-norm solution of [A~; G_W] T~ = [tau; 0] by SVD (independent rows only), kept when
/// feasible; the smallest norm is the optimum (the optimum is the min-norm point of its own active
/// set, and every kept candidate is feasible). Uses nothing from the generator.
inline OracleAnswer BruteForce(const Matrix& A, const Matrix& G, const Eigen::Vector3d& tau) {
  // Candidates may violate by this, relative to max(1, |tau|): SVD round-off of a 3 + |W| row
  // system is ~1e-15; looser than the generator's 1e-12 so the true optimum is never dropped.
  constexpr double kOracleFeasibility = 1e-11;
  // Singular values below this fraction of the largest mark dependent rows (the coinciding rows of
  // a theta_bar = pi/2 thruster differ by 6e-17).
  constexpr double kOracleRank = 1e-9;
  const int cols = static_cast<int>(A.cols());
  const int rows = static_cast<int>(G.rows());
  const double scale = std::fmax(1.0, tau.norm());
  OracleAnswer best;
  for (std::uint32_t w = 0; w < (1u << rows); ++w) {
    const int k = __builtin_popcount(w);
    if (3 + k > cols) continue;
    Matrix M(3 + k, cols);
    Vector rhs = Vector::Zero(3 + k);
    M.topRows(3) = A;
    rhs.head(3) = tau;
    int r = 3;
    for (int j = 0; j < rows; ++j) {
      if ((w >> j) & 1u) M.row(r++) = G.row(j);
    }
    Eigen::JacobiSVD<Matrix> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Vector s = svd.singularValues();
    if (s(s.size() - 1) <= kOracleRank * s(0)) continue;
    const Vector T = svd.solve(rhs);
    if ((G * T).maxCoeff() > kOracleFeasibility * scale) continue;
    ++best.candidates;
    if (!best.feasible || T.squaredNorm() < best.norm2) {
      best.feasible = true;
      best.T = T;
      best.norm2 = T.squaredNorm();
    }
  }
  return best;
}

/// KKT certificate of a claimed optimum T~ of min |T~|^2 s.t. A~ T~ = tau, G T~ <= 0, computed
/// from the reference A~ and G: force error, primal violation, complementarity on the claimed
/// active rows, least-squares multipliers (mu, lambda) of 2 T~ + A~^T mu + G_W^T lambda = 0 by SVD,
/// the stationarity residual they leave, and the smallest lambda. All absolute; callers scale.
struct ReferenceCertificate {
  double force_error = 0.0;      ///< |A~ T~ - tau|_inf
  double max_violation = 0.0;    ///< max(0, max_i (G T~)_i)
  double complementarity = 0.0;  ///< max over claimed rows of |(G T~)_i|
  double stationarity = 0.0;     ///< |2 T~ + A~^T mu + G_W^T lambda|_inf
  double min_multiplier = 0.0;   ///< min lambda (0 when W is empty)
};

inline ReferenceCertificate Certify(const Matrix& A, const Matrix& G, const Eigen::Vector3d& tau, const Vector& T,
                                    const std::vector<int>& active_g_rows) {
  ReferenceCertificate c;
  c.force_error = (A * T - tau).lpNorm<Eigen::Infinity>();
  const Vector g = G * T;
  c.max_violation = std::fmax(0.0, g.maxCoeff());
  const int k = static_cast<int>(active_g_rows.size());
  Matrix J(3 + k, A.cols());  // constraint gradients, one per row
  J.topRows(3) = A;
  for (int j = 0; j < k; ++j) {
    J.row(3 + j) = G.row(active_g_rows[static_cast<size_t>(j)]);
    c.complementarity = std::fmax(c.complementarity, std::fabs(g(active_g_rows[static_cast<size_t>(j)])));
  }
  Eigen::JacobiSVD<Matrix> svd(J.transpose(), Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Vector mult = svd.solve(-2.0 * T);
  c.stationarity = (2.0 * T + J.transpose() * mult).lpNorm<Eigen::Infinity>();
  c.min_multiplier = k > 0 ? mult.tail(k).minCoeff() : 0.0;
  return c;
}

/// Is tau in the cone that the sectors can produce? Independent of the QP: the reachable set is
/// the conic hull of the 2n edge rays (each thruster's force at +-theta_bar, mapped by A~), so tau
/// is feasible iff it is a non-negative combination of at most 3 of them (Caratheodory), or 0.
inline bool ReachableByRays(const Layout& l, const Eigen::Vector3d& tau) {
  // Coefficients may be this negative, and residuals this large, relative to max(1, |tau|).
  constexpr double kConeTolerance = 1e-12;
  const int n = static_cast<int>(l.thrusters.size());
  std::vector<Eigen::Vector3d> rays;
  for (int i = 0; i < n; ++i) {
    const Thruster& t = l.thrusters[static_cast<size_t>(i)];
    for (double sign : {1.0, -1.0}) {
      const double a = t.mount_angle + sign * t.max_swing;
      const Eigen::Vector3d r(std::cos(a), std::sin(a), t.x * std::sin(a) - t.y * std::cos(a));
      rays.push_back(r);
    }
  }
  const double scale = std::fmax(1.0, tau.norm());
  if (tau.norm() == 0.0) return true;
  const int R = static_cast<int>(rays.size());
  for (int a = 0; a < R; ++a) {
    for (int b = a; b < R; ++b) {
      for (int c = b; c < R; ++c) {
        Eigen::Matrix3d M;
        M << rays[static_cast<size_t>(a)], rays[static_cast<size_t>(b)], rays[static_cast<size_t>(c)];
        const Eigen::Vector3d x = M.colPivHouseholderQr().solve(tau);
        if ((M * x - tau).norm() <= kConeTolerance * scale && x.minCoeff() >= -kConeTolerance * scale) return true;
      }
    }
  }
  return false;
}

}  // namespace thrustlut::test
