// Capacity shells (issue 19, docs/allocation.md#capacity-shells): the default grid of every
// committed limited layout keeps the saturated force within 2 % in magnitude and 1 degree in
// direction of the exact direction-policy answer at p99 with at most 10,000 nodes, never beyond
// capacity; inside, the force is exact. The view refuses malformed capacity data; header = HDF5.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "kajiwara2009_limited_capacity.hpp"
#include "test_util.hpp"
#include "thrustlut/accuracy.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

constexpr std::uint64_t kSeed = 20261218;
/// Issue 19: at most this many stored nodes.
constexpr long kNodeBudget = 10000;
/// Issue 19: p99 of |produced - exact policy| / |exact| over saturated samples (bounds the magnitude error).
constexpr double kMagnitudeGoal = 0.02;
/// Issue 19: p99 of the angle between produced and demanded force, direction policy.
constexpr double kDirectionGoal = 3.14159265358979323846 / 180.0;
/// Blended forces reproduce tau to the round-off of an 8-corner blend and a 3 x 2n product.
constexpr double kForceTolerance = 1e-12;
/// Thrust limits and half-planes hold to round-off (convex blends of feasible nodes).
constexpr double kFeasibleTolerance = 1e-12;
constexpr long kSamples = 4000;

// The layout text with its top-level `grid:` block removed: the layout "naming no grid".
std::string WithoutGrid(const std::string& text) {
  std::string out;
  bool in_grid = false;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    if (line.rfind("grid:", 0) == 0) {
      in_grid = true;
    } else if (!line.empty() && line[0] != ' ' && line[0] != '#') {
      in_grid = false;
    }
    if (!in_grid) out += line + "\n";
    start = end + 1;
  }
  return out;
}

std::vector<std::string> LimitedLayouts() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(THRUSTLUT_SOURCE_DIR) + "/tables/layouts")) {
    // Every committed layout whose every thruster has a max_thrust (the ones the default applies to).
    if (e.path().extension() != ".yaml") continue;
    const Layout layout = LoadLayout(e.path().string());
    // A layout with forbidden zones is a combination set, each of its tables on this default grid:
    // combination_test checks them (every table's capacity item included).
    if (layout.pieced()) continue;
    bool all_limited = true;
    for (const Thruster& t : layout.thrusters) all_limited = all_limited && t.limited();
    if (all_limited) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(CapacityShells, DefaultGridMeetsTheGoalOnEveryLimitedLayout) {
  const std::vector<std::string> paths = LimitedLayouts();
  ASSERT_GE(paths.size(), 5u);
  std::set<std::string> done;  // layouts with the same thrusters and policy give the same table
  int refused = 0;
  for (const std::string& path : paths) {
    // The requirement is stated for the direction policy: yaw-first layouts are run with it too.
    for (const bool own_policy : {false, true}) {
      Layout layout = ParseLayout(WithoutGrid(test::ReadFile(path)), path);
      if (!own_policy) layout.saturation = SaturationPolicy::kDirection;
      if (own_policy && layout.saturation == SaturationPolicy::kDirection) continue;
      if (!done.insert(LayoutSha256(layout)).second) continue;
      SCOPED_TRACE(path + (layout.saturation == SaturationPolicy::kDirection ? " (direction)" : " (yaw-first)"));
      ASSERT_TRUE(layout.grid.defaulted);
      ASSERT_EQ(layout.grid.radial, Radial::kCapacityFraction);
      BuildOptions options;
      options.jobs = 2;
      Table table;
      try {
        table = BuildTable(layout, options, nullptr);
      } catch (const InputError& e) {
        // A layout that cannot push in some direction (the published MSS OSV's stern azimuths
        // push forward only) has no capacity there: the default refuses, naming the file, the
        // direction and the way out.
        const std::string what = e.what();
        EXPECT_NE(what.find(path.substr(path.rfind('/') + 1) + ": grid.radial capacity-fraction: direction p = ("),
                  std::string::npos)
            << what;
        EXPECT_NE(what.find("has no attainable multiple"), std::string::npos) << what;
        EXPECT_NE(what.find("use a box grid"), std::string::npos) << what;
        ++refused;
        continue;
      }
      EXPECT_LE(table.nodes(), kNodeBudget);
      const CheckReport check = CheckTable(table, 50, kSeed);
      EXPECT_TRUE(check.pass()) << check.ToText();
      AccuracyOptions ao;
      ao.samples = kSamples;
      ao.seed = kSeed;
      ao.outside = 1.0;  // up to 2x the box: most samples beyond capacity
      ao.magnitudes = {};
      const AccuracyReport r = EvaluateAccuracy(table, ao);
      EXPECT_GT(r.saturated, kSamples / 4) << "seed " << kSeed;
      EXPECT_EQ(r.saturated_beyond_capacity, 0) << "seed " << kSeed;
      EXPECT_LE(r.max_force_error, kForceTolerance) << "ok samples must be exact; seed " << kSeed;
      EXPECT_LE(r.max_thrust_excess, kFeasibleTolerance) << "seed " << kSeed;
      EXPECT_LE(r.max_halfplane_violation, kFeasibleTolerance) << "seed " << kSeed;
      EXPECT_LE(r.max_sector_violation, kFeasibleTolerance) << "seed " << kSeed;
      EXPECT_LE(r.saturated_force_error_p99, kMagnitudeGoal) << "seed " << kSeed;
      if (layout.saturation == SaturationPolicy::kDirection) {
        EXPECT_LE(r.saturated_angle_p99, kDirectionGoal) << "seed " << kSeed;
      }
      std::printf("%s %s: %ld nodes, saturated force error p99 %.4g max %.4g, angle p99 %.3g max %.3g rad\n",
                  layout.name.c_str(), ToString(layout.saturation), table.nodes(), r.saturated_force_error_p99,
                  r.saturated_force_error_max, r.saturated_angle_p99, r.saturated_angle_max);
    }
  }
  EXPECT_LE(refused, 2) << "only layouts that cannot push in every direction may be refused";
}

// The committed capacity table: the HDF5 file and the generated header give bit-identical
// commands; inside the force is exact with status ok, beyond it saturated and attainable.
// capacity_shells::Status (what the consequence analysis calls per configuration) is Forces'
// status without the blend, and its rho is Locate's: on seeded tau inside and up to 3x beyond
// capacity, at 0 and where the cube norm overflows.
TEST(CapacityShells, StatusIsTheStatusOfForcesWithoutTheBlend) {
  const TableView view = TableView::Create(tables::kajiwara2009_limited_capacity::kTable);
  ASSERT_TRUE(view.capacity_shells());
  Random rng(kSeed + 1);
  long ok = 0, saturated = 0;
  auto expect = [&](const double tau[3]) {
    double t[6];
    double rho = -1.0;
    const int want = capacity_shells::Forces<3>(view, tau, t);
    const int got = capacity_shells::Status(view, tau, &rho);
    ASSERT_EQ(got, want) << tau[0] << ", " << tau[1] << ", " << tau[2];
    if (got == capacity_shells::kInvalid) return;
    capacity_shells::Cell cell;
    const bool zero = tau[0] == 0.0 && tau[1] == 0.0 && tau[2] == 0.0;
    if (zero) {
      EXPECT_EQ(rho, 0.0);
    } else {
      ASSERT_TRUE(capacity_shells::Locate(view, tau, &cell));
      EXPECT_EQ(rho, cell.rho);
    }
    ok += got == capacity_shells::kOk ? 1 : 0;
    saturated += got == capacity_shells::kSaturated ? 1 : 0;
  };
  for (long s = 0; s < 20000; ++s) {
    const double r = s % 2 == 0 ? 0.8 : 3.0;
    const double tau[3] = {rng.Uniform(-r, r), rng.Uniform(-r, r), rng.Uniform(-r, r)};
    expect(tau);
  }
  const double zero[3] = {0.0, 0.0, 0.0};
  expect(zero);
  const double max = std::numeric_limits<double>::max();
  const double huge[3] = {max, -max, max};
  expect(huge);
  EXPECT_GT(ok, 1000);
  EXPECT_GT(saturated, 1000);
}

TEST(CapacityShells, HeaderEqualsFileAndStatusesAreHonest) {
  const Table table = LoadTable(KAJIWARA_LIMITED_CAPACITY_H5);
  ASSERT_TRUE(table.is_capacity_shells());
  TableCheck check;
  const TableView file = TableView::Create(table.Data(), &check);
  ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
  const TableView header = TableView::Create(tables::kajiwara2009_limited_capacity::kTable, &check);
  ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
  ASSERT_TRUE(file.capacity_shells() && header.capacity_shells());
  Allocator a(file), b(header);
  Random rng(kSeed);
  ThrusterCommand ca[kMaxThrusters], cb[kMaxThrusters];
  long ok = 0, saturated = 0;
  for (long s = 0; s < kSamples; ++s) {
    const double m = s % 4 == 0 ? 1e-6 : (s % 4 == 1 ? 0.3 : 2.0);
    const double tau[3] = {m * rng.Uniform(table.axis_x.front(), table.axis_x.back()),
                           m * rng.Uniform(table.axis_y.front(), table.axis_y.back()),
                           m * rng.Uniform(table.axis_n.front(), table.axis_n.back())};
    double pa[3], pb[3];
    const AllocStatus sa = a.Allocate(tau, ca, pa);
    const AllocStatus sb = b.Allocate(tau, cb, pb);
    ASSERT_EQ(sa, sb) << "seed " << kSeed << " sample " << s;
    for (int i = 0; i < file.thrusters(); ++i) {
      ASSERT_EQ(ca[i].tx, cb[i].tx) << "seed " << kSeed << " sample " << s;
      ASSERT_EQ(ca[i].ty, cb[i].ty) << "seed " << kSeed << " sample " << s;
    }
    const double norm = std::max({std::fabs(tau[0]), std::fabs(tau[1]), std::fabs(tau[2])});
    if (sa == AllocStatus::kOk) {
      ++ok;
      for (int q = 0; q < 3; ++q) EXPECT_LE(std::fabs(pa[q] - tau[q]), kForceTolerance * norm) << "sample " << s;
    } else {
      ASSERT_EQ(sa, AllocStatus::kSaturated) << "sample " << s;
      ++saturated;
      // Direction kept: produced = tau / rho with rho > 1.
      const double rho = std::fabs(tau[0]) > 0.0 ? tau[0] / pa[0] : tau[2] / pa[2];
      EXPECT_GT(rho, 1.0) << "sample " << s;
      for (int q = 0; q < 3; ++q) EXPECT_NEAR(pa[q] * rho, tau[q], kForceTolerance * norm) << "sample " << s;
    }
  }
  EXPECT_GT(ok, kSamples / 3);
  EXPECT_GT(saturated, kSamples / 8);
}

// TableView::Create refuses malformed capacity data, each with its own field.
TEST(CapacityShells, ViewRefusesMalformedCapacityData) {
  const TableData good = tables::kajiwara2009_limited_capacity::kTable;
  TableCheck check;
  ASSERT_TRUE(TableView::Create(good, &check).valid());
  auto refused = [&](const TableData& d, TableError e, const char* field) {
    TableCheck c;
    EXPECT_FALSE(TableView::Create(d, &c).valid());
    EXPECT_EQ(c.error, e) << ToString(c.error);
    EXPECT_STREQ(c.field, field);
  };
  TableData d = good;
  d.capacity_length -= 1;
  refused(d, TableError::kBufferSize, "grid/capacity");
  d = good;
  d.capacity_length = 0;
  d.capacity = nullptr;
  refused(d, TableError::kNullPointer, "grid/capacity");
  d = good;
  d.face_points = 1 << 30;  // 6 M^2 overflows nothing here but cannot match the buffers
  refused(d, TableError::kBufferSize, "grid/face");
  std::vector<double> capacity(good.capacity, good.capacity + good.capacity_length);
  capacity[7] = 0.0;
  d = good;
  d.capacity = capacity.data();
  refused(d, TableError::kCapacity, "grid/capacity");
  capacity[7] = std::nan("");
  refused(d, TableError::kCapacity, "grid/capacity");
  std::vector<double> shells(good.shells, good.shells + good.shells_length);
  shells.back() = 0.999;
  d = good;
  d.shells = shells.data();
  refused(d, TableError::kCapacity, "grid/shells");
  std::vector<double> max_thrust(good.max_thrust, good.max_thrust + good.max_thrust_length);
  max_thrust[1] = std::numeric_limits<double>::infinity();
  d = good;
  d.max_thrust = max_thrust.data();
  refused(d, TableError::kCapacity, "layout/max_thrust");
  std::vector<std::int8_t> status(good.status, good.status + good.status_length);
  status[3] = 2;
  d = good;
  d.status = status.data();
  refused(d, TableError::kCapacity, "table/status");
  d = good;
  d.grid_kind = 4;
  refused(d, TableError::kGridKind, "grid/kind");
}

}  // namespace
}  // namespace thrustlut
