// Layouts whose allocation is uniquely determined (issue 33): after the tunnels' fixed rows A~ is
// square and invertible, so the null space is {0}, V2 is empty and T~ = A~^-1 tau. One 360-degree
// stern azimuth with a bow tunnel (the usual small boat), three tunnels, and a 90-degree azimuth
// with a tunnel generate, write, load and pass every check item, in three force scales, and every
// `ok` command reproduces tau. Also: a tunnel whose reverse rating is a tiny fraction of its
// forward one passes the check the generator's certificate passed (one thrust scale for both), a
// layout of rank < 3 names the degree of freedom it lacks, and the exact QP's entry points answer a
// problem without a free variable from the particular solution alone.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "test_util.hpp"
#include "thrustlut/allocation_model.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/qp.hpp"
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

// The exact QP of a null space {0}: c is the empty vector and B c - d = -d, so every entry point
// answers from the particular solution T~ = A~^-1 tau: certified with no active row when it meets
// every row, infeasible (or not certified) when it does not; no row is ever active, since any row is
// dependent. (The general paths would take rows of B, which has no columns.)
TEST(DegenerateTunnels, ExactQpWithoutAFreeVariableAnswersFromTheParticularSolution) {
  const AllocationModel model(ParseLayout(kCases[0].yaml, "az_tunnel.yaml"));
  ASSERT_EQ(model.null_dim(), 0);
  // At N = 0 the tunnel (x = 20) gives half of the sway and the azimuth (x = -20) the other half:
  // within the tunnel's 1000, on it (its row touches), beyond it.
  const struct {
    double sway;
    bool feasible;
  } kDemands[] = {{1000.0, true}, {2000.0, true}, {3000.0, false}};
  for (const auto& demand : kDemands) {
    SCOPED_TRACE(demand.sway);
    const qp::Problem p(model, Eigen::Vector3d(100.0, demand.sway, 0.0));
    ASSERT_EQ(p.vars(), 0);
    const double violation = std::fmax(0.0, (-p.d).maxCoeff());
    ASSERT_EQ(violation <= qp::Tolerance::kPrimal * p.scale, demand.feasible) << violation;
    const qp::VarVector none = qp::VarVector::Zero(0);
    const qp::RowVector ones = qp::RowVector::Ones(p.rows());

    const qp::Outcome exact = demand.feasible ? qp::Outcome::kOptimal : qp::Outcome::kInfeasible;
    const qp::Result dual = qp::SolveDual(p);
    EXPECT_EQ(dual.outcome, exact);
    EXPECT_EQ(dual.c.size(), 0);
    EXPECT_TRUE(dual.active.empty());
    EXPECT_EQ(qp::Polish(p, none, nullptr).outcome, exact);
    EXPECT_EQ(qp::Polish(p, none, &ones).outcome, exact);
    EXPECT_TRUE(qp::ActiveSetOf(p, none, nullptr).empty());
    EXPECT_TRUE(qp::ActiveSetOf(p, none, &ones).empty());

    // A guess of rows (a saturation LP's tight rows) leaves the empty set, the only one to certify.
    const qp::Result guessed = qp::SolveFromActiveSet(p, qp::ActiveSet::FromMask(0x7), 4);
    EXPECT_EQ(guessed.outcome, demand.feasible ? qp::Outcome::kOptimal : qp::Outcome::kFailed);
    EXPECT_TRUE(guessed.active.empty());
    EXPECT_EQ(guessed.certificate.max_violation, violation);
    EXPECT_EQ(qp::Certify(p, none, qp::ActiveSet()).ok, demand.feasible);
    EXPECT_FALSE(qp::Certify(p, none, qp::ActiveSet::FromMask(1)).full_rank);

    qp::ActiveSet carrying = qp::ActiveSet::FromMask(1);
    const qp::Certificate degenerate = qp::CertifyDegenerate(p, none, &carrying);
    EXPECT_EQ(degenerate.ok, demand.feasible);
    EXPECT_EQ(degenerate.max_violation, violation);
    EXPECT_EQ(degenerate.stationarity, 0.0);
    EXPECT_EQ(degenerate.min_multiplier, 0.0);
    EXPECT_TRUE(carrying.empty());

    double least = -1.0;
    EXPECT_EQ(qp::LeastViolation(p, &least).size(), 0);
    EXPECT_EQ(least, violation);
  }
}

}  // namespace
}  // namespace thrustlut
