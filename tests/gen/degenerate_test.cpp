// Layouts whose allocation is uniquely determined (issue 33): after the tunnels' fixed rows A~ is
// square and invertible, so the null space is {0}, V2 is empty and T~ = A~^-1 tau. One 360-degree
// stern azimuth with a bow tunnel (the usual small boat), three tunnels, and a 90-degree azimuth
// with a tunnel generate, write, load and pass every check item, in three force scales, and every
// `ok` command reproduces tau. Also: a tunnel whose reverse rating is a tiny fraction of its
// forward one passes the check the generator's certificate passed (one thrust scale for both), and
// a layout of rank < 3 names the degree of freedom it lacks.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "test_util.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/scales.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

constexpr unsigned kSeed = 33;
// An `ok` command's force against tau, in units of the axes' scales: round-off of T~ = A~^-1 tau.
constexpr double kForceTolerance = 1e-12;

struct Case {
  const char* name;
  const char* yaml;
  // A box inside the attainable set (its lower X end just below 0 where the set has no X < 0), for
  // the exactness part: the issue's 5-point boxes span the attainable set's bounding box, whose
  // cells all touch saturated nodes when the set is a thin slab.
  double inner_min[3];
  double inner_max[3];
};

const Case kCases[] = {
    {"az_tunnel", R"(
name: az-tunnel
thrusters:
  - {name: az, type: azimuth-360, x: -20, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, max_thrust: 10000}
  - {name: tt, type: tunnel, x: 20, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 1000}
grid: {X: {points: 5}, Y: {points: 5}, N: {points: 5}}
)",
     {-5000, -500, -10000},
     {5000, 500, 10000}},
    {"three_tunnels", R"(
name: three-tunnels
thrusters:
  - {name: bow, type: tunnel, x: 20, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 1000}
  - {name: stern, type: tunnel, x: -20, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 1000}
  - {name: surge, type: tunnel, x: 0, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, max_thrust: 5000, max_reverse_thrust: 3000}
grid: {X: {points: 5}, Y: {points: 5}, N: {points: 5}}
)",
     {-3000, -1000, -20000},
     {5000, 1000, 20000}},
    {"az90_tunnel", R"(
name: az90-tunnel
thrusters:
  - {name: az, type: azimuth, x: -20, y: 0, mount_angle_deg: 0, max_swing_deg: 90, thrust_coefficient: 1, max_thrust: 10000}
  - {name: tt, type: tunnel, x: 20, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 1000}
grid: {X: {points: 5}, Y: {points: 5}, N: {points: 5}}
)",
     {-100, -500, -10000},
     {5000, 500, 10000}},
};

Layout Scaled(Layout layout, double force) {
  for (Thruster& t : layout.thrusters) {
    t.max_thrust *= force;
    t.max_reverse_thrust *= force;
  }
  return layout;
}

std::string Exact(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

Table Build(const Layout& layout) {
  BuildOptions options;
  options.solver = SolverKind::kActiveSet;
  options.jobs = 1;
  options.allow_infeasible = true;  // the 90-degree azimuth cannot push astern: its X < 0 nodes
  BuildStats stats;
  return BuildTable(layout, options, &stats);
}

class Degenerate : public ::testing::TestWithParam<std::tuple<Case, double>> {};

TEST_P(Degenerate, GeneratesWritesLoadsChecksAndReproducesTau) {
  const Case& c = std::get<0>(GetParam());
  const double force = std::get<1>(GetParam());
  const Layout layout = Scaled(ParseLayout(c.yaml, std::string(c.name) + ".yaml"), force);
  const Table built = Build(layout);
  ASSERT_EQ(built.null_dim(), 0);
  EXPECT_EQ(built.V2.cols(), 0);
  test::TempDir dir;
  WriteTable(built, dir / "t.h5");
  const Table t = LoadTable(dir / "t.h5");
  EXPECT_EQ(t.null_dim(), 0);
  const CheckReport rep = CheckTable(t, 50, kSeed);
  EXPECT_TRUE(rep.pass()) << rep.ToText();

  // Exactness on a box inside the attainable set.
  Layout inner = layout;
  GridAxis* axes[3] = {&inner.grid.X, &inner.grid.Y, &inner.grid.N};
  for (int a = 0; a < 3; ++a) {
    axes[a]->automatic = false;
    axes[a]->min = c.inner_min[a] * force;
    axes[a]->max = c.inner_max[a] * force;
  }
  const Table exact = Build(inner);
  EXPECT_TRUE(CheckTable(exact, 50, kSeed).pass());
  TableCheck check;
  const TableView view = TableView::Create(exact.Data(), &check);
  ASSERT_TRUE(view.valid()) << ToString(check.error);
  Allocator alloc(view);
  const Scales scales = ScalesOf(exact);
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int ok = 0;
  for (int s = 0; s < 2000; ++s) {
    // Magnitudes from 0.1 % to the whole box.
    const double m = std::pow(10.0, -3.0 + 3.0 * (u(rng) + 1.0) / 2.0);
    const Eigen::Vector3d tau = m * Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(scales.force);
    ThrusterCommand cmd[kMaxThrusters];
    double produced[3];
    const AllocStatus st = alloc.Allocate(tau.data(), cmd, produced);
    if (st != AllocStatus::kOk) continue;
    ++ok;
    EXPECT_LE(scales.Force(Eigen::Vector3d(produced[0], produced[1], produced[2]) - tau), kForceTolerance)
        << "tau = " << tau.transpose();
  }
  EXPECT_GT(ok, 50) << "the fixture must have an attainable interior";  // az90: X < 0 cells are infeasible
}

INSTANTIATE_TEST_SUITE_P(NullSpaceZero, Degenerate,
                         ::testing::Combine(::testing::ValuesIn(kCases), ::testing::Values(1.0, 1e-3, 1e5)),
                         [](const ::testing::TestParamInfo<std::tuple<Case, double>>& param) {
                           const double f = std::get<1>(param.param);
                           return std::string(std::get<0>(param.param).name) +
                                  (f == 1.0 ? "" : f < 1.0 ? "_milli" : "_1e5");
                         });

// A tunnel's reverse rating from 1e-9 to 1 of its forward one: every table the generator certifies
// passes the check (both measure a tunnel's range on the node's thrust scale).
TEST(DegenerateTunnels, ReverseRatingSweepPassesTheCheck) {
  for (double reverse : {1e-9, 1e-6, 1e-3, 1e-1, 1.0}) {
    SCOPED_TRACE(reverse);
    const std::string yaml = R"(
name: weak-reverse
thrusters:
  - {name: aft-port, x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 75, thrust_coefficient: 8, max_thrust: 1}
  - {name: aft-starboard, x: -1.0, y: 0.5, mount_angle_deg: 135, max_swing_deg: 75, thrust_coefficient: 8, max_thrust: 1}
  - {name: bow, type: tunnel, x: 1.0, y: 0, mount_angle_deg: 90, thrust_coefficient: 5, max_thrust: 1, max_reverse_thrust: )" +
                             Exact(reverse) + R"(}
grid: {X: {points: 7}, Y: {points: 7}, N: {points: 7}}
)";
    const Table t = Build(ParseLayout(yaml, "weak-reverse.yaml"));
    const CheckReport rep = CheckTable(t, 30, kSeed);
    EXPECT_TRUE(rep.pass()) << rep.ToText();
  }
}

// Rank below 3 stays an error, and it names what is lost.
TEST(DegenerateTunnels, RankBelowThreeNamesTheLostDegreeOfFreedom) {
  const Layout l = ParseLayout(R"(
name: rank2
thrusters:
  - {name: bow, type: tunnel, x: 20, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 1000}
  - {name: stern, type: tunnel, x: -20, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 1000}
grid: {X: {points: 5}, Y: {points: 5}, N: {points: 5}}
)",
                               "rank2.yaml");
  try {
    const AllocationModel model(l);
    ADD_FAILURE() << "rank 2 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot produce surge"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rank2.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace thrustlut
