// Shell tables (issue 10): exact in force at every magnitude, feasible, the stored optimum at every
// node, identical answers from both faces of an edge, limits and saturation with shells, header =
// HDF5, and the loader's refusals of malformed shell geometry.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "kajiwara2009_shells.hpp"
#include "quad_azimuth_limited_shells.hpp"
#include "quad_azimuth_shells.hpp"
#include "test_util.hpp"
#include "thrustlut/accuracy.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

constexpr std::uint64_t kSeed = 20261217;
/// Blended forces reproduce tau to the round-off of a 4- or 8-corner blend and a 3 x 2n product.
constexpr double kForceTolerance = 1e-12;
/// Sectors and limits hold to round-off (convex blends of feasible nodes).
constexpr double kFeasibleTolerance = 1e-12;
constexpr long kSamples = 10000;

struct Fixture {
  const char* name;
  const char* h5;
  const TableData* header;
};

const Fixture kFixtures[] = {
    {"kajiwara2009-shells", KAJIWARA_SHELLS_H5, &tables::kajiwara2009_shells::kTable},
    {"quad-azimuth-shells", QUAD_SHELLS_H5, &tables::quad_azimuth_shells::kTable},
    {"quad-azimuth-limited-shells", QUAD_LIMITED_SHELLS_H5, &tables::quad_azimuth_limited_shells::kTable},
};

class Shells : public ::testing::TestWithParam<Fixture> {
 protected:
  void SetUp() override {
    table_ = LoadTable(GetParam().h5);
    ASSERT_TRUE(table_.is_shells());
    TableCheck check;
    view_ = TableView::Create(table_.Data(), &check);
    ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
    ASSERT_TRUE(view_.shells());
  }

  // Checks one call: the status words, force exactness where claimed, sectors and limits, and the
  // produced force. Returns the status.
  AllocStatus Expect(Allocator& a, const double tau[3], const char* what) {
    ThrusterCommand cmd[kMaxThrusters];
    double produced[3];
    const AllocStatus st = a.Allocate(tau, cmd, produced);
    const int n = table_.thrusters();
    Eigen::VectorXd t(2 * n);
    for (int i = 0; i < n; ++i) {
      t(2 * i) = cmd[i].tx;
      t(2 * i + 1) = cmd[i].ty;
      EXPECT_LE(std::fabs(cmd[i].theta) - table_.max_swing[static_cast<size_t>(i)], kFeasibleTolerance) << what;
      if (table_.layout.thrusters[static_cast<size_t>(i)].limited()) {
        const double limit = table_.max_thrust[static_cast<size_t>(i)];
        EXPECT_LE((cmd[i].thrust - limit) / limit, kFeasibleTolerance) << what;
      }
    }
    const Eigen::Vector3d made = table_.A * t;
    const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
    EXPECT_LE((made - Eigen::Vector3d(produced[0], produced[1], produced[2])).norm(), kForceTolerance * std::max(1e-300, made.norm()))
        << what;
    if (st == AllocStatus::kOk) {
      EXPECT_LE((made - tv).norm(), kForceTolerance * tv.norm()) << what << " (" << tau[0] << ", " << tau[1] << ", "
                                                                  << tau[2] << ")";
    } else {
      EXPECT_EQ(st, AllocStatus::kSaturated) << what;
      EXPECT_TRUE(view_.limited()) << "only a limited table saturates";
    }
    return st;
  }

  double Scale(int a) const { return table_.scale_axes[a]; }
  Table table_;
  TableView view_;
};

TEST_P(Shells, TenThousandTauAtEveryMagnitudeAreExactAndFeasible) {
  std::cout << "seed " << kSeed << "\n";
  Allocator a(view_);
  Random rng(kSeed);
  long ok = 0;
  for (long s = 0; s < kSamples; ++s) {
    // Magnitudes from 1e-300 to 1e300 of the scale, uniform directions in the box.
    const double e = -300.0 + 600.0 * rng.Uniform();
    const double m = s % 5 == 0 ? std::pow(10.0, e) : (s % 5 == 1 ? 4.0 * rng.Uniform() : rng.Uniform());
    const double tau[3] = {m * Scale(0) * rng.Uniform(-1, 1), m * Scale(1) * rng.Uniform(-1, 1),
                           m * Scale(2) * rng.Uniform(-1, 1)};
    ok += Expect(a, tau, "random") == AllocStatus::kOk ? 1 : 0;
  }
  EXPECT_GT(ok, kSamples / 10);
  if (!view_.limited()) {
    EXPECT_EQ(ok, kSamples) << "without limits every magnitude is exact (no box, no scaled)";
  }
}

TEST_P(Shells, EdgesCornersNodesZerosAndExtremeScales) {
  Allocator a(view_);
  const double big = 1e300, tiny = 1e-300;
  std::vector<std::array<double, 3>> taus;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      for (double sn : {-1.0, 1.0}) {
        for (double m : {tiny, 0.37, 1.0, big}) taus.push_back({m * sx * Scale(0), m * sy * Scale(1), m * sn * Scale(2)});
        taus.push_back({0.5 * sx * Scale(0), 0.5 * sy * Scale(1), 0.2 * sn * Scale(2)});  // an X-Y edge
        taus.push_back({0.3 * sx * Scale(0), 0.1 * sy * Scale(1), 0.3 * sn * Scale(2)});  // an X-N edge
      }
    }
  }
  taus.push_back({0.0, 0.0, 0.0});
  taus.push_back({-0.0, 0.0, -0.0});
  taus.push_back({0.0, tiny, 0.0});
  taus.push_back({std::numeric_limits<double>::denorm_min(), 0.0, 0.0});
  for (const auto& t : taus) Expect(a, t.data(), "special");
  ThrusterCommand cmd[kMaxThrusters];
  const double zero[3] = {0.0, -0.0, 0.0};
  EXPECT_EQ(a.Allocate(zero, cmd), AllocStatus::kOk);
  for (int i = 0; i < table_.thrusters(); ++i) EXPECT_EQ(cmd[i].thrust, 0.0);
}

TEST_P(Shells, AtEveryNodeTheStoredForcesAreReturned) {
  const Allocator a(view_);
  const int w = 2 * table_.thrusters();
  double t[2 * kMaxThrusters];
  long checked = 0;
  for (long k = 0; k < table_.nodes(); k += 3) {
    const Eigen::Vector3d tau = table_.TauAt(k);
    const double tv[3] = {tau(0), tau(1), tau(2)};
    const AllocStatus st = a.Forces(tv, t);
    // A limited table's outermost shell may be saturated; the stored forces come back either way.
    ASSERT_TRUE(st == AllocStatus::kOk || st == AllocStatus::kSaturated);
    for (int j = 0; j < w; ++j) {
      ASSERT_NEAR(t[j], table_.T[static_cast<size_t>(k * w + j)], 1e-15 * std::max(1.0, tau.norm())) << "node " << k;
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST_P(Shells, SharedEdgeNodesAreBitIdenticalOnEveryFace) {
  const int m = static_cast<int>(table_.face_axis.size());
  const int K = static_cast<int>(table_.shells.size());
  const int w = 2 * table_.thrusters();
  long pairs = 0;
  for (int f = 0; f < 6; ++f) {
    for (int g = f + 1; g < 6; ++g) {
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) {
          const Eigen::Vector3d p = table_.FaceDirection(f, i, j);
          for (int i2 = 0; i2 < m; ++i2) {
            for (int j2 = 0; j2 < m; ++j2) {
              if (table_.FaceDirection(g, i2, j2) != p) continue;
              for (int k = 0; k < K; ++k) {
                const long a = table_.ShellIndex(f, i, j, k), b = table_.ShellIndex(g, i2, j2, k);
                ASSERT_EQ(std::memcmp(&table_.T[static_cast<size_t>(a * w)], &table_.T[static_cast<size_t>(b * w)],
                                      sizeof(double) * w),
                          0)
                    << "faces " << f << ", " << g;
                ++pairs;
              }
            }
          }
        }
      }
    }
  }
  // 12 edges of M nodes each (corners on three faces count three times).
  EXPECT_GE(pairs, 12L * (m - 2) * K);
}

TEST_P(Shells, TableCheckCertifiesEveryNode) {
  const CheckReport rep = CheckTable(table_, 50, kSeed);
  EXPECT_TRUE(rep.pass()) << rep.ToText();
}

TEST_P(Shells, HeaderAndHdf5GiveBitIdenticalCommands) {
  const TableView header = TableView::Create(*GetParam().header);
  ASSERT_TRUE(header.valid());
  ASSERT_TRUE(header.shells());
  Allocator a(view_), b(header);
  Random rng(kSeed + 1);
  ThrusterCommand ca[kMaxThrusters], cb[kMaxThrusters];
  for (int s = 0; s < 2000; ++s) {
    const double tau[3] = {2 * Scale(0) * rng.Uniform(-1, 1), 2 * Scale(1) * rng.Uniform(-1, 1),
                           2 * Scale(2) * rng.Uniform(-1, 1)};
    ASSERT_EQ(a.Allocate(tau, ca), b.Allocate(tau, cb));
    for (int i = 0; i < table_.thrusters(); ++i) {
      ASSERT_EQ(std::memcmp(&ca[i].tx, &cb[i].tx, sizeof(double)), 0);
      ASSERT_EQ(std::memcmp(&ca[i].ty, &cb[i].ty, sizeof(double)), 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Fixtures, Shells, ::testing::ValuesIn(kFixtures), [](const auto& p) {
  std::string s = p.param.name;
  for (char& ch : s) ch = ch == '-' ? '_' : ch;
  return s;
});

TEST(ShellsEdge, BothFacesOfAnEdgeGiveTheSameAnswer) {
  // tau exactly on the X-Y edge (|X| / S_X = |Y| / S_Y): the runtime takes the X face; the same tau
  // with the Y ratio 1 ulp larger takes the Y face. The two answers are the blend of the same edge
  // nodes, so they agree to round-off of the 1-ulp move.
  const Table t = LoadTable(KAJIWARA_SHELLS_H5);
  const TableView v = TableView::Create(t.Data());
  Allocator a(v);
  Random rng(kSeed + 2);
  double t1[2 * kMaxThrusters], t2[2 * kMaxThrusters];
  for (int s = 0; s < 500; ++s) {
    const double x = rng.Uniform(0.01, 1.0);
    const double n = x * rng.Uniform(-1, 1);
    const double on[3] = {x, x, n};
    const double off[3] = {x, std::nextafter(x, 2.0), n};
    a.Forces(on, t1);
    a.Forces(off, t2);
    for (int j = 0; j < 6; ++j) ASSERT_NEAR(t1[j], t2[j], 1e-14 * x) << "edge at x = " << x;
  }
}

TEST(ShellsAccuracy, WorstSubOptimalityIsLowAtEveryMagnitude) {
  // The measured figure for this table is 6.8e-5 (docs/allocation.md#shell-tables); a box table with
  // the same nodes reaches 0.64 at 0.1 % of the box. Bound it at 1e-3 at every magnitude.
  constexpr double kWorstSubOptimality = 1e-3;
  const Table t = LoadTable(KAJIWARA_SHELLS_H5);
  AccuracyOptions o;
  o.samples = 2000;
  o.seed = kSeed;
  const AccuracyReport rep = EvaluateAccuracy(t, o);
  ASSERT_EQ(rep.by_magnitude.size(), o.magnitudes.size());
  for (const MagnitudeRow& r : rep.by_magnitude) {
    EXPECT_EQ(r.samples, o.samples) << "every sample is exact (ok) at magnitude " << r.magnitude;
    EXPECT_LE(r.suboptimality_max, kWorstSubOptimality) << "magnitude " << r.magnitude;
    EXPECT_GE(r.suboptimality_mean, -1e-12) << "the exact QP is the optimum";
    EXPECT_LE(r.max_force_error, kForceTolerance);
  }
}

// ------------------------------------------------------------------ loader refusals

void ReplaceDoubles(const std::string& path, const char* name, const std::vector<double>& values) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Ldelete(f, name, H5P_DEFAULT);
  const hsize_t dims[1] = {values.size()};
  const hid_t space = H5Screate_simple(1, dims, nullptr);
  const hid_t ds = H5Dcreate2(f, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(f);
}

std::string LoadError(const std::string& path) {
  try {
    LoadTable(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ShellsLoader, RefusesMalformedShellGeometryEachWithItsOwnMessage) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  test::TempDir dir;
  const std::string src = QUAD_LIMITED_SHELLS_H5;
  struct Case {
    const char* name;
    const char* dataset;
    std::vector<double> values;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"non-increasing shells", "/grid/shells", {0.5, 0.4, 0.6, 0.8, 0.9, 1.0}, "strictly increasing (element 1)"},
      {"M < 2", "/grid/face", {1.0}, "M must be >= 2"},
      {"face array of the wrong shape", "/grid/face", {-1.0, -0.5, 0.0, 0.5, 1.0}, "shape"},
      {"face axis not ending at 1", "/grid/face", {-1, -0.8, -0.6, -0.4, -0.2, 0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 0.99},
       "from exactly -1 to exactly 1"},
      {"scale not matching the box", "/grid/scale", {1.0, 1.0, 1.0}, "max(|min|, max)"},
  };
  std::vector<std::string> seen;
  for (const Case& c : cases) {
    const std::string path = dir / "broken.h5";
    test::WriteFile(path, test::ReadFile(src));
    ASSERT_EQ(LoadError(path), "");
    ReplaceDoubles(path, c.dataset, c.values);
    const std::string what = LoadError(path);
    EXPECT_NE(what.find(c.dataset), std::string::npos) << c.name << ": " << what;
    EXPECT_NE(what.find(c.expect), std::string::npos) << c.name << ": " << what;
    EXPECT_EQ(std::find(seen.begin(), seen.end(), what.substr(path.size())), seen.end()) << c.name << " repeats";
    seen.push_back(what.substr(path.size()));
  }
}

TEST(ShellsRuntime, ViewRefusesMalformedShellGeometry) {
  const TableData good = tables::quad_azimuth_limited_shells::kTable;
  ASSERT_TRUE(TableView::Validate(good).ok());
  TableData d = good;
  d.face_points = 1;
  EXPECT_EQ(TableView::Validate(d).error, TableError::kFacePoints);
  const double levels[6] = {0.2, 0.1, 0.5, 0.6, 0.7, 1.0};
  d = good;
  d.shells = levels;
  EXPECT_EQ(TableView::Validate(d).error, TableError::kShellLevels);
  const double scale[3] = {1.0, 0.0, 1.0};
  d = good;
  d.scale = scale;
  EXPECT_EQ(TableView::Validate(d).error, TableError::kScale);
  d = good;
  d.grid_kind = 4;  // 0 box, 1 shells, 2 bias shells, 3 capacity shells
  EXPECT_EQ(TableView::Validate(d).error, TableError::kGridKind);
  d = good;
  d.face_points += 1;  // more face points than the face axis buffer holds
  EXPECT_EQ(TableView::Validate(d).error, TableError::kBufferSize);
  d = good;
  d.shell_count += 1;
  EXPECT_EQ(TableView::Validate(d).error, TableError::kBufferSize);
  d = good;
  d.scale_length = 2;
  EXPECT_EQ(TableView::Validate(d).error, TableError::kBufferSize);
}

}  // namespace
}  // namespace thrustlut
