// The power objective (issue 12): every node KKT-certified (relative residual <= 1e-10), never more
// power than the quadratic optimum, Ipopt and NLopt agree on a seeded sample, and a power table is
// exact in force and checks out.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <string>

#include "fixtures.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/power.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_check.hpp"

namespace thrustlut {
namespace {

constexpr std::uint64_t kSeed = 20261218;
/// Ipopt (polished) and NLopt SLSQP (unpolished) agree on T~ within this, relative to |T~|.
constexpr double kSolverAgreement = 1e-6;

Layout PowerLayout(const char* yaml, const std::string& extra = "") {
  return ParseLayout(std::string(yaml) + extra + "objective: power\n", "power.yaml");
}

struct Case {
  const char* name;
  Layout layout;
};

std::vector<Case> Cases() {
  std::string limited = test::kPaperYaml;
  for (size_t at = limited.find("thrust_coefficient: 10}"); at != std::string::npos;
       at = limited.find("thrust_coefficient: 10}", at + 30)) {
    limited.replace(at, 23, "thrust_coefficient: 10, max_thrust: 0.5}");
  }
  return {{"paper", PowerLayout(test::kPaperYaml)}, {"quad", PowerLayout(test::kQuadYaml)},
          {"paper-limited", PowerLayout(limited.c_str())}};
}

TEST(GenPower, NodesCertifiedAndNeverMorePowerThanQuadratic) {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Case& c : Cases()) {
    const AllocationModel model(c.layout);
    Layout quadratic = c.layout;
    quadratic.objective = Objective{};
    const AllocationModel qmodel(quadratic);
    NodeSolver solver(model, SolverKind::kIpopt, c.layout.saturation);
    NodeSolver qsolver(qmodel, SolverKind::kActiveSet, c.layout.saturation);
    double worst_kkt = 0.0, mean_saving = 0.0, best_saving = 0.0;
    int count = 0;
    for (int s = 0; s < 200; ++s) {
      const Eigen::Vector3d tau(u(rng), u(rng), u(rng));
      const NodeSolution sol = solver.Solve(tau);
      if (sol.status == NodeStatus::kInfeasible) continue;
      const power::Problem pp(model, sol.target);
      const power::Certificate cert = power::Certify(pp, sol.c, sol.active);
      EXPECT_TRUE(cert.ok) << c.name << " tau " << tau.transpose() << " stationarity " << cert.stationarity
                           << " violation " << cert.max_violation << " multiplier " << cert.min_multiplier;
      worst_kkt = std::max(worst_kkt, cert.stationarity);
      // The quadratic optimum at the same target is feasible for the power problem: never better.
      const NodeSolution q = qsolver.Solve(tau);
      ASSERT_EQ(q.status, sol.status);
      const double p_quad = model.Objective(qmodel.Thrust(q.target, Eigen::VectorXd(q.c)));
      const double p_pow = model.Objective(model.Thrust(sol.target, Eigen::VectorXd(sol.c)));
      EXPECT_LE(p_pow, p_quad * (1.0 + 1e-12)) << c.name << " tau " << tau.transpose();
      const double saving = p_quad > 0.0 ? 1.0 - p_pow / p_quad : 0.0;
      mean_saving += saving;
      best_saving = std::max(best_saving, saving);
      ++count;
    }
    ASSERT_GT(count, 0);
    std::printf("%s: worst KKT residual %.2g (relative), node power vs quadratic: mean -%.2f %%, best -%.2f %%\n",
                c.name, worst_kkt, 100.0 * mean_saving / count, 100.0 * best_saving);
    EXPECT_LE(worst_kkt, power::Tolerance::kStationarity);
  }
}

TEST(GenPower, IpoptAndNloptAgree) {
  std::mt19937_64 rng(kSeed + 1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Case& c : Cases()) {
    Layout quadratic = c.layout;
    quadratic.objective = Objective{};
    const AllocationModel model(c.layout), qmodel(quadratic);
    NodeSolver qsolver(qmodel, SolverKind::kActiveSet, c.layout.saturation);
    double worst = 0.0;
    for (int s = 0; s < 50; ++s) {
      const Eigen::Vector3d tau(u(rng), u(rng), u(rng));
      const NodeSolution q = qsolver.Solve(tau);
      if (q.status != NodeStatus::kOptimal) continue;
      const power::Problem pp(model, tau);
      const power::Result ipopt = power::SolveIpopt(pp, q.c);
      ASSERT_EQ(ipopt.outcome, qp::Outcome::kOptimal) << c.name << " tau " << tau.transpose();
      const qp::VarVector nlopt = power::SolveNlopt(pp, q.c);
      const Eigen::VectorXd a = pp.Thrust(ipopt.c), b = pp.Thrust(nlopt);
      worst = std::max(worst, (a - b).cwiseAbs().maxCoeff() / a.cwiseAbs().maxCoeff());
    }
    std::printf("%s: Ipopt vs NLopt, worst |T~ difference| / |T~| = %.2g\n", c.name, worst);
    EXPECT_LE(worst, kSolverAgreement) << c.name;
  }
}

TEST(GenPower, TableChecksAndIsExactInForce) {
  Layout layout = PowerLayout(test::kPaperYaml);
  for (GridAxis* ax : {&layout.grid.X, &layout.grid.Y, &layout.grid.N}) ax->points = 9;
  BuildOptions options;
  options.jobs = 1;
  const Table t = BuildTable(layout, options, nullptr);
  const CheckReport report = CheckTable(t, 50, kSeed);
  for (const CheckItem& item : report.items) EXPECT_TRUE(item.pass) << item.name << ": " << item.value;
  const TableView view = TableView::Create(t.Data());
  ASSERT_TRUE(view.valid());
  Allocator a(view);
  std::mt19937_64 rng(kSeed + 2);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int s = 0; s < 1000; ++s) {
    const double tau[3] = {u(rng), u(rng), u(rng)};
    ThrusterCommand cmd[kMaxThrusters];
    double produced[3];
    const AllocStatus st = a.Allocate(tau, cmd, produced);
    ASSERT_TRUE(st == AllocStatus::kOk || st == AllocStatus::kScaled);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(produced[k], tau[k], 1e-12 * 6.0);
  }
}

}  // namespace
}  // namespace thrustlut
