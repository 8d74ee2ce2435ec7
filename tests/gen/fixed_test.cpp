// Fixed one-way thrusters (issue 33: `type: fixed`, a shaft propeller without rudder or a waterjet
// in fixed mode): thrust >= 0 along the mount, never across it. The fixture is skadipy's milliAmpere
// arrangement (four fixed units at the corners pointing +-45 and +-135 deg, limits [0, rating]),
// made asymmetric (ratings 1, 0.8, 0.6, 0.4 and one unit moved) so that a sign error in the one-way
// bound shows. Its allocation has one free variable: with B the 3 x 4 force matrix, every exact
// answer is T0 + c v (T0 the minimum-norm solution, v B's null vector), and the bounds
// 0 <= T <= rating cut an interval of c. The reference optimum of sum T_i^2 is the point of that
// interval nearest c = 0 (T0 is orthogonal to v), written here with nothing from the generator.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "test_util.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/layout_warnings.hpp"
#include "thrustlut/scales.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

constexpr unsigned kSeed = 3303;
// Stored node vs the reference optimum, relative to the largest rating: both are exact optima of
// the same strictly convex problem; the certificate of the stored one is 1e-12 of the node scale.
constexpr double kNodeTolerance = 1e-9;
// An `ok` command's force against tau, in units of the axes' scales (round-off).
constexpr double kForceTolerance = 1e-12;
// A thrust below 0 by more than this fraction of the rating would be a reverse push.
constexpr double kOneWayTolerance = 0.0;  // the projection clamps exactly: not even round-off

constexpr const char* kMilliAmpere = R"(
name: fixed-corners
thrusters:
  - {name: fore-port, type: fixed, x: 0.3, y: -0.1, mount_angle_deg: 45, thrust_coefficient: 1, max_thrust: 1}
  - {name: fore-stbd, type: fixed, x: 0.3, y: 0.1, mount_angle_deg: -45, thrust_coefficient: 1, max_thrust: 0.8}
  - {name: aft-port, type: fixed, x: -0.3, y: -0.1, mount_angle_deg: 135, thrust_coefficient: 1, max_thrust: 0.6}
  - {name: aft-stbd, type: fixed, x: -0.35, y: 0.12, mount_angle_deg: -135, thrust_coefficient: 1, max_thrust: 0.4}
grid: {X: {points: 9}, Y: {points: 9}, N: {points: 9}}
)";

Layout Scaled(Layout layout, double force) {
  for (Thruster& t : layout.thrusters) t.max_thrust *= force;
  return layout;
}

Table Build(const Layout& layout) {
  BuildOptions options;
  options.solver = SolverKind::kActiveSet;
  options.jobs = 1;
  BuildStats stats;
  return BuildTable(layout, options, &stats);
}

// The reference: the optimum of sum T_i^2 over B T = tau, 0 <= T_i <= rating_i, or false when the
// bounds leave no c (tau unattainable). `margin` is how far inside the interval is from empty,
// relative to |v|-scaled thrust, so that nodes on the attainable boundary can be told apart.
struct Reference {
  bool feasible = false;
  double margin = 0.0;
  Eigen::Vector4d thrust = Eigen::Vector4d::Zero();
};

Reference Solve(const Layout& layout, const Eigen::Vector3d& tau) {
  Eigen::Matrix<double, 3, 4> B;
  Eigen::Vector4d rating;
  for (int i = 0; i < 4; ++i) {
    const Thruster& t = layout.thrusters[static_cast<size_t>(i)];
    const double c = std::cos(t.mount_angle), s = std::sin(t.mount_angle);
    B.col(i) << c, s, t.x * s - t.y * c;
    rating(i) = t.max_thrust;
  }
  const Eigen::Vector4d t0 = B.transpose() * (B * B.transpose()).ldlt().solve(tau);
  const Eigen::FullPivLU<Eigen::Matrix<double, 3, 4>> lu(B);
  Eigen::Vector4d v = lu.kernel().col(0);
  v.normalize();
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    // 0 <= t0_i + c v_i <= rating_i.
    if (std::fabs(v(i)) < 1e-14) {
      if (t0(i) < 0.0 || t0(i) > rating(i)) return {};
      continue;
    }
    const double a = -t0(i) / v(i), b = (rating(i) - t0(i)) / v(i);
    lo = std::max(lo, std::min(a, b));
    hi = std::min(hi, std::max(a, b));
  }
  Reference r;
  r.margin = (hi - lo) / rating.maxCoeff();
  r.feasible = lo <= hi;
  r.thrust = t0 + std::clamp(0.0, lo, hi) * v;
  return r;
}

class FixedCorners : public ::testing::TestWithParam<double> {};

TEST_P(FixedCorners, NodesAreTheReferenceOptimumAndCommandsNeverReverse) {
  const double force = GetParam();
  const Layout layout = Scaled(ParseLayout(kMilliAmpere, "fixed-corners.yaml"), force);
  ASSERT_EQ(layout.null_dim(), 1);
  const Table built = Build(layout);
  test::TempDir dir;
  WriteTable(built, dir / "t.h5");
  const Table t = LoadTable(dir / "t.h5");
  for (int i = 0; i < 4; ++i) EXPECT_EQ(t.layout.thrusters[static_cast<size_t>(i)].type, ThrusterType::kFixed);
  const CheckReport rep = CheckTable(t, 200, kSeed);
  EXPECT_TRUE(rep.pass()) << rep.ToText();

  // Every node against the reference: ok where the reference is feasible, the same thrusts.
  int compared = 0, unattainable = 0;
  for (long k = 0; k < t.nodes(); ++k) {
    const Reference ref = Solve(layout, t.TauAt(k));
    if (std::fabs(ref.margin) < 1e-9) continue;  // on the attainable boundary: either answer is right
    if (!ref.feasible) {
      ++unattainable;
      EXPECT_NE(t.status[static_cast<size_t>(k)], 0) << "node " << k << " is not attainable";
      continue;
    }
    ASSERT_EQ(t.status[static_cast<size_t>(k)], 0) << "node " << k << " tau = " << t.TauAt(k).transpose();
    ++compared;
    for (int i = 0; i < 4; ++i) {
      const size_t at = static_cast<size_t>(k) * 8 + 2 * static_cast<size_t>(i);
      const double tx = t.T[at], ty = t.T[at + 1];
      EXPECT_NEAR(tx, ref.thrust(i), kNodeTolerance * force) << "node " << k << " unit " << i;
      EXPECT_EQ(ty, 0.0) << "a fixed unit has no thrust across its mount";
    }
  }
  EXPECT_GT(compared, 50);
  EXPECT_GT(unattainable, 50) << "the box's corners are beyond the asymmetric set";

  // Through the runtime: never a reverse push, never above the rating, force exact where ok.
  TableCheck check;
  const TableView view = TableView::Create(t.Data(), &check);
  ASSERT_TRUE(view.valid()) << ToString(check.error);
  ASSERT_TRUE(view.has_fixed_axis());
  EXPECT_FALSE(view.has_tunnel());
  Allocator alloc(view);
  const Scales scales = ScalesOf(t);
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  int ok = 0;
  for (int s = 0; s < 4000; ++s) {
    const double m = std::pow(10.0, -3.0 + 3.0 * std::fabs(u(rng)) / 1.2);
    const Eigen::Vector3d tau = m * Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(scales.force);
    ThrusterCommand cmd[kMaxThrusters];
    double produced[3];
    const AllocStatus st = alloc.Allocate(tau.data(), cmd, produced);
    for (int i = 0; i < 4; ++i) {
      const Thruster& th = layout.thrusters[static_cast<size_t>(i)];
      EXPECT_GE(cmd[i].thrust, -kOneWayTolerance * th.max_thrust) << ToString(st) << " unit " << i;
      EXPECT_GE(cmd[i].speed, 0.0);
      EXPECT_LE(cmd[i].thrust, th.max_thrust * (1.0 + 1e-12));
      EXPECT_EQ(cmd[i].ty, 0.0);
      EXPECT_EQ(cmd[i].azimuth, th.mount_angle);
    }
    // The reported force is the commands' force, whatever the status.
    Eigen::Vector3d from_commands = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const Thruster& th = layout.thrusters[static_cast<size_t>(i)];
      const double c = std::cos(th.mount_angle), sn = std::sin(th.mount_angle);
      from_commands += cmd[i].thrust * Eigen::Vector3d(c, sn, th.x * sn - th.y * c);
    }
    EXPECT_LE(scales.Force(from_commands - Eigen::Vector3d(produced[0], produced[1], produced[2])), kForceTolerance);
    if (st != AllocStatus::kOk) continue;
    ++ok;
    EXPECT_LE(scales.Force(Eigen::Vector3d(produced[0], produced[1], produced[2]) - tau), kForceTolerance)
        << "tau = " << tau.transpose();
  }
  EXPECT_GT(ok, 500);
}

INSTANTIATE_TEST_SUITE_P(Scales, FixedCorners, ::testing::Values(1.0, 1e-3, 1e5),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return std::string(p.param == 1.0 ? "unit" : p.param < 1.0 ? "milli" : "e5");
                         });

// Small demands, where a DP vessel lives: one-way units make the optimum a cone through tau = 0
// with a kink in every direction, which a box table's cells around 0 blend badly (measured: mean
// sub-optimality 0.39 at 0.1 % of the box with 0 as a node, 29 at 1 % without). The default grid of
// a limited layout, capacity shells, is linear in the demand's size below its first shell: the
// sub-optimality against the reference optimum stays that of the shells at every magnitude.
TEST(FixedCorners, CapacityShellsKeepSmallDemandsNearTheReferenceOptimum) {
  std::string yaml = kMilliAmpere;
  yaml.erase(yaml.find("grid:"));  // no grid: capacity shells
  const Layout layout = ParseLayout(yaml, "fixed-corners.yaml");
  const Table t = Build(layout);
  ASSERT_TRUE(t.is_shells());
  TableCheck check;
  const TableView view = TableView::Create(t.Data(), &check);
  ASSERT_TRUE(view.valid()) << ToString(check.error);
  Allocator alloc(view);
  const Scales scales = ScalesOf(t);
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double m : {0.3, 0.01, 1e-4}) {
    SCOPED_TRACE(m);
    std::vector<double> sub;
    while (sub.size() < 2000) {
      const Eigen::Vector3d tau = m * Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(scales.force);
      const Reference ref = Solve(layout, tau);
      if (!ref.feasible) continue;
      ThrusterCommand cmd[kMaxThrusters];
      if (alloc.Allocate(tau.data(), cmd) != AllocStatus::kOk) continue;
      double j = 0.0;
      for (int i = 0; i < 4; ++i) j += cmd[i].thrust * cmd[i].thrust;
      const double j_opt = ref.thrust.squaredNorm();
      ASSERT_GE(j, j_opt * (1.0 - 1e-9)) << "better than the optimum: the reference or the force is wrong";
      sub.push_back((j - j_opt) / j_opt);
    }
    std::sort(sub.begin(), sub.end());
    EXPECT_LE(sub[sub.size() * 99 / 100], 0.1) << "p99";  // measured 0.038 at every magnitude
    EXPECT_LE(sub.back(), 0.15) << "max";                 // measured 0.06
  }
}

// The runtime refuses a fixed unit with a reverse rating (a tunnel's data under a fixed code).
TEST(FixedRuntime, ATableViewRefusesAReverseRatingOnAFixedUnit) {
  const Table t = Build(ParseLayout(kMilliAmpere, "fixed-corners.yaml"));
  Table bad = t;
  bad.max_reverse_thrust[1] = 0.1;
  TableCheck check;
  EXPECT_FALSE(TableView::Create(bad.Data(), &check).valid());
  EXPECT_EQ(check.error, TableError::kReverseThrust);
  Table no_limit = t;
  no_limit.max_thrust[2] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(TableView::Create(no_limit.Data(), &check).valid());
  EXPECT_EQ(check.error, TableError::kThrusterType);
}

// The layout's rules for the new type, and the unit-slip rule that points to it.
TEST(FixedLayout, KeysAreValidatedAndAVanishingReverseRatingSuggestsTheType) {
  const auto error = [](const std::string& unit) {
    const std::string yaml = "name: f\nthrusters:\n  - " + unit +
                             "\n  - {name: b, type: tunnel, x: 1, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, "
                             "max_thrust: 1}\n  - {name: c, type: tunnel, x: -1, y: 0, mount_angle_deg: 90, "
                             "thrust_coefficient: 1, max_thrust: 1}\ngrid: {X: {points: 5}, Y: {points: 5}, N: {points: 5}}\n";
    try {
      ParseLayout(yaml, "f.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string base = "{name: a, type: fixed, x: 0, y: 0, mount_angle_deg: 0, thrust_coefficient: 1";
  EXPECT_EQ(error(base + ", max_thrust: 1}"), "");
  EXPECT_NE(error(base + ", max_thrust: 1, max_reverse_thrust: 0.5}").find("f.yaml:3: thrusters[0].max_reverse_thrust = 0.5: a fixed unit does not reverse"),
            std::string::npos)
      << error(base + ", max_thrust: 1, max_reverse_thrust: 0.5}");
  EXPECT_NE(error(base + ", max_thrust: 1, forbidden_zones: [{from_deg: 10, to_deg: 20}]}").find(
                "thrusters[0].forbidden_zones: applies to types azimuth and azimuth-360 only (a fixed unit's axis"),
            std::string::npos);
  EXPECT_NE(error(base + ", max_thrust: 1, max_swing_deg: 30}").find("a fixed unit does not swing"), std::string::npos);
  EXPECT_NE(error(base + "}").find("type fixed needs max_thrust"), std::string::npos) << error(base + "}");

  Layout weak = ParseLayout(kMilliAmpere, "fixed-corners.yaml");
  const std::vector<LayoutWarning> none = FindLayoutWarnings(weak);
  EXPECT_TRUE(std::none_of(none.begin(), none.end(),
                           [](const LayoutWarning& w) { return w.kind == LayoutWarningKind::kReverseRating; }));
  weak.thrusters[0].type = ThrusterType::kTunnel;
  weak.thrusters[0].max_reverse_thrust = 5e-7 * weak.thrusters[0].max_thrust;
  const std::vector<LayoutWarning> found = FindLayoutWarnings(weak);
  const auto it = std::find_if(found.begin(), found.end(),
                               [](const LayoutWarning& w) { return w.kind == LayoutWarningKind::kReverseRating; });
  ASSERT_NE(it, found.end());
  EXPECT_EQ(it->units, std::vector<int>{0});
  EXPECT_NE(it->Text().find("A unit that does not reverse is type fixed"), std::string::npos) << it->Text();
  weak.thrusters[0].max_reverse_thrust = 2e-6 * weak.thrusters[0].max_thrust;
  const std::vector<LayoutWarning> above = FindLayoutWarnings(weak);
  EXPECT_TRUE(std::none_of(above.begin(), above.end(),
                           [](const LayoutWarning& w) { return w.kind == LayoutWarningKind::kReverseRating; }));
}

}  // namespace
}  // namespace thrustlut
