// Runtime allocator (issue 3): force reproduced exactly, sectors always held, the table's optimum at
// its nodes, documented behaviour on special inputs, idle hold, and the same commands from a
// generated header and from the HDF5 file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "kajiwara2009.hpp"
#include "quad_azimuth.hpp"
#include "thrustlut/accuracy.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

// T~ = P tau + V2 c with A V2 = 0 and A P = I: the force error is round-off of a few products.
constexpr double kForceTolerance = 1e-12;  // relative, |A T~ - tau| / |tau|
// Commanded angles are clamped into the sector; the raw half-planes hold up to round-off.
constexpr double kSectorTolerance = 1e-12;  // rad
constexpr double kHalfPlaneTolerance = 1e-12;  // (G T~)_i / |tau|
constexpr long kSamples = 10000;
constexpr std::uint64_t kSeed = 20261213;

struct Fixture {
  const char* name;
  TableData data;  // from the generated header
  const char* h5;  // the HDF5 file of the same table
};

const Fixture kFixtures[] = {
    {"kajiwara2009", tables::kajiwara2009::kTable, KAJIWARA_H5},
    {"quad_azimuth", tables::quad_azimuth::kTable, QUAD_H5},
};

class RuntimeProperty : public ::testing::TestWithParam<Fixture> {
 protected:
  void SetUp() override {
    table_ = LoadTable(GetParam().h5);
    TableCheck check;
    view_ = TableView::Create(GetParam().data, &check);
    ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
  }

  // The mounting-frame forces of the commands, (T~1x, T~1y, ...).
  Eigen::VectorXd Forces(const ThrusterCommand* cmd) const {
    const int n = view_.thrusters();
    Eigen::VectorXd t(2 * n);
    for (int i = 0; i < n; ++i) {
      t(2 * i) = cmd[i].tx;
      t(2 * i + 1) = cmd[i].ty;
    }
    return t;
  }

  // |A T~ - tau| / |tau| for the commands (A from the HDF5 file of the same table).
  double ForceError(const double tau[3], const ThrusterCommand* cmd) const {
    const Eigen::VectorXd t = Forces(cmd);
    // Scale first so that tau = 1e300 does not overflow the norms.
    const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
    const double s = tv.cwiseAbs().maxCoeff();
    return (table_.A * (t / s) - tv / s).norm() / (tv / s).norm();
  }

  double HalfPlaneViolation(const double tau[3], const ThrusterCommand* cmd) const {
    const Eigen::VectorXd t = Forces(cmd);
    // The largest component, not the norm: the norm's squares underflow at |tau| = 1e-300.
    const double s = Eigen::Vector3d(tau[0], tau[1], tau[2]).cwiseAbs().maxCoeff();
    return (table_.G * (t / s)).maxCoeff();
  }

  void ExpectInSectors(const ThrusterCommand* cmd) const {
    for (int i = 0; i < view_.thrusters(); ++i) {
      EXPECT_LE(std::fabs(cmd[i].theta), view_.data().max_swing[i] + kSectorTolerance) << "thruster " << i;
    }
  }

  Table table_;
  TableView view_;
};

TEST_P(RuntimeProperty, InsideTheBoxForceIsExactAndSectorsHold) {
  Allocator allocator(view_);
  Random rng(kSeed);
  ThrusterCommand cmd[kMaxThrusters];
  double worst_force = 0.0;
  double worst_plane = -1.0;
  for (long s = 0; s < kSamples; ++s) {
    const double tau[3] = {rng.Uniform(view_.lower(0), view_.upper(0)), rng.Uniform(view_.lower(1), view_.upper(1)),
                           rng.Uniform(view_.lower(2), view_.upper(2))};
    ASSERT_EQ(allocator.Allocate(tau, cmd), AllocStatus::kOk) << "seed " << kSeed << " sample " << s;
    worst_force = std::max(worst_force, ForceError(tau, cmd));
    worst_plane = std::max(worst_plane, HalfPlaneViolation(tau, cmd));
    ExpectInSectors(cmd);
  }
  EXPECT_LE(worst_force, kForceTolerance) << "seed " << kSeed;
  EXPECT_LE(worst_plane, kHalfPlaneTolerance) << "seed " << kSeed;
}

TEST_P(RuntimeProperty, SmallDemandsHaveNoForceErrorFloor) {
  // docs/allocation.md#small-demands: tiny demands are blended at beta tau and divided by beta, so
  // the relative force error stays at round-off however small tau is (down to normal doubles).
  Allocator allocator(view_);
  Random rng(kSeed + 7);
  ThrusterCommand cmd[kMaxThrusters];
  for (const double magnitude : {1e-4, 1e-8, 1e-150, 1e-300}) {
    double worst_force = 0.0;
    for (long s = 0; s < 2000; ++s) {
      const double tau[3] = {magnitude * rng.Uniform(view_.lower(0), view_.upper(0)),
                             magnitude * rng.Uniform(view_.lower(1), view_.upper(1)),
                             magnitude * rng.Uniform(view_.lower(2), view_.upper(2))};
      ASSERT_EQ(allocator.Allocate(tau, cmd), AllocStatus::kOk) << "magnitude " << magnitude << " sample " << s;
      worst_force = std::max(worst_force, ForceError(tau, cmd));
      EXPECT_LE(HalfPlaneViolation(tau, cmd), kHalfPlaneTolerance);
      ExpectInSectors(cmd);
    }
    EXPECT_LE(worst_force, kForceTolerance) << "magnitude " << magnitude << ", seed " << kSeed + 7;
  }
}

TEST_P(RuntimeProperty, OutsideTheBoxScaledForceIsExactAndSectorsHold) {
  Allocator allocator(view_);
  Random rng(kSeed + 1);
  ThrusterCommand cmd[kMaxThrusters];
  double worst_force = 0.0;
  for (long s = 0; s < kSamples; ++s) {
    // A random direction pushed out of the box by a factor up to 100.
    double tau[3] = {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    double inside = 1e300;
    for (int a = 0; a < 3; ++a) {
      if (tau[a] != 0.0) inside = std::min(inside, (tau[a] > 0 ? view_.upper(a) : view_.lower(a)) / tau[a]);
    }
    const double factor = inside * (1.0 + 99.0 * rng.Uniform()) * 1.0000001;
    for (double& v : tau) v *= factor;
    ASSERT_EQ(allocator.Allocate(tau, cmd), AllocStatus::kScaled) << "seed " << kSeed + 1 << " sample " << s;
    worst_force = std::max(worst_force, ForceError(tau, cmd));
    EXPECT_LE(HalfPlaneViolation(tau, cmd), kHalfPlaneTolerance);
    ExpectInSectors(cmd);
  }
  EXPECT_LE(worst_force, kForceTolerance) << "seed " << kSeed + 1;
}

TEST_P(RuntimeProperty, AtGridNodesTheStoredOptimumIsReturned) {
  const Allocator allocator(view_);
  const TableData& d = view_.data();
  const int w = 2 * d.thrusters;
  double t[2 * kMaxThrusters];
  long k = 0;
  for (int ix = 0; ix < d.size_x; ++ix) {
    for (int iy = 0; iy < d.size_y; ++iy) {
      for (int in = 0; in < d.size_n; ++in, ++k) {
        const double tau[3] = {d.axis_x[ix], d.axis_y[iy], d.axis_n[in]};
        ASSERT_EQ(allocator.Forces(tau, t), AllocStatus::kOk);
        ASSERT_EQ(std::memcmp(t, d.T + k * w, sizeof(double) * w), 0) << "node " << ix << "," << iy << "," << in;
      }
    }
  }
}

TEST_P(RuntimeProperty, GeneratedHeaderAndHdf5GiveBitIdenticalCommands) {
  TableCheck check;
  const TableView from_file = TableView::Create(table_.Data(), &check);
  ASSERT_TRUE(check.ok());
  Allocator a(view_);
  Allocator b(from_file);
  Random rng(kSeed + 2);
  ThrusterCommand ca[kMaxThrusters];
  ThrusterCommand cb[kMaxThrusters];
  for (long s = 0; s < 2000; ++s) {
    double tau[3] = {rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-3, 3)};
    if (s % 97 == 0) tau[s % 3] = std::numeric_limits<double>::quiet_NaN();
    ASSERT_EQ(a.Allocate(tau, ca), b.Allocate(tau, cb));
    for (int i = 0; i < view_.thrusters(); ++i) {
      ASSERT_EQ(std::memcmp(&ca[i].tx, &cb[i].tx, 6 * sizeof(double)), 0) << "sample " << s << " thruster " << i;
      ASSERT_EQ(ca[i].held, cb[i].held);
    }
  }
}

TEST_P(RuntimeProperty, PseudoinverseReproducesForceAndIgnoresSectors) {
  Allocator allocator(view_);
  Random rng(kSeed + 3);
  ThrusterCommand cmd[kMaxThrusters];
  bool left_a_sector = false;
  for (long s = 0; s < 1000; ++s) {
    const double tau[3] = {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    ASSERT_EQ(allocator.AllocatePinv(tau, cmd), AllocStatus::kOk);
    EXPECT_LE(ForceError(tau, cmd), kForceTolerance);
    for (int i = 0; i < view_.thrusters(); ++i) {
      EXPECT_LE(std::fabs(cmd[i].theta), M_PI);
      left_a_sector = left_a_sector || std::fabs(cmd[i].theta) > view_.data().max_swing[i] + 1e-3;
    }
  }
  EXPECT_TRUE(left_a_sector) << "the pseudoinverse should point some thruster outside its sector";
}

INSTANTIATE_TEST_SUITE_P(Tables, RuntimeProperty, ::testing::ValuesIn(kFixtures),
                         [](const ::testing::TestParamInfo<Fixture>& i) { return std::string(i.param.name); });

// Sub-optimality of the paper's 33^3 table on [-1, 1]^3 against the exact QP (issue 3: an
// independent estimate gives mean 8e-5 and p99 1e-3; worse means a bug).
TEST(RuntimeAccuracy, PaperTableSuboptimalityBounds) {
  const Table table = LoadTable(KAJIWARA_H5);
  AccuracyOptions options;
  options.samples = kSamples;
  options.seed = kSeed;
  const AccuracyReport r = EvaluateAccuracy(table, options);
  EXPECT_LT(r.suboptimality_mean, 2e-4) << "seed " << kSeed;
  EXPECT_LT(r.suboptimality_p99, 3e-3) << "seed " << kSeed;
  EXPECT_GE(r.suboptimality_mean, 0.0) << "the table cannot beat the exact optimum";
  EXPECT_GE(r.suboptimality_max, 0.0);
  EXPECT_LE(r.max_force_error, kForceTolerance);
  EXPECT_LE(r.max_sector_violation, kSectorTolerance);
}

class RuntimeSpecialInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    view_ = TableView::Create(tables::kajiwara2009::kTable);
    ASSERT_TRUE(view_.valid());
  }
  TableView view_;
};

TEST_F(RuntimeSpecialInputs, NanAndInfinityAreInvalidZeroThrustAnglesHeld) {
  Allocator allocator(view_);
  const double start[3] = {0.3, -0.2, 0.1};
  allocator.SetAngles(start);
  const double kNan = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  const double bad[] = {kNan, kInf, -kInf};
  for (double v : bad) {
    for (int axis = 0; axis < 3; ++axis) {
      double tau[3] = {0.5, 0.5, 0.5};
      tau[axis] = v;
      ThrusterCommand cmd[kMaxThrusters];
      EXPECT_EQ(allocator.Allocate(tau, cmd), AllocStatus::kInvalid);
      EXPECT_EQ(allocator.AllocatePinv(tau, cmd), AllocStatus::kInvalid);
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(cmd[i].thrust, 0.0);
        EXPECT_EQ(cmd[i].tx, 0.0);
        EXPECT_EQ(cmd[i].ty, 0.0);
        EXPECT_EQ(cmd[i].speed, 0.0);
        EXPECT_EQ(cmd[i].theta, start[i]);
        EXPECT_TRUE(cmd[i].held);
        EXPECT_EQ(allocator.last_angle(i), start[i]);
      }
    }
  }
}

TEST_F(RuntimeSpecialInputs, HugeTauIsScaledAndStaysExact) {
  Allocator allocator(view_);
  const Table table = LoadTable(KAJIWARA_H5);
  for (double big : {1e300, -1e300, 1e200}) {
    const double tau[3] = {big, 0.25 * big, -0.5 * big};
    ThrusterCommand cmd[kMaxThrusters];
    ASSERT_EQ(allocator.Allocate(tau, cmd), AllocStatus::kScaled);
    Eigen::VectorXd t(6);
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(std::isfinite(cmd[i].thrust) && std::isfinite(cmd[i].theta) && std::isfinite(cmd[i].speed));
      EXPECT_LE(std::fabs(cmd[i].theta), view_.data().max_swing[i] + kSectorTolerance);
      t(2 * i) = cmd[i].tx / big;
      t(2 * i + 1) = cmd[i].ty / big;
    }
    const Eigen::Vector3d tv(tau[0] / big, tau[1] / big, tau[2] / big);
    EXPECT_LE((table.A * t - tv).norm() / tv.norm(), kForceTolerance);
  }
}

TEST_F(RuntimeSpecialInputs, DenormalTauIsOkFiniteAndInsideTheSectors) {
  // Subnormal numbers carry few significant bits: the force is exact only to the precision the
  // input itself has (documented), but the call must stay well-defined.
  Allocator allocator(view_);
  const double tiny = std::numeric_limits<double>::denorm_min();
  for (double v : {tiny, 1e-310, -3e-320}) {
    const double tau[3] = {v, -v, v};
    ThrusterCommand cmd[kMaxThrusters];
    ASSERT_EQ(allocator.Allocate(tau, cmd), AllocStatus::kOk);
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(std::isfinite(cmd[i].thrust) && std::isfinite(cmd[i].theta) && std::isfinite(cmd[i].speed));
      EXPECT_LE(std::fabs(cmd[i].theta), view_.data().max_swing[i] + kSectorTolerance);
      EXPECT_LE(cmd[i].thrust, 1e-300);
    }
  }
}

TEST_F(RuntimeSpecialInputs, ZeroTauHoldsEveryAngle) {
  Allocator allocator(view_);
  const double start[3] = {0.5, -0.7, 1.2};
  allocator.SetAngles(start);
  const double tau[3] = {0.0, 0.0, 0.0};
  ThrusterCommand cmd[kMaxThrusters];
  ASSERT_EQ(allocator.Allocate(tau, cmd), AllocStatus::kOk);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(cmd[i].thrust, 0.0);
    EXPECT_TRUE(cmd[i].held);
    EXPECT_EQ(cmd[i].theta, start[i]);
  }
}

TEST_F(RuntimeSpecialInputs, IdleHoldHoldsRoundOffButNotRealLowThrust) {
  Allocator allocator(view_);
  const double start[3] = {0.4, -0.3, 0.9};
  allocator.SetAngles(start);
  ThrusterCommand cmd[kMaxThrusters];
  // Thruster 1 at full thrust; thruster 2 exactly idle; thruster 3 at 1e-6 of full thrust.
  const double t1[6] = {1.0, 0.0, 0.0, 0.0, 1e-6 * std::cos(0.2), 1e-6 * std::sin(0.2)};
  allocator.ConvertThrust(t1, true, cmd);
  EXPECT_FALSE(cmd[0].held);
  EXPECT_EQ(cmd[0].theta, 0.0);
  EXPECT_TRUE(cmd[1].held);
  EXPECT_EQ(cmd[1].theta, start[1]) << "an exactly idle thruster keeps its last angle";
  EXPECT_FALSE(cmd[2].held) << "1e-6 of full thrust is a real command, not round-off";
  EXPECT_NEAR(cmd[2].theta, 0.2, 1e-12);
  // Round-off in a thruster's force (atan2 of -1e-17, +1e-17 would be 3 pi / 4) is held too.
  const double t2[6] = {1.0, 0.0, -1e-17, 1e-17, 0.5, 0.0};
  allocator.ConvertThrust(t2, true, cmd);
  EXPECT_TRUE(cmd[1].held);
  EXPECT_EQ(cmd[1].theta, start[1]);
  EXPECT_EQ(cmd[2].theta, 0.0);
  EXPECT_EQ(allocator.last_angle(2), 0.0);
}

TEST(RuntimeTableView, GeneratedTablesAreValidUniformAndComplete) {
  for (const Fixture& f : kFixtures) {
    TableCheck check;
    const TableView v = TableView::Create(f.data, &check);
    ASSERT_TRUE(check.ok()) << f.name;
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(v.uniform(a)) << f.name << " axis " << a;
    // Their grids' nodes map onto their indices exactly: the cell is found with no comparison.
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(v.exact_cells(a)) << f.name << " axis " << a;
    EXPECT_FALSE(v.has_nonoptimal());
  }
}

// A valid two-thruster box table of zeros over the given axes (for the cell-search tests).
struct ZeroBox {
  ZeroBox(const double* x, int nx, const double* y, int ny, const double* n, int nn)
      : T(static_cast<size_t>(nx) * ny * nn * 2 * 2, 0.0) {
    d.thrusters = 2;
    d.size_x = nx;
    d.size_y = ny;
    d.size_n = nn;
    d.axis_x = x;
    d.axis_x_length = nx;
    d.axis_y = y;
    d.axis_y_length = ny;
    d.axis_n = n;
    d.axis_n_length = nn;
    d.T = T.data();
    d.T_length = static_cast<long>(T.size());
    d.A = A;
    d.A_length = std::size(A);
    d.P = P;
    d.P_length = std::size(P);
    d.mount_angle = mount;
    d.mount_angle_length = 2;
    d.max_swing = swing;
    d.max_swing_length = 2;
    d.thrust_coefficient = k;
    d.thrust_coefficient_length = 2;
  }
  ZeroBox(const ZeroBox&) = delete;
  ZeroBox& operator=(const ZeroBox&) = delete;
  std::vector<double> T;
  double A[3 * 4] = {};
  double P[4 * 3] = {};
  double mount[2] = {0.0, 0.0};
  double swing[2] = {1.0, 1.0};
  double k[2] = {1.0, 1.0};
  TableData d;
};

TEST(RuntimeTableView, LocateMatchesBruteForceOnUniformAndNonUniformAxes) {
  const double uniform[] = {-1.0, -0.5, 0.0, 0.5, 1.0};
  const double skewed[] = {-3.0, -0.25, 0.0, 0.125, 0.5, 4.0};
  const double two[] = {-1.0, 1.0};
  const ZeroBox box(uniform, 5, skewed, 6, two, 2);
  TableCheck check;
  const TableView v = TableView::Create(box.d, &check);
  ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
  EXPECT_TRUE(v.uniform(0));
  EXPECT_FALSE(v.uniform(1));
  Random rng(kSeed + 4);
  for (int a = 0; a < 2; ++a) {
    const double* axis = a == 0 ? uniform : skewed;
    const int size = a == 0 ? 5 : 6;
    std::vector<double> probes(axis, axis + size);  // exact nodes
    for (int s = 0; s < 2000; ++s) probes.push_back(rng.Uniform(axis[0], axis[size - 1]));
    for (double x : probes) {
      int i = -1;
      double t = -1;
      v.Locate(a, x, &i, &t);
      int want = 0;
      while (want < size - 2 && x >= axis[want + 1]) ++want;  // brute force
      ASSERT_EQ(i, want) << "axis " << a << " x = " << x;
      ASSERT_GE(t, 0.0);
      ASSERT_LE(t, 1.0);
      EXPECT_NEAR(axis[i] + t * (axis[i + 1] - axis[i]), x, 1e-15 * (axis[size - 1] - axis[0]));
    }
  }
}

// The three ways a uniform axis finds its cell (table_view.hpp Locate): by the product with the
// reciprocal step, by the quotient, or by settling against the nodes; which applies is decided by
// whether every node maps onto its own index exactly. On each: a node gives its index and fraction
// 0 exactly (the top end: the last cell, fraction 1), so stored values come back bit for bit; any
// other value lands in a cell that holds it up to round-off (just below a node, the product may
// round onto the node: then the next cell with fraction 0, the same point).
TEST(RuntimeTableView, UniformAxesFindTheirCellByProductQuotientOrSettling) {
  auto evenly = [](double lo, double hi, int n) {
    std::vector<double> v(static_cast<size_t>(n));
    const double step = (hi - lo) / (n - 1);
    for (int i = 0; i < n; ++i) v[static_cast<size_t>(i)] = lo + i * step;
    v.back() = hi;
    return v;
  };
  const std::vector<double> product = evenly(-1.0, 1.0, 5);    // (v - lo) * (1 / step) exact
  const std::vector<double> quotient = evenly(-1.1, 2.3, 7);   // only (v - lo) / step exact
  const std::vector<double> settled = evenly(-0.3, 0.7, 11);   // neither: compared with the nodes
  const ZeroBox box(product.data(), 5, quotient.data(), 7, settled.data(), 11);
  TableCheck check;
  const TableView v = TableView::Create(box.d, &check);
  ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
  for (int a = 0; a < 3; ++a) EXPECT_TRUE(v.uniform(a)) << a;
  EXPECT_TRUE(v.exact_cells(0));
  EXPECT_TRUE(v.exact_cells(1));
  EXPECT_FALSE(v.exact_cells(2));
  Random rng(kSeed + 9);
  for (int a = 0; a < 3; ++a) {
    const std::vector<double>& axis = a == 0 ? product : a == 1 ? quotient : settled;
    const int size = static_cast<int>(axis.size());
    const double span = axis.back() - axis.front();
    for (int node = 0; node < size; ++node) {
      int i = -1;
      double t = -1.0;
      v.Locate(a, axis[static_cast<size_t>(node)], &i, &t);
      EXPECT_EQ(i, std::min(node, size - 2)) << "axis " << a << " node " << node;
      EXPECT_EQ(t, node == size - 1 ? 1.0 : 0.0) << "axis " << a << " node " << node;
    }
    std::vector<double> probes;
    for (double x : axis) {
      probes.push_back(std::nextafter(x, -std::numeric_limits<double>::infinity()));
      probes.push_back(std::nextafter(x, std::numeric_limits<double>::infinity()));
    }
    for (int s = 0; s < 4000; ++s) probes.push_back(rng.Uniform(axis.front(), axis.back()));
    for (double x : probes) {
      int i = -1;
      double t = -1.0;
      v.Locate(a, x, &i, &t);
      ASSERT_GE(i, 0);
      ASSERT_LE(i, size - 2);
      ASSERT_GE(t, 0.0);
      ASSERT_LE(t, 1.0);
      const double lo = axis[static_cast<size_t>(i)], hi = axis[static_cast<size_t>(i) + 1];
      const double clamped = std::clamp(x, axis.front(), axis.back());
      EXPECT_NEAR(lo + t * (hi - lo), clamped, 1e-15 * span) << "axis " << a << " x = " << x;
      // The cell holds x, or x is within round-off of the cell's end it was placed at.
      EXPECT_TRUE((clamped >= lo && clamped <= hi) || (t == 0.0 && lo - clamped <= 1e-15 * span) ||
                  (t == 1.0 && clamped - hi <= 1e-15 * span))
          << "axis " << a << " x = " << x << " cell " << i;
    }
  }
}

TEST(RuntimeTableView, EveryRuleIsReportedWithItsArray) {
  const TableData good = tables::kajiwara2009::kTable;
  ASSERT_TRUE(TableView::Validate(good).ok());
  auto expect = [](const TableData& d, TableError e, const std::string& field) {
    TableCheck check;
    const TableView v = TableView::Create(d, &check);
    EXPECT_FALSE(v.valid());
    EXPECT_EQ(check.error, e) << ToString(check.error);
    EXPECT_EQ(std::string(check.field), field);
  };
  TableData d = good;
  d.thrusters = 17;
  expect(d, TableError::kThrusterCount, "layout");
  d = good;
  d.size_y = 1;
  expect(d, TableError::kAxisTooShort, "grid/Y");
  std::vector<double> axis(tables::kajiwara2009::kAxisX, tables::kajiwara2009::kAxisX + 33);
  std::swap(axis[3], axis[4]);
  d = good;
  d.axis_x = axis.data();
  expect(d, TableError::kAxisNotIncreasing, "grid/X");
  std::vector<double> positive(axis.size());
  for (size_t i = 0; i < positive.size(); ++i) positive[i] = 1.0 + static_cast<double>(i);
  d = good;
  d.axis_n = positive.data();
  expect(d, TableError::kAxisExcludesZero, "grid/N");
  std::vector<double> forces(tables::kajiwara2009::kT, tables::kajiwara2009::kT + 33 * 33 * 33 * 6);
  forces[12345] = std::numeric_limits<double>::quiet_NaN();
  d = good;
  d.T = forces.data();
  TableCheck check = TableView::Validate(d);
  EXPECT_EQ(check.error, TableError::kNotFinite);
  EXPECT_EQ(std::string(check.field), "table/T");
  EXPECT_EQ(check.index, 12345);
  const double swing[3] = {1.0, 2.0, 1.0};
  d = good;
  d.max_swing = swing;
  expect(d, TableError::kMaxSwing, "layout/max_swing");
  const double k[3] = {10.0, 0.0, 10.0};
  d = good;
  d.thrust_coefficient = k;
  expect(d, TableError::kThrustCoefficient, "layout/thrust_coefficient");
  std::vector<std::int8_t> status(33 * 33 * 33, 0);
  status[7] = 5;
  d = good;
  d.status = status.data();
  expect(d, TableError::kStatusCode, "table/status");
  status[7] = 2;  // saturated, but no thruster is limited
  d = good;
  d.status = status.data();
  expect(d, TableError::kSaturatedUnlimited, "table/status");
  const double bad_limit[3] = {1.0, std::numeric_limits<double>::quiet_NaN(), 1.0};
  d = good;
  d.max_thrust = bad_limit;
  expect(d, TableError::kMaxThrust, "layout/max_thrust");
  const double bad_idle[3] = {0.0, -1.0, 0.0};
  d = good;
  d.idle_thrust = bad_idle;
  expect(d, TableError::kIdleThrust, "layout/idle_thrust");
  d = good;
  d.saturation = 3;
  expect(d, TableError::kSaturationPolicy, "saturation_policy");
  d = good;
  d.A = nullptr;
  expect(d, TableError::kNullPointer, "allocation/A");
}

// Sizes that disagree with the buffers' lengths are refused before any element is read (issue 11):
// each case below would read past a buffer if the view trusted the declared sizes.
TEST(RuntimeTableView, DeclaredSizesMustMatchTheBufferLengths) {
  const TableData good = tables::kajiwara2009::kTable;
  ASSERT_EQ(good.T_length, static_cast<std::size_t>(33 * 33 * 33 * 6));
  auto expect = [](const TableData& d, const std::string& field) {
    TableCheck check;
    const TableView v = TableView::Create(d, &check);
    EXPECT_FALSE(v.valid());
    EXPECT_EQ(check.error, TableError::kBufferSize) << field << ": " << ToString(check.error);
    EXPECT_EQ(std::string(check.field), field);
    EXPECT_STREQ(ToString(TableError::kBufferSize), "declared size does not match the buffer length");
  };
  TableData d = good;
  d.size_x = 34;  // one more grid point than the axis buffer holds
  expect(d, "grid/X");
  d = good;
  d.T_length -= 1;
  expect(d, "table/T");
  d = good;
  d.status_length = 10;
  expect(d, "table/status");
  d = good;
  d.thrusters = 4;  // A, P and the per-thruster arrays hold 3 thrusters
  d.T_length = 33 * 33 * 33 * 8;
  expect(d, "allocation/A");
  d = good;
  d.max_thrust = nullptr;  // an absent optional array must have length 0
  expect(d, "layout/max_thrust");
  d = good;
  d.idle_thrust_length = 2;
  expect(d, "layout/idle_thrust");
  // An axis touching 0 only at its end: a demand beyond it cannot be scaled in along its ray.
  std::vector<double> from_zero(tables::kajiwara2009::kAxisX, tables::kajiwara2009::kAxisX + 33);
  for (double& v : from_zero) v += 1.0;
  d = good;
  d.axis_x = from_zero.data();
  EXPECT_EQ(TableView::Validate(d).error, TableError::kAxisExcludesZero);
  // Sizes whose product overflows: refused before the product is used (or any element read).
  d = good;
  d.size_x = d.size_y = d.size_n = std::numeric_limits<int>::max();
  d.axis_x_length = d.axis_y_length = d.axis_n_length = static_cast<std::size_t>(std::numeric_limits<int>::max());
  expect(d, "table/T");
  EXPECT_EQ(TableView::NodeCount(d), -1);
  d = good;
  d.size_x = -5;
  EXPECT_EQ(TableView::NodeCount(d), -1);
}

// Found by tests/fuzz/fuzz_table_view (corpus files regression-*): demands that are finite but
// beyond what the table's scale can represent. They gave NaN commands with status ok or scaled (box
// table: tau scaled in by a subnormal factor, forces scaled back by its infinite inverse; shell
// table: tau_a / S_a overflowed, and the NaN face coordinate reached an int conversion, undefined
// behaviour). Now: status invalid, zero thrust, angles held, produced force 0.
struct TinyTable {
  // Two thrusters; box X, Y, N in [-0.01, 0.01]; shells: one shell at 0.01, S_a = 0.01.
  double axis[2] = {-0.01, 0.01};
  double face[2] = {-1.0, 1.0};
  double shell[1] = {0.01};
  double scale[3] = {0.01, 0.01, 0.01};
  double T[6 * 2 * 2 * 4] = {};
  double A[3 * 4] = {1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0};
  double P[4 * 3] = {2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0};
  double mount[2] = {-3.141592653589793, 0.0};
  double swing[2] = {0.0016, 1.0};
  double k[2] = {0.01, 0.01};
  TableData Box() {
    for (double& t : T) t = 0.5;
    TableData d;
    d.thrusters = 2;
    d.size_x = d.size_y = d.size_n = 2;
    d.axis_x = d.axis_y = d.axis_n = axis;
    d.axis_x_length = d.axis_y_length = d.axis_n_length = 2;
    d.T = T;
    d.T_length = 2 * 2 * 2 * 4;
    d.A = A;
    d.A_length = std::size(A);
    d.P = P;
    d.P_length = std::size(P);
    d.mount_angle = mount;
    d.max_swing = swing;
    d.thrust_coefficient = k;
    d.mount_angle_length = d.max_swing_length = d.thrust_coefficient_length = 2;
    return d;
  }
  TableData Shells() {
    TableData d = Box();
    for (double& t : T) t = 0.0;
    d.grid_kind = 1;
    d.face_points = 2;
    d.face_axis = face;
    d.face_axis_length = 2;
    d.shell_count = 1;
    d.shells = shell;
    d.shells_length = 1;
    d.scale = scale;
    d.scale_length = 3;
    d.T_length = std::size(T);
    return d;
  }
};

void ExpectInvalidAndHeld(Allocator& allocator, const double tau[3]) {
  const double held[2] = {0.001, -0.5};
  allocator.SetAngles(held);
  ThrusterCommand cmd[kMaxThrusters];
  double produced[3] = {1.0, 1.0, 1.0};
  EXPECT_EQ(allocator.Allocate(tau, cmd, produced), AllocStatus::kInvalid);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(cmd[i].thrust, 0.0);
    EXPECT_EQ(cmd[i].speed, 0.0);
    EXPECT_TRUE(cmd[i].held);
    EXPECT_EQ(cmd[i].theta, held[i]);
    EXPECT_EQ(allocator.last_angle(i), held[i]);
  }
  for (double p : produced) EXPECT_EQ(p, 0.0);
}

TEST(RuntimeAllocator, DemandsBeyondTheTablesRangeAreInvalidNotNaN) {
  constexpr double kMax = std::numeric_limits<double>::max();
  const double huge[3] = {kMax, -kMax, kMax};
  TinyTable tiny;
  TableCheck check;
  const TableView box = TableView::Create(tiny.Box(), &check);
  ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
  Allocator a(box);
  ExpectInvalidAndHeld(a, huge);
  ThrusterCommand cmd[kMaxThrusters];
  EXPECT_EQ(a.AllocatePinv(huge, cmd), AllocStatus::kInvalid);  // P tau = 2 (max - max + max): inf
  const double fine[3] = {0.005, 0.0, 0.0};
  // A finite answer again. The tiny table's forces (45 deg) leave thruster 1's 0.0016 rad sector,
  // so they are projected into it and the status says the force is not the table's.
  EXPECT_EQ(a.Allocate(fine, cmd), AllocStatus::kInfeasible);
  TinyTable tiny_shells;
  const TableView shells = TableView::Create(tiny_shells.Shells(), &check);
  ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
  Allocator b(shells);
  ExpectInvalidAndHeld(b, huge);
  const double large[3] = {1e307, 0.0, 0.0};  // 1e307 / 0.01 overflows the cube norm
  ExpectInvalidAndHeld(b, large);
}

TEST(RuntimeTableView, AxesWithAnInfiniteSpanAreRefusedAndSubnormalStepsSearched) {
  TinyTable tiny;
  TableData d = tiny.Box();
  const double wide[2] = {-std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  d.axis_y = wide;  // max - min overflows: cell fractions would be NaN
  TableCheck check = TableView::Validate(d);
  EXPECT_EQ(check.error, TableError::kAxisNotIncreasing);
  EXPECT_EQ(std::string(check.field), "grid/Y");
  const double subnormal[2] = {-std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::denorm_min()};
  d = tiny.Box();
  d.axis_n = subnormal;  // 1 / step overflows: the O(1) formula cannot be used
  const TableView v = TableView::Create(d, &check);
  ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
  EXPECT_FALSE(v.uniform(2));
  int i = -1;
  double t = -1.0;
  v.Locate(2, std::numeric_limits<double>::denorm_min(), &i, &t);
  EXPECT_EQ(i, 0);
  EXPECT_EQ(t, 1.0);
  v.Locate(2, 0.0, &i, &t);
  EXPECT_EQ(i, 0);
  EXPECT_EQ(t, 0.5);
  v.Locate(0, std::numeric_limits<double>::quiet_NaN(), &i, &t);  // defined: the first cell
  EXPECT_EQ(i, 0);
}

TEST(RuntimeTableView, InfeasibleNodesAreReportedWhenUsed) {
  const TableData good = tables::kajiwara2009::kTable;
  std::vector<std::int8_t> status(33 * 33 * 33, 0);
  const long node = (16L * 33 + 16) * 33 + 20;  // (X, Y, N) = (0, 0, 0.25)
  status[static_cast<size_t>(node)] = static_cast<std::int8_t>(NodeStatus::kInfeasible);
  TableData d = good;
  d.status = status.data();
  const TableView v = TableView::Create(d);
  ASSERT_TRUE(v.valid());
  EXPECT_TRUE(v.has_nonoptimal());
  Allocator allocator(v);
  ThrusterCommand cmd[kMaxThrusters];
  const double on[3] = {0.0, 0.0, 0.25};
  EXPECT_EQ(allocator.Allocate(on, cmd), AllocStatus::kInfeasible);
  const double near[3] = {0.01, -0.01, 0.26};
  EXPECT_EQ(allocator.Allocate(near, cmd), AllocStatus::kInfeasible);
  const double far[3] = {0.5, 0.5, -0.5};
  EXPECT_EQ(allocator.Allocate(far, cmd), AllocStatus::kOk);
  const double next_node[3] = {0.0, 0.0, 0.3125};  // the neighbouring node: weight 0 on the bad one
  EXPECT_EQ(allocator.Allocate(next_node, cmd), AllocStatus::kOk);
}

TEST(RuntimeAllocator, DefaultOptionsAreValid) {
  const char* why = nullptr;
  EXPECT_TRUE(AllocatorOptions{}.IsValid(&why));
  AllocatorOptions bad;
  bad.idle_fraction = -1.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(std::string(why).find("idle_fraction"), std::string::npos);
}

}  // namespace
}  // namespace thrustlut
