// Thrust limits and saturation (issue 9): the limited fixtures (paper, quad with yaw-first, hexa),
// the runtime's guarantees on and beyond the attainable set, the node certificates, the polygon's
// loss, the generated headers, the deadband, and version-1 files made by thrustlut 0.1.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "hexa_drillship_limited.hpp"
#include "kajiwara2009_limited.hpp"
#include "quad_azimuth_limited.hpp"
#include "test_util.hpp"
#include "thrustlut/accuracy.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

constexpr std::uint64_t kSeed = 20261216;
/// Interpolated forces reproduce tau up to the round-off of an 8-corner blend and a 3 x 2n product.
constexpr double kForceTolerance = 1e-12;
/// Limits and sectors hold to round-off: the blend of feasible nodes is feasible (convexity).
constexpr double kLimitTolerance = 1e-12;
/// Samples per fixture.
constexpr long kSamples = 10000;

struct Fixture {
  const char* name;
  const char* h5;
  const TableData* header;
};

const Fixture kFixtures[] = {
    {"kajiwara2009-limited", KAJIWARA_LIMITED_H5, &tables::kajiwara2009_limited::kTable},
    {"quad-azimuth-limited", QUAD_LIMITED_H5, &tables::quad_azimuth_limited::kTable},
    {"hexa-drillship-limited", HEXA_LIMITED_H5, &tables::hexa_drillship_limited::kTable},
};

class Limits : public ::testing::TestWithParam<Fixture> {
 protected:
  void SetUp() override {
    table_ = LoadTable(GetParam().h5);
    TableCheck check;
    view_ = TableView::Create(table_.Data(), &check);
    ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
    ASSERT_TRUE(view_.limited());
  }
  Table table_;
  TableView view_;
};

TEST_P(Limits, TenThousandTauInsideAndFarBeyondHoldEveryLimit) {
  std::cout << "seed " << kSeed << "\n";
  Allocator allocator(view_);
  Random rng(kSeed);
  const int n = table_.thrusters();
  long ok = 0, saturated = 0;
  double worst_force = 0.0, worst_excess = -1.0, worst_sector = -1.0, worst_report = 0.0;
  ThrusterCommand cmd[kMaxThrusters];
  for (long s = 0; s < kSamples; ++s) {
    // A direction in the box, at a magnitude from 0 to 10x the box (the box is the attainable set's
    // bounding box, so the far samples are 10x beyond what the thrusters can give).
    const double m = s % 4 == 0 ? 10.0 * rng.Uniform() : rng.Uniform();
    const double tau[3] = {m * rng.Uniform(view_.lower(0), view_.upper(0)),
                           m * rng.Uniform(view_.lower(1), view_.upper(1)),
                           m * rng.Uniform(view_.lower(2), view_.upper(2))};
    double produced[3];
    const AllocStatus st = allocator.Allocate(tau, cmd, produced);
    ASSERT_TRUE(st == AllocStatus::kOk || st == AllocStatus::kSaturated) << ToString(st);
    Eigen::VectorXd t(2 * n);
    for (int i = 0; i < n; ++i) {
      t(2 * i) = cmd[i].tx;
      t(2 * i + 1) = cmd[i].ty;
      const double limit = table_.max_thrust[static_cast<size_t>(i)];
      worst_excess = std::max(worst_excess, (cmd[i].thrust - limit) / limit);
      worst_sector = std::max(worst_sector, std::fabs(cmd[i].theta) - table_.max_swing[static_cast<size_t>(i)]);
    }
    const Eigen::Vector3d made = table_.A * t;
    const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
    worst_report = std::max(worst_report, (made - Eigen::Vector3d(produced[0], produced[1], produced[2])).norm() /
                                              std::max(1.0, made.norm()));
    if (st == AllocStatus::kOk) {
      ++ok;
      // In units of the box (docs/allocation.md#scales), relative to max(|tau|, the box): the small-demand
      // band, where a table whose origin is not a node keeps a floor, is SmallDemands... below.
      const Eigen::Vector3d scale(std::max(-view_.lower(0), view_.upper(0)), std::max(-view_.lower(1), view_.upper(1)),
                                  std::max(-view_.lower(2), view_.upper(2)));
      worst_force = std::max(worst_force, (made - tv).cwiseQuotient(scale).norm() /
                                              std::max(1.0, tv.cwiseQuotient(scale).norm()));
    } else {
      ++saturated;
    }
  }
  EXPECT_LE(worst_force, kForceTolerance) << "status ok only where the force is exact";
  EXPECT_LE(worst_excess, kLimitTolerance) << "no thrust above max_thrust";
  EXPECT_LE(worst_sector, kLimitTolerance) << "no angle outside its sector";
  EXPECT_LE(worst_report, kForceTolerance) << "produced force is A~ T~ of the commands";
  EXPECT_GT(ok, kSamples / 20) << "the sample must exercise the attainable set";
  EXPECT_GT(saturated, kSamples / 20) << "the sample must exercise saturation";
}

TEST_P(Limits, SmallDemandsAreExactRelativeToThemselves) {
  // docs/allocation.md#small-demands: a limited box table whose origin is a zero node blends a tiny
  // tau at beta tau and divides by beta; the polygons contain the origin, so the limits hold, and the
  // force is exact relative to tau itself at 1e-8 and 1e-300 of the box. Where the origin falls
  // between nodes (an automatic, asymmetric box) the documented floor holds instead.
  // Off-grid origin: |A~ T~ - tau| in units of the box, at most this (round-off of nodes ~ a cell).
  constexpr double kOffGridFloor = 1e-14;
  Allocator allocator(view_);
  Random rng(kSeed + 3);
  const int n = table_.thrusters();
  const Eigen::Vector3d scale(std::max(-view_.lower(0), view_.upper(0)), std::max(-view_.lower(1), view_.upper(1)),
                              std::max(-view_.lower(2), view_.upper(2)));
  ThrusterCommand cmd[kMaxThrusters];
  for (const double magnitude : {1e-8, 1e-300}) {
    double worst_force = 0.0;
    for (long s = 0; s < 1000; ++s) {
      const double tau[3] = {magnitude * rng.Uniform(view_.lower(0), view_.upper(0)),
                             magnitude * rng.Uniform(view_.lower(1), view_.upper(1)),
                             magnitude * rng.Uniform(view_.lower(2), view_.upper(2))};
      ASSERT_EQ(allocator.Allocate(tau, cmd), AllocStatus::kOk) << "magnitude " << magnitude << " sample " << s;
      Eigen::VectorXd t(2 * n), raw(2 * n);
      for (int i = 0; i < n; ++i) {
        t(2 * i) = cmd[i].tx / magnitude;
        t(2 * i + 1) = cmd[i].ty / magnitude;
        raw(2 * i) = cmd[i].tx;
        raw(2 * i + 1) = cmd[i].ty;
        EXPECT_LE(cmd[i].thrust, table_.max_thrust[static_cast<size_t>(i)]);
        EXPECT_LE(std::fabs(cmd[i].theta), table_.max_swing[static_cast<size_t>(i)] + kLimitTolerance);
      }
      const Eigen::Vector3d tv(tau[0] / magnitude, tau[1] / magnitude, tau[2] / magnitude);
      // Without the rescale (the origin is not a node), the stated floor: round-off of the cell's
      // nodes, about a cell wide, in units of the box.
      worst_force = std::max(worst_force, view_.zero_at_origin() ? (table_.A * t - tv).norm() / tv.norm()
                                                                 : (table_.A * raw - magnitude * tv).cwiseQuotient(scale).norm());
    }
    EXPECT_LE(worst_force, view_.zero_at_origin() ? kForceTolerance : kOffGridFloor)
        << "magnitude " << magnitude << ", seed " << kSeed + 3 << ", origin a zero node: " << view_.zero_at_origin();
  }
}

TEST_P(Limits, EveryNodeIsCertifiedAndEverySaturationFactorIsMaximal) {
  const CheckReport rep = CheckTable(table_, 100, kSeed);
  EXPECT_TRUE(rep.pass()) << rep.ToText();
  long saturated = 0;
  for (std::int8_t s : table_.status) saturated += s == static_cast<std::int8_t>(NodeStatus::kSaturated) ? 1 : 0;
  EXPECT_GT(saturated, 0);
  // The maximality item exists and saw every saturated node.
  bool found = false;
  for (const CheckItem& i : rep.items) {
    if (i.name.find("proved unattainable") != std::string::npos) {
      found = true;
      EXPECT_EQ(i.value, 0.0) << i.detail;
      EXPECT_NE(i.detail.find(std::to_string(saturated)), std::string::npos) << i.detail;
    }
  }
  EXPECT_TRUE(found);
}

TEST_P(Limits, SaturatedNodesAreTheOptimumOfTheirTargetAndNoMore) {
  // Independently of `check`: at a few saturated nodes, factor + 1e-9 is infeasible by the exact
  // dual method's proof, the stored factor is feasible, and the runtime returns the target there.
  const AllocationModel model(table_.layout, table_.P, table_.V2);
  Allocator allocator(view_);
  int tested = 0;
  for (long k = 0; k < table_.nodes() && tested < 25; k += 7) {
    if (table_.status[static_cast<size_t>(k)] != static_cast<std::int8_t>(NodeStatus::kSaturated)) continue;
    ++tested;
    const Eigen::Vector3d tau = table_.TauAt(k);
    const Eigen::Vector3d target = Eigen::Vector3d::Map(table_.target.data() + 3 * k);
    const double f = table_.scale[static_cast<size_t>(k)];
    ASSERT_LT(f, 1.0);
    const bool yaw_kept = table_.layout.saturation == SaturationPolicy::kYawFirst && target(2) == tau(2);
    const Eigen::Vector3d fixed = yaw_kept ? Eigen::Vector3d(0, 0, tau(2)) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d shrunk = tau - fixed;
    EXPECT_LE((fixed + f * shrunk - target).norm(), 1e-15 * std::max(1.0, tau.norm())) << k;
    EXPECT_EQ(qp::SolveDual(qp::Problem(model, fixed + (f + 1e-9) * shrunk)).outcome, qp::Outcome::kInfeasible) << k;
    EXPECT_EQ(qp::SolveDual(qp::Problem(model, target)).outcome, qp::Outcome::kOptimal) << k;
    ThrusterCommand cmd[kMaxThrusters];
    double produced[3];
    const double t[3] = {tau(0), tau(1), tau(2)};
    EXPECT_EQ(allocator.Allocate(t, cmd, produced), AllocStatus::kSaturated);
    // A held unit (thrust below idle_fraction of the largest: its direction is round-off) is
    // commanded zero (docs/allocation.md#thruster-command): add back the force the table gave it.
    double forces[2 * kMaxThrusters];
    allocator.Forces(t, forces);
    Eigen::Vector3d given(produced[0], produced[1], produced[2]);
    const int n = allocator.thrusters();
    for (int i = 0; i < n; ++i) {
      if (!cmd[i].held) continue;
      EXPECT_EQ(cmd[i].thrust, 0.0) << k << " unit " << i;
      for (int a = 0; a < 3; ++a) {
        given(a) += view_.data().A[a * 2 * n + 2 * i] * forces[2 * i] + view_.data().A[a * 2 * n + 2 * i + 1] * forces[2 * i + 1];
      }
    }
    EXPECT_LE((given - target).norm(), kForceTolerance * std::max(1.0, target.norm()))
        << "at a node the runtime gives the node's target (but for held units)";
  }
  EXPECT_GT(tested, 0);
}

TEST_P(Limits, PolygonLosesAtMostItsDocumentedShareOfCapacity) {
  // Somewhere on the boundary each limited thruster gives at least (1 - loss) x max_thrust, and
  // nowhere more than max_thrust; loss = 1 - cos(pi / chords_per_turn).
  const double loss = 1.0 - std::cos(M_PI / table_.layout.polygon_chords);
  const int n = table_.thrusters();
  for (int i = 0; i < n; ++i) {
    double largest = 0.0;
    for (long k = 0; k < table_.nodes(); ++k) {
      const double* t = table_.T.data() + k * 2 * n + 2 * i;
      largest = std::max(largest, std::hypot(t[0], t[1]));
    }
    const double limit = table_.max_thrust[static_cast<size_t>(i)];
    EXPECT_GE(largest, (1.0 - loss) * limit) << GetParam().name << " thruster " << i;
    EXPECT_LE(largest, limit * (1.0 + kLimitTolerance)) << GetParam().name << " thruster " << i;
  }
}

TEST_P(Limits, AutomaticBoxIsTheAttainableSetsBoundingBox) {
  const AllocationModel model(table_.layout);
  const Eigen::Vector3d lo = model.AttainableMin(), hi = model.AttainableMax();
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(view_.lower(a), lo(a)) << "axis " << a;
    EXPECT_EQ(view_.upper(a), hi(a)) << "axis " << a;
  }
  // No random feasible allocation gets outside it; and the extremes are attained by vertices, so
  // 1 % inside each face is reached by some allocation (checked by the exact solver).
  Random rng(kSeed + 1);
  const int n = table_.thrusters();
  for (int s = 0; s < 2000; ++s) {
    Eigen::VectorXd t(2 * n);
    for (int i = 0; i < n; ++i) {
      const std::vector<Eigen::Vector2d> v = model.Vertices(i);
      const double w = rng.Uniform();
      const size_t j = static_cast<size_t>(rng.Next() % (v.size() - 1)) + 1;
      t.segment<2>(2 * i) = w * v[j] + (1.0 - w) * v[j == 1 ? 2 : j - 1];
    }
    const Eigen::Vector3d f = table_.A * t;
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(f(a), hi(a) * (1 + 1e-12) + 1e-15);
      EXPECT_GE(f(a), lo(a) * (1 + 1e-12) - 1e-15);
    }
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(hi(a), 0.0);
    EXPECT_LT(lo(a), 0.0);
  }
}

TEST_P(Limits, HeaderAndHdf5GiveBitIdenticalCommands) {
  const TableView header = TableView::Create(*GetParam().header);
  ASSERT_TRUE(header.valid());
  Allocator a(view_), b(header);
  Random rng(kSeed + 2);
  ThrusterCommand ca[kMaxThrusters], cb[kMaxThrusters];
  for (int s = 0; s < 2000; ++s) {
    const double tau[3] = {3 * rng.Uniform(view_.lower(0), view_.upper(0)),
                           3 * rng.Uniform(view_.lower(1), view_.upper(1)),
                           3 * rng.Uniform(view_.lower(2), view_.upper(2))};
    double pa[3], pb[3];
    ASSERT_EQ(a.Allocate(tau, ca, pa), b.Allocate(tau, cb, pb));
    for (int i = 0; i < table_.thrusters(); ++i) {
      ASSERT_EQ(std::memcmp(&ca[i].tx, &cb[i].tx, sizeof(double)), 0);
      ASSERT_EQ(std::memcmp(&ca[i].theta, &cb[i].theta, sizeof(double)), 0);
      ASSERT_EQ(std::memcmp(&ca[i].speed, &cb[i].speed, sizeof(double)), 0);
    }
    ASSERT_EQ(std::memcmp(pa, pb, sizeof pa), 0);
  }
}

TEST_P(Limits, AccuracyReportsSaturationFigures) {
  AccuracyOptions o;
  o.samples = 2000;
  o.seed = kSeed;
  const AccuracyReport rep = EvaluateAccuracy(table_, o);
  EXPECT_TRUE(rep.limited);
  EXPECT_GT(rep.saturated, 0);
  EXPECT_LE(rep.max_thrust_excess, kLimitTolerance);
  EXPECT_LE(rep.max_force_error, kForceTolerance);
  EXPECT_LE(rep.produced_report_error, kForceTolerance);
  // Between saturated nodes the blend is attainable but not the policy's exact answer. With the
  // direction policy the target is continuous in tau and the error is bounded by the grid spacing
  // (measured: under 10 % on these grids). Yaw-first jumps where N stops being attainable alone, so
  // a cell across that surface blends two different answers: only "never larger than the target".
  const double bound = table_.layout.saturation == SaturationPolicy::kDirection ? 0.25 : 1.0;
  EXPECT_LT(rep.saturated_force_error_max, bound) << rep.ToText();
  EXPECT_GT(rep.saturated_force_error_mean, 0.0) << "blends between saturated nodes are not exact";
}

INSTANTIATE_TEST_SUITE_P(Fixtures, Limits, ::testing::ValuesIn(kFixtures), [](const auto& p) {
  std::string s = p.param.name;
  for (char& ch : s) ch = ch == '-' ? '_' : ch;
  return s;
});

TEST(LimitsYawFirst, SaturatedNodesKeepTheirMomentWhenItIsAttainableAlone) {
  const Table t = LoadTable(QUAD_LIMITED_H5);
  ASSERT_EQ(t.layout.saturation, SaturationPolicy::kYawFirst);
  const AllocationModel model(t.layout, t.P, t.V2);
  long kept = 0;
  for (long k = 0; k < t.nodes(); ++k) {
    if (t.status[static_cast<size_t>(k)] != static_cast<std::int8_t>(NodeStatus::kSaturated)) continue;
    const Eigen::Vector3d tau = t.TauAt(k);
    const bool n_alone = qp::SolveDual(qp::Problem(model, Eigen::Vector3d(0, 0, tau(2)))).outcome == qp::Outcome::kOptimal;
    if (n_alone) {
      EXPECT_EQ(t.target[static_cast<size_t>(3 * k + 2)], tau(2)) << "node " << k;
      ++kept;
    }
  }
  EXPECT_GT(kept, 0);
}

TEST(LimitsDeadband, ThrustersBelowIdleThrustAreCommandedZeroAndReported) {
  const Table t = LoadTable(KAJIWARA_LIMITED_H5);
  const TableView view = TableView::Create(t.Data());
  AllocatorOptions o;
  o.idle_thrust = 0.05;
  Allocator allocator(view, o);
  const double tau[3] = {0.02, 0.0, 0.0};
  ThrusterCommand cmd[kMaxThrusters];
  double produced[3];
  const AllocStatus st = allocator.Allocate(tau, cmd, produced);
  EXPECT_EQ(st, AllocStatus::kDeadband);
  double idle_sum = 0.0;
  bool any_idle = false;
  for (int i = 0; i < 3; ++i) {
    if (cmd[i].idle) {
      any_idle = true;
      EXPECT_EQ(cmd[i].thrust, 0.0);
      EXPECT_TRUE(cmd[i].held);
      idle_sum += 0.05;
    }
  }
  EXPECT_TRUE(any_idle);
  const double err = std::hypot(std::hypot(produced[0] - tau[0], produced[1] - tau[1]), produced[2] - tau[2]);
  EXPECT_GT(err, 0.0);
  EXPECT_LE(err, idle_sum * 2.0);  // |A~| columns have norm <= sqrt(1 + r^2) <= 2 on this layout
  // Without the deadband the same call is exact and ok.
  Allocator plain(view);
  EXPECT_EQ(plain.Allocate(tau, cmd, produced), AllocStatus::kOk);
}

// ---------------------------------------------------------------- version-1 files from 0.1

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string f;
  while (std::getline(s, f, ',')) out.push_back(f);
  return out;
}

TEST(LimitsVersion1, FilesMadeByVersion01LoadAndGiveTheSameCommands) {
  // tests/data/v1: tables written by thrustlut 0.1 (format 1) and its `allocate` output for the
  // same tau rows. Today's loader converts c to T~; the commands must agree to round-off.
  constexpr double kV1Agreement = 1e-12;  // relative to max(1, |value|): P tau + V2 c vs stored T~
  const std::string dir = std::string(THRUSTLUT_SOURCE_DIR) + "/tests/gen/data/v1/";
  for (const char* name : {"kajiwara2009-9", "quad-azimuth-7"}) {
    const Table t = LoadTable(dir + name + ".h5");
    EXPECT_EQ(t.loaded_version, 1);
    const test::CommandResult r =
        test::Run(test::Exe() + " allocate " + test::Q(dir + name + ".h5"), test::ReadFile(dir + "tau.csv"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::stringstream now(r.out), then(test::ReadFile(dir + name + ".commands.csv"));
    std::string a, b;
    std::getline(now, a);
    std::getline(then, b);
    long rows = 0;
    double worst = 0.0;
    while (std::getline(then, b)) {
      ASSERT_TRUE(static_cast<bool>(std::getline(now, a)));
      const std::vector<std::string> fa = Fields(a), fb = Fields(b);
      ASSERT_EQ(fa.size(), fb.size() + 3) << "v2 appends X_out, Y_out, N_out";
      EXPECT_EQ(fa[3], fb[3]) << "status, row " << rows;
      for (size_t q = 4; q + 4 < fb.size(); q += 5) {
        // Per thruster: tx, ty, thrust, angle, speed. A thrust at round-off level (1e-17) has a
        // round-off direction and a speed sqrt(T / k) of 1e-9: compare the angle only for a real
        // thrust, and the speed through k n^2 = T.
        const double thrust = std::stod(fb[q + 2]);
        for (size_t k : {q, q + 1, q + 2}) {
          worst = std::max(worst, std::fabs(std::stod(fa[k]) - std::stod(fb[k])) / std::max(1.0, std::fabs(std::stod(fb[k]))));
        }
        if (thrust > 1e-9) {
          worst = std::max(worst, std::fabs(std::stod(fa[q + 3]) - std::stod(fb[q + 3])));
        }
        const double na = std::stod(fa[q + 4]), nb = std::stod(fb[q + 4]);
        worst = std::max(worst, std::fabs(na * na - nb * nb) / std::max(1.0, nb * nb));
      }
      ++rows;
    }
    EXPECT_EQ(rows, 500);
    EXPECT_LE(worst, kV1Agreement) << name;
  }
}

}  // namespace
}  // namespace thrustlut
