// Objectives beyond the paper's quadratic one (issue 12): the layout keys and the bias allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "fixtures.hpp"
#include "thrustlut/allocation_model.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/objective.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"
#include "test_util.hpp"

namespace thrustlut {
namespace {

using test::kPaperYaml;
using test::kQuadYaml;

// Appends top-level YAML to a fixture layout; a biased objective without thrust limits takes a
// (small) bias-shell grid instead of the fixture's box.
std::string With(const char* yaml, const std::string& extra) {
  std::string s(yaml);
  if (extra.find("biased") != std::string::npos) {
    const size_t grid = s.find("grid:\n");
    if (grid != std::string::npos) s = s.substr(0, grid);
    s += "grid: {kind: shells, face_points: 5, shells: 2}\n";
  }
  return s + extra;
}

// The message of the InputError that parsing (and, with `bias`, computing B) throws; "" if none.
std::string ErrorOf(const std::string& yaml, bool bias = false) {
  try {
    const Layout layout = ParseLayout(yaml, "layout.yaml");
    if (bias) ComputeBiasAllocation(layout);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GenObjective, DefaultIsQuadraticWithUnitWeights) {
  const Layout layout = ParseLayout(kPaperYaml, "paper.yaml");
  EXPECT_EQ(layout.objective.kind, ObjectiveKind::kQuadratic);
  EXPECT_FALSE(layout.weighted());
  for (const Thruster& t : layout.thrusters) EXPECT_EQ(t.weight, 1.0);
}

TEST(GenObjective, ParsesEveryKind) {
  EXPECT_EQ(ParseLayout(With(kPaperYaml, "objective: power\n"), "p.yaml").objective.kind, ObjectiveKind::kPower);
  EXPECT_EQ(ParseLayout(With(kPaperYaml, "objective: quadratic\n"), "p.yaml").objective.kind,
            ObjectiveKind::kQuadratic);
  const Layout biased = ParseLayout(With(kPaperYaml, "objective: {kind: biased, bias: 0.05}\n"), "p.yaml");
  EXPECT_EQ(biased.objective.kind, ObjectiveKind::kBiased);
  EXPECT_EQ(biased.objective.bias, 0.05);
  EXPECT_TRUE(biased.objective.pattern.empty());
  const Layout given =
      ParseLayout(With(kPaperYaml, "objective: {kind: biased, bias: 0.1, pattern: [1, 0, 1, 0, 1, 0]}\n"), "p.yaml");
  EXPECT_EQ(given.objective.pattern.size(), 6u);
}

TEST(GenObjective, RefusesBadObjectives) {
  struct Case {
    const char* extra;
    const char* expected;  // part of the message
  };
  const Case cases[] = {
      {"objective: cubic\n", "layout.yaml:10: objective = 'cubic': must be one of quadratic, biased, power"},
      {"objective: {kind: fastest}\n", "objective.kind = 'fastest': must be one of quadratic, biased, power"},
      {"objective: {kind: biased}\n", "objective.bias: missing required key"},
      {"objective: biased\n", "objective.bias: missing required key"},
      {"objective: {kind: biased, bias: -0.05}\n", "objective.bias = -0.05: must be finite and >= 0"},
      {"objective: {kind: biased, bias: .nan}\n", "objective.bias = .nan: must be finite"},
      {"objective: {kind: biased, bias: 0.1, pattern: [1, 0, 1]}\n",
       "objective.pattern = 3 numbers: must have 2 numbers (T~x, T~y in the mounting frame) per thruster: 6"},
      {"objective: {kind: biased, bias: 0.1, pattern: 1}\n", "objective.pattern: must be a list of numbers"},
      {"objective: {kind: power, bias: 0.1}\n", "objective.bias: applies to objective kind biased only"},
      {"objective: {kind: biased, bias: 0.1, level: 2}\n", "objective.level: unknown key"},
  };
  for (const Case& c : cases) {
    const std::string message = ErrorOf(With(kPaperYaml, c.extra));
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.extra << " gave: " << message;
  }
}

TEST(GenObjective, RefusesBadWeights) {
  std::string yaml = kPaperYaml;
  const std::string bow = "thrust_coefficient: 10}\ngrid";
  const size_t at = yaml.find(bow);
  ASSERT_NE(at, std::string::npos);
  for (const char* w : {"0", "-1", ".inf"}) {
    std::string bad = yaml;
    bad.replace(at, bow.size() - 5, std::string("thrust_coefficient: 10, weight: ") + w + "}");
    const std::string message = ErrorOf(bad);
    EXPECT_NE(message.find("thrusters[2] (\"bow\").weight"), std::string::npos) << w << ": " << message;
    EXPECT_NE(message.find("must be finite"), std::string::npos) << w << ": " << message;
  }
  std::string power = yaml;
  power.replace(at, bow.size() - 5, "thrust_coefficient: 10, weight: 2}");
  power += "objective: power\n";
  EXPECT_NE(ErrorOf(power).find("applies to objective quadratic and biased only"), std::string::npos)
      << ErrorOf(power);
  for (const char* w : {"0", "-1", ".nan"}) {
    std::string bad = yaml;
    bad.replace(at, bow.size() - 5, std::string("thrust_coefficient: 10, swing_weight: ") + w + "}");
    const std::string message = ErrorOf(bad);
    EXPECT_NE(message.find("thrusters[2] (\"bow\").swing_weight"), std::string::npos) << w << ": " << message;
    EXPECT_NE(message.find("must be finite"), std::string::npos) << w << ": " << message;
  }
  std::string swing_power = yaml;
  swing_power.replace(at, bow.size() - 5, "thrust_coefficient: 10, swing_weight: 3}");
  swing_power += "objective: power\n";
  EXPECT_NE(ErrorOf(swing_power).find(".swing_weight = 3: applies to objective quadratic and biased only"),
            std::string::npos)
      << ErrorOf(swing_power);
  std::string good = yaml;
  good.replace(at, bow.size() - 5, "thrust_coefficient: 10, weight: 2.5}");
  const Layout layout = ParseLayout(good, "w.yaml");
  EXPECT_EQ(layout.thrusters[2].weight, 2.5);
  EXPECT_TRUE(layout.weighted());
}

// Largest thrust of an allocation.
double Largest(const Eigen::VectorXd& t) {
  double m = 0.0;
  for (int i = 0; i < static_cast<int>(t.size()) / 2; ++i) m = std::fmax(m, std::hypot(t(2 * i), t(2 * i + 1)));
  return m;
}

// A~ B = 0, inside every sector, largest thrust 1 -- checked against an independent A~.
void ExpectBiasAllocation(const Layout& layout, const BiasAllocation& b) {
  const Eigen::MatrixXd A = test::ReferenceA(layout);
  ASSERT_EQ(b.B.size(), A.cols());
  EXPECT_LE((A * b.B).cwiseAbs().maxCoeff(), kBiasForceTolerance);
  EXPECT_NEAR(Largest(b.B), 1.0, 1e-15);
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const double theta = std::atan2(b.B(2 * i + 1), b.B(2 * i));
    EXPECT_LE(std::fabs(theta), layout.thrusters[i].max_swing + 1e-12) << "thruster " << i;
  }
}

// Paper layout: the mounts are 120 deg apart and the two aft moments cancel, so equal thrust
// along every mount produces nothing -- and that is the allocation closest to it.
TEST(GenObjective, PaperBiasIsEqualThrustAlongEveryMount) {
  const Layout layout = ParseLayout(With(kPaperYaml, "objective: {kind: biased, bias: 0.05}\n"), "p.yaml");
  const BiasAllocation b = ComputeBiasAllocation(layout);
  EXPECT_TRUE(b.computed);
  ExpectBiasAllocation(layout, b);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.B(2 * i), 1.0, 1e-12) << "thruster " << i;
    EXPECT_NEAR(b.B(2 * i + 1), 0.0, 1e-12) << "thruster " << i;
  }
}

// Quad layout: diagonal mounts, symmetric arms: also equal thrust along each mount.
TEST(GenObjective, QuadBiasIsEqualThrustAlongEveryMount) {
  const Layout layout = ParseLayout(With(kQuadYaml, "objective: {kind: biased, bias: 0.05}\n"), "q.yaml");
  const BiasAllocation b = ComputeBiasAllocation(layout);
  ExpectBiasAllocation(layout, b);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(b.B(2 * i), 1.0, 1e-12) << "thruster " << i;
}

// An asymmetric layout: B is not U, but still produces nothing and stays inside the sectors.
TEST(GenObjective, AsymmetricLayoutBiasProducesNothing) {
  std::string yaml = kQuadYaml;
  const std::string from = "    x: 1.0\n    y: 0.4\n    mount_angle_deg: 45";
  const size_t at = yaml.find(from);
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, from.size(), "    x: 1.7\n    y: 0.9\n    mount_angle_deg: 70");
  const Layout layout = ParseLayout(With(yaml.c_str(), "objective: {kind: biased, bias: 0.05}\n"), "a.yaml");
  const BiasAllocation b = ComputeBiasAllocation(layout);
  ExpectBiasAllocation(layout, b);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(8);
  for (int i = 0; i < 4; ++i) u(2 * i) = 1.0;
  EXPECT_GT((b.B - u).cwiseAbs().maxCoeff(), 1e-3) << "equal thrust along the mounts produces force here";
  double smallest = 1.0;
  for (int i = 0; i < 4; ++i) smallest = std::fmin(smallest, std::hypot(b.B(2 * i), b.B(2 * i + 1)));
  EXPECT_GT(smallest, 0.1) << "every unit should carry part of the bias";
}

TEST(GenObjective, ExplicitPatternIsProjectedAndNormalised) {
  // Typed decimals: A~ B = 0 only to ~1e-7; the pattern is projected onto the null space.
  const Layout layout = ParseLayout(
      With(kPaperYaml, "objective: {kind: biased, bias: 0.1, pattern: [2, 0, 2.0000001, 0, 2, 0]}\n"), "p.yaml");
  const BiasAllocation b = ComputeBiasAllocation(layout);
  EXPECT_FALSE(b.computed);
  ExpectBiasAllocation(layout, b);
}

TEST(GenObjective, RefusesPatternsThatProduceForceOrLeaveASector) {
  const std::string force =
      ErrorOf(With(kPaperYaml, "objective: {kind: biased, bias: 0.1, pattern: [1, 0, 1, 0, 0, 0]}\n"), true);
  EXPECT_NE(force.find("layout.yaml: objective.pattern: produces force (X, Y, N) = ("), std::string::npos) << force;
  EXPECT_NE(force.find("must produce no force and no moment"), std::string::npos) << force;
  // All three pushing backwards: no force (the sum still cancels) but outside the aft sectors.
  const std::string sector =
      ErrorOf(With(kPaperYaml, "objective: {kind: biased, bias: 0.1, pattern: [-1, 0, -1, 0, -1, 0]}\n"), true);
  EXPECT_NE(sector.find("points at 180 deg from its mount, outside its sector of +-"), std::string::npos)
      << sector;
  const std::string zero =
      ErrorOf(With(kPaperYaml, "objective: {kind: biased, bias: 0.1, pattern: [0, 0, 0, 0, 0, 0]}\n"), true);
  EXPECT_NE(zero.find("every thrust is 0"), std::string::npos) << zero;
}

// Two thrusters that can only push forward cannot push against each other.
TEST(GenObjective, RefusesALayoutWithoutBias) {
  const std::string message = ErrorOf(With(test::kInfeasibleYaml, "objective: {kind: biased, bias: 0.1}\n"), true);
  EXPECT_NE(message.find("this layout has no bias allocation"), std::string::npos) << message;
}

// Over a seeded sample of 300 demands in [-1, 1]^3: the optimum of `plain` and of `weighted`, both
// with the force exact and `weighted`'s never worse in its own objective than `plain`'s; `each`
// sees the two allocations.
template <class Each>
void CompareOverSample(const Layout& plain, const Layout& weighted, Each each) {
  const AllocationModel mp(plain), mw(weighted);
  NodeSolver sp(mp, SolverKind::kActiveSet), sw(mw, SolverKind::kActiveSet);
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int s = 0; s < 300; ++s) {
    const Eigen::Vector3d tau(u(rng), u(rng), u(rng));
    const NodeSolution a = sp.Solve(tau), b = sw.Solve(tau);
    const Eigen::VectorXd ta = mp.Thrust(tau, Eigen::VectorXd(a.c)), tb = mw.Thrust(tau, Eigen::VectorXd(b.c));
    EXPECT_LE((mp.A() * tb - tau).norm(), 1e-12);
    EXPECT_LE(mw.Objective(tb), mw.Objective(ta) * (1 + 1e-12));
    each(ta, tb);
  }
}

// A weight makes a unit the less preferred one (a thrust coefficient cannot: the optimum does not
// depend on k), and a weighted table is certified node by node like any other.
TEST(GenObjective, WeightMakesAUnitWorkLess) {
  std::string yaml = kPaperYaml;
  const std::string bow = "thrust_coefficient: 10}\ngrid";
  const size_t at = yaml.find(bow);
  ASSERT_NE(at, std::string::npos);
  std::string heavy = yaml;
  heavy.replace(at, bow.size() - 5, "thrust_coefficient: 10, weight: 4}");
  const Layout plain = ParseLayout(yaml, "plain.yaml"), weighted = ParseLayout(heavy, "weighted.yaml");
  // The bow (weight 4) gives less thrust on average (at a single demand the sectors may make it
  // give more).
  double bow_plain = 0.0, bow_weighted = 0.0;
  CompareOverSample(plain, weighted, [&](const Eigen::VectorXd& ta, const Eigen::VectorXd& tb) {
    bow_plain += ta.segment<2>(4).norm();
    bow_weighted += tb.segment<2>(4).norm();
  });
  std::printf("bow thrust, mean over 300 demands: %.4f unweighted, %.4f with weight 4\n", bow_plain / 300, bow_weighted / 300);
  EXPECT_LT(bow_weighted, 0.9 * bow_plain);  // measured 0.80
  BuildOptions options;
  options.jobs = 1;
  const Table t = BuildTable(weighted, options, nullptr);
  for (const CheckItem& item : CheckTable(t, 50, 7).items) EXPECT_TRUE(item.pass) << item.name << ": " << item.value;
}

// B depends on the sectors and A~ only: weights and swing weights change neither the computed B nor
// a given one (a given pattern in the null space is kept as typed, to round-off).
TEST(GenObjective, WeightsDoNotChangeTheBiasAllocation) {
  const std::string pattern =
      "objective: {kind: biased, bias: 0.05, pattern: [0.2955114688927061, 0.4067366430758002, "
      "0.2955114688927061, -0.4067366430758002, 1, 0]}\n";
  for (const std::string& extra : {std::string("objective: {kind: biased, bias: 0.05}\n"), pattern}) {
    std::string weighted = kPaperYaml;
    const size_t at = weighted.find("thrust_coefficient: 10}\ngrid");
    ASSERT_NE(at, std::string::npos);
    weighted.replace(at, 23, "thrust_coefficient: 10, weight: 4, swing_weight: 3}");
    const BiasAllocation plain = ComputeBiasAllocation(ParseLayout(With(kPaperYaml, extra), "plain.yaml"));
    const BiasAllocation heavy = ComputeBiasAllocation(ParseLayout(With(weighted.c_str(), extra), "heavy.yaml"));
    EXPECT_LE((plain.B - heavy.B).cwiseAbs().maxCoeff(), 1e-12) << extra;
  }
  const BiasAllocation given = ComputeBiasAllocation(ParseLayout(With(kPaperYaml, pattern), "given.yaml"));
  EXPECT_NEAR(given.B(0), 0.2955114688927061, 1e-12);
  EXPECT_NEAR(given.B(1), 0.4067366430758002, 1e-12);
  EXPECT_NEAR(given.B(4), 1.0, 1e-12);
}

// A layout with swing_weight s on every unit (the paper's fixture).
std::string SwingWeighted(const char* s) {
  std::string yaml = kPaperYaml;
  for (size_t at = yaml.find("thrust_coefficient: 10}"); at != std::string::npos;
       at = yaml.find("thrust_coefficient: 10}", at + 1)) {
    yaml.replace(at, 23, std::string("thrust_coefficient: 10, swing_weight: ") + s + "}");
  }
  return yaml;
}

// A swing weight makes the units resist turning off their mounts: over a seeded sample the
// transverse (mounting-frame y) thrust falls, the force stays exact, the weighted objective is no
// worse than at the unweighted optimum; the table is certified node by node, its file keeps the
// swing weights and its hash tells them apart, and `swing_weight: 1` changes nothing.
TEST(GenObjective, SwingWeightTurnsUnitsTowardTheirMounts) {
  const Layout plain = ParseLayout(kPaperYaml, "plain.yaml"), swing = ParseLayout(SwingWeighted("4"), "swing.yaml");
  ASSERT_TRUE(swing.swing_weighted());
  ASSERT_EQ(swing.component_weights()[5], 4.0);
  double across_plain = 0.0, across_swing = 0.0;
  CompareOverSample(plain, swing, [&](const Eigen::VectorXd& ta, const Eigen::VectorXd& tb) {
    for (int i = 0; i < 3; ++i) {
      across_plain += std::fabs(ta(2 * i + 1));
      across_swing += std::fabs(tb(2 * i + 1));
    }
  });
  std::printf("transverse thrust, sum over 300 demands: %.4f unweighted, %.4f with swing weight 4\n", across_plain,
              across_swing);
  EXPECT_LT(across_swing, 0.85 * across_plain);  // measured 0.77
  BuildOptions options;
  options.jobs = 1;
  const Table t = BuildTable(swing, options, nullptr);
  for (const CheckItem& item : CheckTable(t, 50, 7).items) EXPECT_TRUE(item.pass) << item.name << ": " << item.value;
  test::TempDir dir;
  WriteTable(t, dir / "swing.h5");
  const Table back = LoadTable(dir / "swing.h5");
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(back.layout.thrusters[i].swing_weight, 4.0) << i;
  EXPECT_EQ(LayoutSha256(back.layout), t.layout_sha256);
  EXPECT_NE(LayoutSha256(swing), LayoutSha256(plain));
  EXPECT_EQ(LayoutSha256(ParseLayout(SwingWeighted("1"), "one.yaml")), LayoutSha256(plain));
}

}  // namespace
}  // namespace thrustlut
