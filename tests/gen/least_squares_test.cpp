// The least-squares saturation policy (docs/allocation.md#least-squares-saturation) on one-sided
// layouts, whose attainable set holds no neighbourhood of tau = 0: forward-only stern azimuths with a
// bow tunnel, and the quad layout's aft pair (its bow pair failed). The nearest force is compared
// with an independent reference written here (the dual bound max_g g . M tau - h(g), with h the
// support function of the thrusters' own polygons, computed from the layout's raw numbers); tables
// are generated and certified, a changed answer fails the check, the runtime never reports
// `infeasible`, and failure sets pick the policy by themselves. Each case also runs with the forces
// scaled by 1e-3 and 1e5.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "thrustlut/allocator.hpp"
#include "thrustlut/attainability.hpp"
#include "thrustlut/configuration_allocator.hpp"
#include "thrustlut/failure_set_builder.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/least_squares.hpp"
#include "thrustlut/saturation.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_check.hpp"

namespace thrustlut {
namespace {

constexpr unsigned kSeed = 20261225;
// An attained miss within this (times the metric's size max w_a) of the reference's dual bound is
// the nearest: the certificate's own tolerance, plus the back-off towards the interior.
constexpr double kReferenceAgreement = 2e-9;
// Commands inside their sector (rad) and their rating (relative): round-off.
constexpr double kAngleTolerance = 1e-9;
constexpr double kLimitTolerance = 1e-12;

constexpr double kPi = 3.14159265358979323846;

const char* kForwardOnly = R"(
name: forward-only
thrusters:
  - {name: stern-port, type: azimuth, x: -40, y: -6, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 0.02, max_thrust: 400}
  - {name: stern-stbd, type: azimuth, x: -40, y: 6, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 0.02, max_thrust: 400}
  - {name: bow, type: tunnel, x: 35, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.02, max_thrust: 200, max_reverse_thrust: 100}
saturation: {policy: least-squares, weights: [1, 2, 0.5]}
grid: {X: {points: 7}, Y: {points: 7}, N: {points: 7}}
)";

// The quad layout's aft pair alone (its bow pair failed): both push astern and sideways only.
const char* kAftPair = R"(
name: quad-aft-pair
thrusters:
  - {name: aft-port, x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 75, thrust_coefficient: 8, max_thrust: 0.6}
  - {name: aft-starboard, x: -1.0, y: 0.5, mount_angle_deg: 135, max_swing_deg: 75, thrust_coefficient: 8, max_thrust: 0.6}
  - {name: mid, type: tunnel, x: 0.3, y: 0, mount_angle_deg: 90, thrust_coefficient: 5, max_thrust: 0.2}
saturation: {policy: least-squares}
grid: {X: {points: 7}, Y: {points: 7}, N: {points: 7}}
)";

// Forward-only stern azimuths with a bow azimuth-360 and a tunnel: intact it pushes every way,
// without its bow azimuth it cannot push astern (the failure sets' fixture).
const char* kForwardStern = R"(
name: forward-stern
thrusters:
  - {name: stern-port, type: azimuth, x: -40, y: -6, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 0.02, max_thrust: 400}
  - {name: stern-stbd, type: azimuth, x: -40, y: 6, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 0.02, max_thrust: 400}
  - {name: bow-azimuth, type: azimuth-360, x: 30, y: 0, mount_angle_deg: 0, thrust_coefficient: 0.02, max_thrust: 300}
  - {name: bow-tunnel, type: tunnel, x: 35, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.02, max_thrust: 200}
)";

Layout Scaled(Layout layout, double force) {
  for (Thruster& t : layout.thrusters) {
    t.max_thrust *= force;
    t.max_reverse_thrust *= force;
    t.idle_thrust *= force;
  }
  return layout;
}

// The reference: each thruster's allowed polygon in the body frame from the layout's own numbers
// (docs/allocation.md#thrust-limits: an arc of half-width theta_bar about the mount gets
// ceil(chords * 2 theta_bar / 2 pi) chords, vertices on the rating's circle, plus the origin; a
// tunnel the segment [-reverse, max] along its mount), and its force (X, Y, N) per body force.
struct ReferenceSet {
  std::vector<std::vector<Eigen::Vector3d>> wrenches;  // per thruster: the vertices' (X, Y, N)

  explicit ReferenceSet(const Layout& layout) {
    for (const Thruster& t : layout.thrusters) {
      std::vector<Eigen::Vector2d> body;
      const double c = std::cos(t.mount_angle), s = std::sin(t.mount_angle);
      const auto along = [&](double f, double angle) {
        return Eigen::Vector2d(f * std::cos(t.mount_angle + angle), f * std::sin(t.mount_angle + angle));
      };
      if (t.fixed_axis()) {
        body = {Eigen::Vector2d(t.max_thrust * c, t.max_thrust * s), Eigen::Vector2d(-t.max_reverse_thrust * c, -t.max_reverse_thrust * s),
                Eigen::Vector2d::Zero()};
      } else {
        const double bar = t.type == ThrusterType::kAzimuth360 ? kPi : t.max_swing;
        const int k = static_cast<int>(std::ceil(layout.polygon_chords * 2.0 * bar / (2.0 * kPi) - 1e-9));
        body.push_back(Eigen::Vector2d::Zero());
        for (int j = 0; j <= k; ++j) body.push_back(along(t.max_thrust, -bar + j * 2.0 * bar / k));
      }
      std::vector<Eigen::Vector3d> w;
      for (const Eigen::Vector2d& f : body) w.emplace_back(f(0), f(1), t.x * f(1) - t.y * f(0));
      wrenches.push_back(w);
    }
  }
  double Support(const Eigen::Vector3d& g) const {
    double h = 0.0;
    for (const auto& w : wrenches) {
      double best = -INFINITY;
      for (const Eigen::Vector3d& v : w) best = std::max(best, g.dot(v));
      h += best;
    }
    return h;
  }
};

// The dual bound on the distance from tau to the set in the metric diag(m): for any unit g,
// dist >= g . M tau - h(M g) (weak duality), h the reference's support function.
double DualBound(const ReferenceSet& set, const Eigen::Vector3d& m, const Eigen::Vector3d& tau, Eigen::Vector3d g) {
  g.normalize();
  return g.dot(m.cwiseProduct(tau)) - set.Support(m.cwiseProduct(g));
}

// The thrusters' mounting-frame forces t (2n) as a body force, by the layout's own geometry, after
// checking each inside the reference's polygon (its vertices in order; a tunnel's segment): the
// force of an allocation known to be attainable, independently of the model.
Eigen::Vector3d AttainedForce(const Layout& layout, const Eigen::VectorXd& t) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const Thruster& th = layout.thrusters[i];
    const Eigen::Vector2d own(t(2 * static_cast<Eigen::Index>(i)), t(2 * static_cast<Eigen::Index>(i) + 1));
    const double scale = std::max(th.max_thrust, th.max_reverse_thrust);
    if (th.fixed_axis()) {
      EXPECT_EQ(own(1), 0.0) << th.name;
      EXPECT_LE(own(0), th.max_thrust + kLimitTolerance * scale) << th.name;
      EXPECT_GE(own(0), -th.max_reverse_thrust - kLimitTolerance * scale) << th.name;
    } else {
      const double bar = th.type == ThrusterType::kAzimuth360 ? kPi : th.max_swing;
      const int k = std::max(1, static_cast<int>(std::ceil(layout.polygon_chords * 2.0 * bar / (2.0 * kPi) - 1e-9)));
      std::vector<Eigen::Vector2d> ring;
      if (bar < kPi) ring.push_back(Eigen::Vector2d::Zero());
      for (int j = 0; j < (bar < kPi ? k + 1 : k); ++j) {
        const double a = -bar + j * 2.0 * bar / k;
        ring.emplace_back(th.max_thrust * std::cos(a), th.max_thrust * std::sin(a));
      }
      for (size_t j = 0; j < ring.size(); ++j) {
        const Eigen::Vector2d e = ring[(j + 1) % ring.size()] - ring[j];
        const Eigen::Vector2d r = own - ring[j];
        EXPECT_GE(e(0) * r(1) - e(1) * r(0), -kLimitTolerance * scale * scale) << th.name << " outside its polygon";
      }
    }
    const double c = std::cos(th.mount_angle), s = std::sin(th.mount_angle);
    const Eigen::Vector2d body(c * own(0) - s * own(1), s * own(0) + c * own(1));
    f += Eigen::Vector3d(body(0), body(1), th.x * body(1) - th.y * body(0));
  }
  return f;
}

// How far an attained force's miss can be above the nearest: its miss minus the best dual bound
// (at the direction of its own miss, and at the best of a few thousand seeded directions).
double Sandwich(const ReferenceSet& set, const Eigen::Vector3d& m, const Eigen::Vector3d& tau,
                const Eigen::Vector3d& attained) {
  const double upper = m.cwiseProduct(tau - attained).norm();
  double lower = DualBound(set, m, tau, m.cwiseProduct(tau - attained));
  std::mt19937_64 rng(kSeed);
  std::normal_distribution<double> normal;
  for (int k = 0; k < 2000; ++k) {
    lower = std::max(lower, DualBound(set, m, tau, Eigen::Vector3d(normal(rng), normal(rng), normal(rng))));
  }
  EXPECT_LE(lower, upper * (1.0 + 1e-12) + 1e-15) << "weak duality: a lower bound above an attained miss";
  return upper - lower;
}

// Demands beyond the set: seeded directions at 0.3 to 3 times the larger single-axis extent.
std::vector<Eigen::Vector3d> Demands(const AllocationModel& model, int count) {
  const Eigen::Vector3d reach = model.AttainableMax().cwiseMax(-model.AttainableMin());
  std::mt19937_64 rng(kSeed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> magnitude(0.3, 3.0);
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < count; ++k) {
    Eigen::Vector3d d(normal(rng), normal(rng), normal(rng));
    out.push_back(magnitude(rng) * d.normalized().cwiseProduct(reach));
  }
  return out;
}

double MetricSize(const Layout& layout) {
  return *std::max_element(layout.saturation_weights.begin(), layout.saturation_weights.end());
}

struct Case {
  const char* name;
  const char* yaml;
  double force;
};

class LeastSquares : public ::testing::TestWithParam<Case> {
 protected:
  Layout layout() const { return Scaled(ParseLayout(GetParam().yaml, std::string(GetParam().name) + ".yaml"), GetParam().force); }
};

// Every unattainable demand's target is the nearest attainable force: its miss equals the
// independent dual bound, which no attainable point can beat.
TEST_P(LeastSquares, TargetIsTheNearestAttainableForceByAnIndependentDualBound) {
  const Layout l = layout();
  const AllocationModel model(l);
  const ReferenceSet reference(l);
  const Eigen::Vector3d m = LeastSquaresMetric(model);
  const double size = MetricSize(l);
  int saturated = 0;
  for (const Eigen::Vector3d& tau : Demands(model, 60)) {
    const SaturationResult sat = Saturate(model, tau, SaturationPolicy::kLeastSquares);
    if (sat.attainable) continue;
    ++saturated;
    ASSERT_EQ(sat.at_target.outcome, qp::Outcome::kOptimal) << TauText(tau);
    const Eigen::VectorXd t = model.Thrust(sat.target, Eigen::VectorXd(sat.at_target.c));
    const Eigen::Vector3d attained = AttainedForce(l, t);
    EXPECT_LE(m.cwiseProduct(attained - sat.target).norm(), 1e-12 * size) << TauText(tau);
    EXPECT_LE(Sandwich(reference, m, tau, attained), kReferenceAgreement * size) << TauText(tau);
    EXPECT_LE(LeastSquaresExcess(model, tau, sat.target), kLeastSquaresExcess) << TauText(tau);
  }
  EXPECT_GT(saturated, 30) << "the fixture must reach beyond the set";
}

// A box table under the policy has no infeasible node, passes every check item, and the runtime
// gives commands within every sector and rating and never the status infeasible.
TEST_P(LeastSquares, TableIsCertifiedAndTheRuntimeNeverReportsInfeasible) {
  const Layout l = layout();
  BuildOptions options;
  options.solver = SolverKind::kActiveSet;
  options.jobs = 1;
  BuildStats stats;
  const Table table = BuildTable(l, options, &stats);
  EXPECT_EQ(stats.infeasible, 0);
  EXPECT_GT(stats.saturated, 0);
  const CheckReport rep = CheckTable(table, 60, kSeed);
  EXPECT_TRUE(rep.pass()) << rep.ToText();

  // Every saturated node's target against the independent reference.
  const AllocationModel model(table.layout);
  const ReferenceSet reference(table.layout);
  const Eigen::Vector3d m = LeastSquaresMetric(model);
  const double size = MetricSize(table.layout);
  int checked = 0;
  for (long k = 0; k < table.nodes(); k += 5) {
    if (table.status[static_cast<size_t>(k)] != static_cast<std::int8_t>(NodeStatus::kSaturated)) continue;
    const Eigen::Vector3d tau = table.TauAt(k);
    const Eigen::VectorXd t = Eigen::Map<const Eigen::VectorXd>(table.T.data() + k * 2 * table.thrusters(), 2 * table.thrusters());
    EXPECT_LE(Sandwich(reference, m, tau, AttainedForce(table.layout, t)), kReferenceAgreement * size) << "node " << k;
    ++checked;
  }
  EXPECT_GT(checked, 10);

  TableCheck check;
  const TableView view = TableView::Create(table.Data(), &check);
  ASSERT_TRUE(view.valid()) << ToString(check.error);
  EXPECT_EQ(view.saturation(), Saturation::kLeastSquares);
  Allocator alloc(view);
  ThrusterCommand cmd[kMaxThrusters];
  const Eigen::Vector3d reach = model.AttainableMax().cwiseMax(-model.AttainableMin());
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int counts[6] = {};
  for (int s = 0; s < 2000; ++s) {
    const double tau[3] = {u(rng) * reach(0), u(rng) * reach(1), u(rng) * reach(2)};
    double produced[3];
    const AllocStatus st = alloc.Allocate(tau, cmd, produced);
    ++counts[static_cast<int>(st)];
    ASSERT_NE(st, AllocStatus::kInfeasible);
    for (int i = 0; i < view.thrusters(); ++i) {
      const Thruster& th = table.layout.thrusters[static_cast<size_t>(i)];
      if (th.fixed_axis()) {
        EXPECT_LE(cmd[i].thrust, th.max_thrust * (1.0 + kLimitTolerance));
        EXPECT_GE(cmd[i].thrust, -th.max_reverse_thrust * (1.0 + kLimitTolerance));
      } else {
        EXPECT_LE(std::fabs(cmd[i].theta), th.max_swing + kAngleTolerance);
        EXPECT_LE(cmd[i].thrust, th.max_thrust * (1.0 + kLimitTolerance));
      }
    }
  }
  EXPECT_GT(counts[static_cast<int>(AllocStatus::kSaturated)], 0);
  EXPECT_GT(counts[static_cast<int>(AllocStatus::kOk)] + counts[static_cast<int>(AllocStatus::kDeadband)], 0);
}

// A saturated node whose answer was moved (target and forces shrunk together, still feasible and
// still the objective's optimum for the new target) is no longer the nearest: the check fails.
TEST_P(LeastSquares, CheckFailsAnAlteredPolicyAnswer) {
  BuildOptions options;
  options.solver = SolverKind::kActiveSet;
  options.jobs = 1;
  BuildStats stats;
  Table table = BuildTable(layout(), options, &stats);
  long node = -1;
  for (long k = 0; k < table.nodes() && node < 0; ++k) {
    if (table.status[static_cast<size_t>(k)] == static_cast<std::int8_t>(NodeStatus::kSaturated)) node = k;
  }
  ASSERT_GE(node, 0);
  const int w = 2 * table.thrusters();
  for (int a = 0; a < 3; ++a) table.target[static_cast<size_t>(3 * node + a)] *= 0.9;
  for (int j = 0; j < w; ++j) table.T[static_cast<size_t>(node * w + j)] *= 0.9;
  for (int j = 0; j < table.null_dim(); ++j) table.c[static_cast<size_t>(node * table.null_dim() + j)] *= 0.9;
  const CheckReport rep = CheckTable(table, 0, kSeed);
  EXPECT_FALSE(rep.pass());
  bool named = false;
  for (const CheckItem& item : rep.items) {
    if (item.name.find("nearest attainable force") != std::string::npos) {
      named = true;
      EXPECT_FALSE(item.pass) << item.detail;
    }
  }
  EXPECT_TRUE(named) << rep.ToText();
}

INSTANTIATE_TEST_SUITE_P(OneSided, LeastSquares,
                         ::testing::Values(Case{"forward_only", kForwardOnly, 1.0}, Case{"forward_only_milli", kForwardOnly, 1e-3},
                                           Case{"forward_only_1e5", kForwardOnly, 1e5}, Case{"aft_pair", kAftPair, 1.0},
                                           Case{"aft_pair_milli", kAftPair, 1e-3}, Case{"aft_pair_1e5", kAftPair, 1e5}),
                         [](const ::testing::TestParamInfo<Case>& param) { return std::string(param.param.name); });

// A failure set picks the policy by itself for a failure that leaves a one-sided set (without its
// bow azimuth the layout cannot push astern), builds without --allow-infeasible, and keeps the
// layout's policy where the set still surrounds tau = 0.
TEST(LeastSquaresFailureSets, OneSidedFailuresSaturateByLeastSquaresWithoutInfeasibleNodes) {
  const Layout l = ParseLayout(std::string(kForwardStern) + R"(redundancy_groups:
  - {name: bow-azimuth, thrusters: [bow-azimuth]}
  - {name: stern-port, thrusters: [stern-port]}
grid: {X: {points: 7}, Y: {points: 7}, N: {points: 7}}
)",
                               "forward-stern.yaml");
  BuildOptions options;
  options.solver = SolverKind::kActiveSet;
  options.jobs = 1;
  FailureBuildStats stats;
  const FailureSet set = BuildFailureSet(l, options, &stats);
  EXPECT_EQ(stats.total.infeasible, 0);
  EXPECT_EQ(stats.least_squares, 1);
  bool bow = false;
  for (const FailureConfiguration& c : set.configurations) {
    if (!c.authority) continue;
    const CheckReport rep = CheckTable(c.table, 30, kSeed);
    EXPECT_TRUE(rep.pass()) << c.name << "\n" << rep.ToText();
    if (c.name == "bow-azimuth") {
      bow = true;
      EXPECT_EQ(c.table.layout.saturation, SaturationPolicy::kLeastSquares);
    }
    if (c.name == "intact" || c.name == "stern-port") {
      EXPECT_EQ(c.table.layout.saturation, SaturationPolicy::kDirection) << c.name;
    }
  }
  EXPECT_TRUE(bow);
}

// The consequence analysis on a failure set with a least-squares configuration, and on the quad
// layout with sectors: it never calls a demand attainable that the exact attainability LP of the
// remaining thrusters refuses (10,000 seeded tau per configuration over the configuration's box).
TEST(LeastSquaresFailureSets, ConsequenceNeverCallsAnUnattainableDemandAttainable) {
  const std::string forward_stern = std::string(kForwardStern) + "grid: {X: {points: 9}, Y: {points: 9}, N: {points: 9}}\n";
  const std::string quad = R"(
name: quad-sectors
thrusters:
  - {name: aft-port, x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 75, thrust_coefficient: 8, max_thrust: 0.6}
  - {name: aft-starboard, x: -1.0, y: 0.5, mount_angle_deg: 135, max_swing_deg: 75, thrust_coefficient: 8, max_thrust: 0.6}
  - {name: bow-port, x: 1.0, y: -0.4, mount_angle_deg: -45, max_swing_deg: 75, thrust_coefficient: 5, max_thrust: 0.4}
  - {name: bow-starboard, x: 1.0, y: 0.4, mount_angle_deg: 45, max_swing_deg: 75, thrust_coefficient: 5, max_thrust: 0.4}
redundancy_groups:
  - {name: bow, thrusters: [bow-port, bow-starboard]}
  - {name: aft-port-room, thrusters: [aft-port]}
grid: {X: {points: 9}, Y: {points: 9}, N: {points: 9}}
)";
  BuildOptions options;
  options.solver = SolverKind::kActiveSet;
  options.jobs = 1;
  for (const std::string& text : {forward_stern, quad}) {
    const Layout l = ParseLayout(text, "fixture.yaml");
    SCOPED_TRACE(l.name);
    FailureBuildStats stats;
    const FailureSet set = BuildFailureSet(l, options, &stats);
    const auto rt = set.Runtime();
    ConfigurationAllocator a(rt->data);
    ASSERT_TRUE(a.ready());
    std::mt19937_64 rng(kSeed);
    for (int k = 1; k < a.configurations(); ++k) {
      const FailureConfiguration& c = set.configurations[static_cast<size_t>(k)];
      if (!c.authority) continue;
      AttainabilityLp lp(set.layout, c.failed);
      const Table& t = c.table;
      std::uniform_real_distribution<double> ux(t.axis_x.front(), t.axis_x.back()),
          uy(t.axis_y.front(), t.axis_y.back()), un(t.axis_n.front(), t.axis_n.back());
      int attainable = 0, unattainable = 0, overstated = 0;
      for (int s = 0; s < 10000; ++s) {
        const double tau[3] = {ux(rng), uy(rng), un(rng)};
        const bool exact = lp.Attainable(Eigen::Vector3d(tau[0], tau[1], tau[2]));
        const bool flagged = (a.Analyse(tau).lost >> k) & 1U;
        attainable += exact ? 1 : 0;
        unattainable += exact ? 0 : 1;
        overstated += !flagged && !exact ? 1 : 0;
      }
      EXPECT_EQ(overstated, 0) << c.name;
      EXPECT_GT(attainable, 100) << c.name;  // both answers exercised
      EXPECT_GT(unattainable, 100) << c.name;
      std::printf("%s without %s (%s): %d of 10000 attainable\n", l.name.c_str(), c.name.c_str(),
                  ToString(t.layout.saturation), attainable);
    }
  }
}

// The layout's keys: each rule named with its value.
TEST(LeastSquaresLayout, BadKeysAreRefusedNamingFieldValueAndRule) {
  const std::string head = R"(
name: bad
thrusters:
  - {name: a, x: -1, y: 0, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1, max_thrust: 1}
  - {name: b, x: 1, y: 0.5, mount_angle_deg: 90, max_swing_deg: 60, thrust_coefficient: 1, max_thrust: 1}
  - {name: c, x: 1, y: -0.5, mount_angle_deg: -90, max_swing_deg: 60, thrust_coefficient: 1, max_thrust: 1}
)";
  const auto message = [&](const std::string& tail) -> std::string {
    try {
      ParseLayout(head + tail, "bad.yaml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message("saturation: {policy: least-squares, weights: [1, 0, 1]}\n").find("saturation.weights[1] = 0"), std::string::npos);
  EXPECT_NE(message("saturation: {policy: least-squares, weights: [1, -2, 1]}\n").find("must be > 0"), std::string::npos);
  EXPECT_NE(message("saturation: {policy: least-squares, weights: [1, 1]}\n").find("three numbers"), std::string::npos);
  EXPECT_NE(message("saturation: {policy: least-squares, weights: [1, .nan, 1]}\n").find("saturation.weights[1]"), std::string::npos);
  EXPECT_NE(message("saturation: {policy: direction, weights: [1, 1, 1]}\n").find("only the least-squares policy"), std::string::npos);
  EXPECT_NE(message("saturation: {policy: nearest}\n").find("must be one of direction, yaw-first, least-squares"), std::string::npos);
  EXPECT_NE(message("saturation: {policy: least-squares}\ngrid: {kind: shells}\n").find("needs a box grid"), std::string::npos);
  EXPECT_EQ(message("saturation: {policy: least-squares, weights: [1, 2, 3]}\n"), "");
  const Layout ok = ParseLayout(head + "saturation: {policy: least-squares}\n", "ok.yaml");
  EXPECT_EQ(ok.grid.kind, GridKind::kBox);  // no grid named: the default box, not capacity shells
  EXPECT_EQ(ok.grid.X.points, kDefaultLeastSquaresBoxPoints);
  // An unlimited thruster: the nearest force of an unbounded set is not a table's business.
  std::string unlimited = head;
  unlimited.replace(unlimited.find(", max_thrust: 1}"), 16, "}");
  try {
    ParseLayout(unlimited + "saturation: {policy: least-squares}\n", "bad.yaml");
    ADD_FAILURE() << "an unlimited thruster was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs max_thrust on every thruster"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace thrustlut
