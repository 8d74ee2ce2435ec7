// The node solve (issue 2 §3): Ipopt, NLopt and the exact active-set method, polish and
// continuation, certified by the test's own KKT computation (fixtures.hpp, from the reference A~
// and G, in T~-space) and by a brute-force oracle that enumerates every active set.
#include <gtest/gtest.h>

#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/qp.hpp"

namespace thrustlut {
namespace {

using test::Matrix;
using test::Vector;

// The acceptance tolerances (issue 2 §3), relative to max(1, |tau|):
constexpr double kPrimal = 1e-12;        // primal violation and complementarity
constexpr double kStationarity = 1e-10;  // stationarity residual
constexpr double kMultiplier = 1e-12;    // how far below 0 a multiplier may be (degenerate rows carry +-1e-17)
// Exact answers from different paths (KKT systems of one active set solved by different
// factorisations) agree to round-off; issue 2 asks for 1e-12 in T~.
constexpr double kAgreement = 1e-12;
// The oracle's SVD solves and the generator's QR solves of the same system: round-off times the
// condition of [A~; G_W] (below 1e2 for these layouts).
constexpr double kOracleAgreement = 1e-12;
// The seeded sample: 200 random tau per layout and solver (issue 2 tests ask for >= 200).
constexpr std::uint64_t kSeed = 20240613;
constexpr int kRandomSamples = 200;
// A recorded |c|^2 or violation recomputed from the same c: a few roundings per term.
constexpr double kRecomputed = 1e-15;
// Comparisons of the elastic objective at nearby points: relative round-off of a sum of squares.
constexpr double kElasticRoundoff = 1e-12;

double Scale(const Eigen::Vector3d& tau) { return std::fmax(1.0, tau.norm()); }

// Uniform in [lo, hi) from the top 53 bits: the same numbers on every platform (std's
// distributions are implementation-defined).
double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// The sample: random tau in [-2, 2]^3 (inside and beyond the table box), random directions with
/// |tau| up to 100, and the degenerate points a table hits exactly (0, axes, the nodes of a 5^3
/// grid on [-1, 1]^3, where several half-planes are tight at once).
std::vector<Eigen::Vector3d> Sample(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::Vector3d> taus;
  for (int k = 0; k < kRandomSamples; ++k) {
    Eigen::Vector3d t(Uniform(rng, -2, 2), Uniform(rng, -2, 2), Uniform(rng, -2, 2));
    if (k % 4 == 3) t *= std::pow(10.0, Uniform(rng, 0.0, 1.7));
    taus.push_back(t);
  }
  for (double x : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    for (double y : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
      for (double n : {-1.0, -0.5, 0.0, 0.5, 1.0}) taus.emplace_back(x, y, n);
    }
  }
  return taus;
}

std::string Text(const Eigen::Vector3d& tau) {
  std::ostringstream s;
  s.precision(17);
  s << "tau = (" << tau(0) << ", " << tau(1) << ", " << tau(2) << ")";
  return s.str();
}

std::vector<int> ActiveGRows(const AllocationModel& model, qp::ActiveSet active) {
  std::vector<int> rows;
  for (int r = 0; r < model.rows(); ++r) {
    if (active.Has(r)) rows.push_back(model.g_row(r));
  }
  return rows;
}

Vector ThrustOf(const AllocationModel& model, const Eigen::Vector3d& tau, const NodeSolution& s) {
  return Matrix(model.P()) * tau + Matrix(model.V2()) * Vector(s.c);
}

/// Checks one optimal node against the reference certificate and the oracle; true when all hold.
void ExpectCertifiedOptimum(const Layout& layout, const AllocationModel& model, const Eigen::Vector3d& tau,
                            const NodeSolution& s) {
  const Matrix A = test::ReferenceA(layout);
  const Matrix G = test::ReferenceG(layout);
  const double scale = Scale(tau);
  ASSERT_EQ(s.status, NodeStatus::kOptimal) << Text(tau);
  ASSERT_EQ(s.c.size(), model.null_dim());
  const Vector T = ThrustOf(model, tau, s);
  const test::ReferenceCertificate cert = test::Certify(A, G, tau, T, ActiveGRows(model, s.active));
  EXPECT_LE(cert.force_error, kPrimal * scale) << Text(tau);
  EXPECT_LE(cert.max_violation, kPrimal * scale) << Text(tau);
  EXPECT_LE(cert.complementarity, kPrimal * scale) << Text(tau);
  EXPECT_LE(cert.stationarity, kStationarity * scale) << Text(tau) << " active " << s.active;
  EXPECT_GE(cert.min_multiplier, -kMultiplier * scale) << Text(tau) << " active " << s.active;
  // The record stored with the node.
  EXPECT_NEAR(s.objective, Vector(s.c).squaredNorm(), kRecomputed * std::fmax(1.0, s.objective)) << Text(tau);
  EXPECT_LE(s.max_violation, kPrimal * scale) << Text(tau);
  EXPECT_GE(s.max_violation, 0.0);
  EXPECT_LE(s.kkt_residual, kStationarity * scale) << Text(tau);

  const test::OracleAnswer o = test::BruteForce(A, G, tau);
  ASSERT_TRUE(o.feasible) << Text(tau) << ": the oracle finds no feasible active set";
  EXPECT_LE((T - o.T).lpNorm<Eigen::Infinity>(), kOracleAgreement * scale)
      << Text(tau) << "\nsolver T~ = " << T.transpose() << "\noracle T~ = " << o.T.transpose();
}

struct SolveCase {
  test::LayoutFixture layout;
  SolverKind solver;
};

void PrintTo(const SolveCase& c, std::ostream* os) { *os << c.layout.name << " " << ToString(c.solver); }

class GenNodeSolve : public ::testing::TestWithParam<SolveCase> {
 protected:
  void SetUp() override {
    layout_ = test::ParseFixture(GetParam().layout);
    std::cout << "seed " << kSeed << "\n";
    RecordProperty("seed", std::to_string(kSeed));
  }
  Layout layout_;
};

TEST_P(GenNodeSolve, EverySampledNodeIsCertifiedAndMatchesTheOracle) {
  const AllocationModel model(layout_);
  NodeSolver solver(model, GetParam().solver);
  for (const Eigen::Vector3d& tau : Sample(kSeed)) {
    const NodeSolution s = solver.Solve(tau);
    ExpectCertifiedOptimum(layout_, model, tau, s);
    if (GetParam().solver != SolverKind::kActiveSet) {
      EXPECT_NE(s.path, NodePath::kContinuation);
    }
    if (HasFatalFailure() || testing::Test::HasFailure()) {
      ADD_FAILURE() << "stopping at the first failing " << Text(tau) << " (seed " << kSeed << ")";
      return;
    }
  }
}

TEST_P(GenNodeSolve, ContinuationFromANeighbourAgreesWithASolveFromScratch) {
  const AllocationModel model(layout_);
  NodeSolver solver(model, GetParam().solver);
  NodeSolver exact(model, SolverKind::kActiveSet);
  std::mt19937_64 rng(kSeed + 1);
  int by_continuation = 0;
  int count = 0;
  for (const Eigen::Vector3d& tau : Sample(kSeed)) {
    // A neighbour at about a grid step of the 33^3 table, as the sweep of table_builder sees it.
    const Eigen::Vector3d step(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1));
    const Eigen::Vector3d neighbour = tau + 0.0625 * step;
    const NodeSolution near = exact.Solve(neighbour);
    const NodeSolution warm = solver.SolveWarm(tau, &near.active, 1);
    // From scratch by the exact method (Ipopt and NLopt against it: GenNodeSolveAgreement).
    const NodeSolution cold = exact.Solve(tau);
    ExpectCertifiedOptimum(layout_, model, tau, warm);
    const double diff = (ThrustOf(model, tau, warm) - ThrustOf(model, tau, cold)).lpNorm<Eigen::Infinity>();
    EXPECT_LE(diff, kAgreement * Scale(tau)) << Text(tau) << " path " << ToString(warm.path);
    by_continuation += warm.path == NodePath::kContinuation ? 1 : 0;
    ++count;
    if (testing::Test::HasFailure()) return;
  }
  std::cout << by_continuation << " of " << count << " nodes certified by continuation\n";
  // Most neighbours share the active set or are a few fixes away; if continuation never
  // certified, the table sweep would silently run every node through the solver.
  EXPECT_GE(by_continuation, count / 2);
}

TEST_P(GenNodeSolve, WarmStartWithUselessGuessesStillGivesTheOptimum) {
  const AllocationModel model(layout_);
  NodeSolver solver(model, GetParam().solver);
  const qp::ActiveSet guesses[3] = {qp::ActiveSet::FromMask(~0ull), qp::ActiveSet::FromMask(0x5u), qp::ActiveSet()};
  for (const Eigen::Vector3d& tau : {Eigen::Vector3d(0.9, -0.3, 0.4), Eigen::Vector3d(-1.7, 0.2, -0.6),
                                     Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.0, 1.0, 0.0)}) {
    ExpectCertifiedOptimum(layout_, model, tau, solver.SolveWarm(tau, guesses, 3));
    ExpectCertifiedOptimum(layout_, model, tau, solver.SolveWarm(tau, guesses, 0));
  }
}

TEST_P(GenNodeSolve, SolutionIsHomogeneousInTau) {
  // docs/allocation.md#facts, fact 2: with angle constraints only, c*(alpha tau) = alpha c*(tau), alpha >= 0.
  const AllocationModel model(layout_);
  NodeSolver solver(model, GetParam().solver);
  const Eigen::Vector3d tau(0.7, -0.4, 0.25);
  const Vector c1 = solver.Solve(tau).c;
  for (double alpha : {1e-3, 0.5, 3.0, 40.0}) {
    const Vector ca = solver.Solve(alpha * tau).c;
    EXPECT_LE((ca - alpha * c1).lpNorm<Eigen::Infinity>(), kAgreement * std::fmax(1.0, alpha)) << "alpha " << alpha;
  }
}

std::vector<SolveCase> AllCases() {
  std::vector<SolveCase> v;
  for (const auto& l : {test::kPaper, test::kQuad}) {
    for (SolverKind k : {SolverKind::kIpopt, SolverKind::kNlopt, SolverKind::kActiveSet}) v.push_back({l, k});
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(LayoutsAndSolvers, GenNodeSolve, ::testing::ValuesIn(AllCases()), [](const auto& p) {
  return std::string(p.param.layout.name) + "_" + ToString(p.param.solver);
});

// ------------------------------------------------------------------ all solvers against each other

class GenNodeSolveAgreement : public ::testing::TestWithParam<test::LayoutFixture> {};

TEST_P(GenNodeSolveAgreement, IpoptNloptActiveSetAndContinuationAgreeInThrust) {
  std::cout << "seed " << kSeed << "\n";
  const Layout layout = test::ParseFixture(GetParam());
  const AllocationModel model(layout);
  NodeSolver ipopt(model, SolverKind::kIpopt);
  NodeSolver nlopt(model, SolverKind::kNlopt);
  NodeSolver exact(model, SolverKind::kActiveSet);
  std::mt19937_64 rng(kSeed + 2);
  double worst = 0.0;
  for (const Eigen::Vector3d& tau : Sample(kSeed)) {
    const Eigen::Vector3d neighbour =
        tau + 0.0625 * Eigen::Vector3d(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1));
    const qp::ActiveSet guess = exact.Solve(neighbour).active;
    const NodeSolution s[4] = {ipopt.Solve(tau), nlopt.Solve(tau), exact.Solve(tau), exact.SolveWarm(tau, &guess, 1)};
    const char* names[4] = {"ipopt", "nlopt", "activeset", "continuation"};
    for (int a = 0; a < 4; ++a) {
      ASSERT_EQ(s[a].status, NodeStatus::kOptimal) << names[a] << " " << Text(tau);
      for (int b = a + 1; b < 4; ++b) {
        const double d = (ThrustOf(model, tau, s[a]) - ThrustOf(model, tau, s[b])).lpNorm<Eigen::Infinity>();
        worst = std::fmax(worst, d / Scale(tau));
        EXPECT_LE(d, kAgreement * Scale(tau)) << names[a] << " vs " << names[b] << " at " << Text(tau);
      }
    }
  }
  std::cout << "worst relative T~ difference " << worst << "\n";
}

INSTANTIATE_TEST_SUITE_P(Layouts, GenNodeSolveAgreement, ::testing::Values(test::kPaper, test::kQuad),
                         [](const auto& p) { return std::string(p.param.name); });

// ------------------------------------------------------------ a sector just short of 90 degrees

// Disabled: a known limitation, reported to the lead with this suite. For theta_bar within ~1e-4
// deg of 90 the two half-planes of a thruster nearly coincide (cos theta_bar < ~2e-6). Dropping one
// of them moves the optimum by ~0.15 cos(theta_bar) in T~ but breaks the dropped row by only
// ~0.3 cos^2(theta_bar) < 1e-12, so that wrong point passes the certificate. At tau =
// (-1, 0, 0) the layout is mirror-symmetric, so the true optimum is symmetric (bow idle); Ipopt's
// polish, the dual method and continuation return one of the two mirror-image wrong points
// instead (1.7e-7 apart for 89.9999 deg), and `thrustlut check` fails the continuation table for
// 89.99999 ... 89.99999999 deg.
// Just short of 90 deg the two half-planes of a sector nearly coincide: a wrong point violates the
// dropped one by ~cos^2 (below the certificate's 1e-12 at 89.9999 deg) while the optimum moves by
// ~cos, and a thruster idle at the apex makes the KKT system ill-conditioned (~1/cos). Layout
// validation therefore refuses (89.99, 90); at 89.99 deg answers still agree to 1e-12.
TEST(GenNodeSolveNearNinety, SectorsJustShortOfNinetyDegreesAreRefused) {
  for (const char* swing : {"89.999", "89.9999", "89.99999999", "89.995"}) {
    std::string yaml = test::kPaperYaml;
    const std::string bow = "max_swing_deg: 90,";
    yaml.replace(yaml.find(bow), bow.size(), std::string("max_swing_deg: ") + swing + ",");
    try {
      ParseLayout(yaml, "near-ninety.yaml");
      ADD_FAILURE() << swing << " deg was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("max_swing_deg = " + std::string(swing)), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("at most 89.99"), std::string::npos) << e.what();
    }
  }
}

TEST(GenNodeSolveNearNinety, AtTheSmallestAllowedGapTheSymmetricOptimumIsFound) {
  std::string yaml = test::kPaperYaml;
  const std::string bow = "max_swing_deg: 90,";
  yaml.replace(yaml.find(bow), bow.size(), "max_swing_deg: 89.99,");
  const Layout layout = ParseLayout(yaml, "near-ninety.yaml");
  const AllocationModel model(layout);
  const Eigen::Vector3d tau(-1.0, 0.0, 0.0);
  // The mirror y -> -y swaps the aft thrusters and maps each mounting-frame force (x, y) to
  // (x, -y); the unique optimum is its own mirror image.
  auto asymmetry = [](const Vector& T) {
    return std::fmax(std::fmax(std::fabs(T(0) - T(2)), std::fabs(T(1) + T(3))), std::fabs(T(5)));
  };
  for (SolverKind k : {SolverKind::kIpopt, SolverKind::kNlopt, SolverKind::kActiveSet}) {
    NodeSolver solver(model, k);
    const Vector T = ThrustOf(model, tau, solver.Solve(tau));
    EXPECT_LE(asymmetry(T), kAgreement) << ToString(k) << " T~ = " << T.transpose();
    for (qp::ActiveSet guess : {qp::ActiveSet::FromMask(0x18), qp::ActiveSet::FromMask(0x21)}) {
      const Vector W = ThrustOf(model, tau, solver.SolveWarm(tau, &guess, 1));
      EXPECT_LE(asymmetry(W), kAgreement)
          << ToString(k) << " warm from " << guess << ": " << W.transpose();
    }
  }
}

// ------------------------------------------------------------------------------ infeasible nodes

// Sum of squared half-plane violations plus the 1e-6 |c|^2 term LeastViolation minimises.
double ElasticObjective(const AllocationModel& model, const Eigen::Vector3d& tau, const Vector& c) {
  const Vector g = Matrix(model.B()) * c - Matrix(model.D()) * tau;
  return g.cwiseMax(0.0).squaredNorm() + 1e-6 * c.squaredNorm();
}

class GenNodeSolveInfeasible : public ::testing::TestWithParam<const char*> {};  // a solver name

TEST_P(GenNodeSolveInfeasible, StatusMatchesTheConeTestAndTheOracle) {
  std::cout << "seed " << kSeed << "\n";
  const Layout layout = ParseLayout(test::kInfeasibleYaml, "forward-only.yaml");
  const AllocationModel model(layout);
  NodeSolver solver(model, ParseSolverKind(GetParam()));
  const Matrix A = test::ReferenceA(layout);
  const Matrix G = test::ReferenceG(layout);
  std::vector<Eigen::Vector3d> taus = {{-1.0, 0.0, 0.0}, {-0.5, 0.3, -0.2}, {0.0, 1.0, 0.0}, {0.0, 0.0, -1.0},
                                       {1.0, 0.0, 0.0},  {1.0, 0.1, 0.0},   {1.0, 0.0, 0.2}};
  std::mt19937_64 rng(kSeed + 3);
  for (int k = 0; k < 50; ++k) taus.emplace_back(Uniform(rng, -2, 2), Uniform(rng, -2, 2), Uniform(rng, -2, 2));
  int infeasible = 0;
  int feasible = 0;
  for (const Eigen::Vector3d& tau : taus) {
    const bool reachable = test::ReachableByRays(layout, tau);
    const test::OracleAnswer o = test::BruteForce(A, G, tau);
    ASSERT_EQ(o.feasible, reachable) << Text(tau) << ": the two independent references disagree";
    const NodeSolution s = solver.Solve(tau);
    if (reachable) {
      ++feasible;
      ExpectCertifiedOptimum(layout, model, tau, s);
      continue;
    }
    ++infeasible;
    ASSERT_EQ(s.status, NodeStatus::kInfeasible) << Text(tau);
    EXPECT_TRUE(s.active.empty());
    ASSERT_EQ(s.c.size(), model.null_dim());
    EXPECT_TRUE(Vector(s.c).allFinite());
    const Vector T = ThrustOf(model, tau, s);
    // Infeasible means some half-plane is violated, and the record says by how much.
    const double violation = (Matrix(model.G()) * T).maxCoeff();
    EXPECT_GT(violation, 0.0) << Text(tau);
    EXPECT_NEAR(s.max_violation, violation, kRecomputed * Scale(tau)) << Text(tau);
    // The stored c minimises the (convex) elastic objective: no nearby c, nor c = 0, does better.
    const double f = ElasticObjective(model, tau, s.c);
    EXPECT_LE(f, ElasticObjective(model, tau, Vector::Zero(model.null_dim())) * (1 + kElasticRoundoff)) << Text(tau);
    for (int j = 0; j < 20; ++j) {
      Vector d(model.null_dim());
      for (int i = 0; i < d.size(); ++i) d(i) = Uniform(rng, -1e-4, 1e-4);
      EXPECT_LE(f, ElasticObjective(model, tau, Vector(s.c) + d) * (1 + kElasticRoundoff)) << Text(tau);
    }
  }
  EXPECT_GT(infeasible, 10);
  EXPECT_GT(feasible, 5);
}

INSTANTIATE_TEST_SUITE_P(Solvers, GenNodeSolveInfeasible, ::testing::Values("ipopt", "nlopt", "activeset"),
                         [](const auto& p) { return std::string(p.param); });

// ------------------------------------------------------------------- polish from inexact answers

// The answers Ipopt and SLSQP hand to the polish are off by up to ~1e-6 and may carry wrong
// active-set hints (TOOLCHAIN.md: a multiplier of -3e-5 on a row that is not really active).
TEST(GenPolish, RecoversTheExactOptimumFromPerturbedPointsAndWrongMultipliers) {
  std::cout << "seed " << kSeed << "\n";
  std::mt19937_64 rng(kSeed + 4);
  for (const auto& fixture : {test::kPaper, test::kQuad}) {
    const Layout layout = test::ParseFixture(fixture);
    const AllocationModel model(layout);
    for (const Eigen::Vector3d& tau : Sample(kSeed)) {
      const qp::Problem p(model, tau);
      const qp::Result exact = qp::SolveDual(p);
      ASSERT_EQ(exact.outcome, qp::Outcome::kOptimal) << Text(tau);
      qp::VarVector noisy = exact.c;
      for (int i = 0; i < noisy.size(); ++i) noisy(i) += Uniform(rng, -1e-6, 1e-6) * Scale(tau);
      qp::RowVector lambda(p.rows());
      for (int r = 0; r < p.rows(); ++r) lambda(r) = Uniform(rng, -1e-5, 1.0);
      const qp::RowVector* hints[2] = {nullptr, &lambda};
      for (const qp::RowVector* mult : hints) {
        const qp::Result r = qp::Polish(p, noisy, mult);
        ASSERT_EQ(r.outcome, qp::Outcome::kOptimal) << fixture.name << " " << Text(tau);
        EXPECT_TRUE(r.certificate.ok);
        const Vector dT = Matrix(model.V2()) * (Vector(r.c) - Vector(exact.c));
        EXPECT_LE(dT.lpNorm<Eigen::Infinity>(), kAgreement * Scale(tau)) << fixture.name << " " << Text(tau);
      }
    }
  }
}

TEST(GenPolish, CertifyRejectsWrongPoints) {
  const Layout layout = test::ParseFixture(test::kQuad);
  const AllocationModel model(layout);
  const Eigen::Vector3d tau(1.2, -0.4, 0.3);
  const qp::Problem p(model, tau);
  const qp::Result exact = qp::SolveDual(p);
  ASSERT_EQ(exact.outcome, qp::Outcome::kOptimal);
  ASSERT_TRUE(qp::Certify(p, exact.c, exact.active).ok);
  // c = 0 is the unconstrained minimum; if any row is active it violates (or is not stationary).
  if (!exact.active.empty()) {
    EXPECT_FALSE(qp::Certify(p, qp::VarVector::Zero(p.vars()), qp::ActiveSet()).ok);
  }
  // A point moved off the optimum along the null space by 1e-9 fails stationarity or feasibility.
  qp::VarVector moved = exact.c;
  moved(0) += 1e-9;
  EXPECT_FALSE(qp::Certify(p, moved, exact.active).ok);
  // Dropping a row with a positive multiplier makes the point non-stationary for the smaller set.
  for (int r = 0; r < p.rows(); ++r) {
    if (exact.active.Has(r)) {
      qp::ActiveSet smaller = exact.active;
      smaller.Remove(r);
      EXPECT_FALSE(qp::Certify(p, exact.c, smaller).ok) << "row " << r;
    }
  }
}

}  // namespace
}  // namespace thrustlut
