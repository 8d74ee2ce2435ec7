// Failure tables of a layout with forbidden zones (issue 22 on issue 20's layouts;
// docs/capability.md#failure-tables): the refit MSS OSV (360-deg stern azimuths with zones facing
// each other, two bow tunnels) gives a failure set of combination sets (format 5). Each
// configuration is a certified combination set; the failed thrusters get exactly zero, the working
// ones never thrust into a zone; switching is heap-free; the consequence analysis never calls an
// unattainable tau attainable (against the exact attainability LP over the combinations), in kN
// and with the layout scaled by 1e-3 and 1e5.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "alloc_counter.hpp"
#include "c_table.hpp"
#include "consequence_columns.hpp"
#include "cell_corners.hpp"
#include "mss_osv_refit_failures.hpp"
#include "test_util.hpp"
#include "thrustlut/attainability.hpp"
#include "thrustlut/codegen.hpp"
#include "thrustlut/combination_configuration_allocator.hpp"
#include "thrustlut/failure_set_builder.hpp"
#include "thrustlut/pieces.hpp"
#include "thrustlut/runtime.h"
#include "thrustlut/set_check.hpp"
#include "thrustlut/table_io.hpp"
#include "thrustlut/utilisation_check.hpp"

namespace thrustlut {
namespace {

using test::TempDir;

static_assert(noexcept(std::declval<CombinationConfigurationAllocator&>().SetConfiguration(0)));
static_assert(noexcept(std::declval<CombinationConfigurationAllocator&>().Allocate(nullptr, nullptr, nullptr)));
static_assert(noexcept(std::declval<const CombinationConfigurationAllocator&>().Analyse(nullptr)));
static_assert(noexcept(CombinationConfigurationAllocator(std::declval<const CombinationConfigurationData&>())));

const std::string kSource = THRUSTLUT_SOURCE_DIR;
constexpr std::uint64_t kSeed = 20261224;
/// Directions may leave the allowed arcs by round-off only.
constexpr double kAngleTolerance = 1e-9;
/// Force exact where ok: per axis, relative to the configuration's grid scale.
constexpr double kForceTolerance = 1e-11;
/// Thrust limits hold to round-off, relative to the unit's limit.
constexpr double kLimitTolerance = 1e-12;
/// The LP's own tolerance on utilisation (relative).
constexpr double kUtilisationTolerance = 1e-7;

BuildOptions Quiet() {
  BuildOptions o;
  o.jobs = 2;
  return o;
}

// The refit OSV in units scaled by s (forces and moments x s, positions unchanged); `box`: an 11^3
// box grid instead of the default capacity shells (its tables then store node utilisation).
Layout Refit(double s, bool box) {
  Layout l = LoadLayout(kSource + "/tables/layouts/mss-osv-refit.yaml");
  for (Thruster& t : l.thrusters) {
    t.max_thrust *= s;
    if (t.fixed_axis()) t.max_reverse_thrust *= s;
    t.thrust_coefficient *= s;
  }
  if (box) {
    std::string text = test::ReadFile(kSource + "/tables/layouts/mss-osv-refit.yaml");
    l.grid = ParseLayout(text + "grid:\n  X: {points: 11}\n  Y: {points: 11}\n  N: {points: 11}\n", "refit.yaml").grid;
  }
  return l;
}

const FailureSet& RefitSet(double s, bool box) {
  static std::vector<std::pair<std::pair<double, bool>, std::unique_ptr<FailureSet>>> built;
  for (const auto& b : built) {
    if (b.first.first == s && b.first.second == box) return *b.second;
  }
  built.emplace_back(std::make_pair(s, box), std::make_unique<FailureSet>(BuildFailureSet(Refit(s, box), Quiet(), nullptr)));
  return *built.back().second;
}

bool Failed(const FailureConfiguration& c, int i) { return std::find(c.failed.begin(), c.failed.end(), i) != c.failed.end(); }

TEST(CombinationFailures, EveryConfigurationIsACertifiedCombinationSet) {
  for (bool box : {false, true}) {
    const FailureSet& set = RefitSet(1.0, box);
    ASSERT_TRUE(set.pieced());
    EXPECT_EQ(set.format_version(), kCombinationFailureSetFormatVersion);
    // intact and one per thruster (the refit names no redundancy groups)
    ASSERT_EQ(set.configurations.size(), 5u);
    for (size_t k = 0; k < set.configurations.size(); ++k) {
      const FailureConfiguration& c = set.configurations[k];
      ASSERT_TRUE(c.authority) << c.name;
      ASSERT_EQ(set.working(k), set.thrusters() - static_cast<int>(c.failed.size())) << c.name;
      // A failed stern unit leaves the other's two pieces: 2 combinations; else 2 x 2.
      const bool stern = c.name == "stern-stbd" || c.name == "stern-port";
      EXPECT_EQ(c.set.enumerated, stern ? 2 : 4) << c.name;
      SetCheckOptions o;
      o.samples = 2000;
      o.table_samples = 20;
      o.seed = kSeed + k;
      const SetCheckReport r = CheckTableSet(c.set, o);
      EXPECT_TRUE(r.pass()) << c.name << (box ? " (box)" : " (shells)") << "\n" << r.ToText();
      // Box tables of a limited layout store each node's utilisation, of its own combination.
      size_t nodes = 0;
      for (const Table& t : c.set.tables) nodes += t.is_shells() ? 0 : static_cast<size_t>(t.nodes());
      EXPECT_EQ(c.utilisation.size(), nodes) << c.name;
      EXPECT_EQ(box, nodes > 0) << c.name;
      // check's utilisation items: each table's u against its statuses and re-solved by its own
      // combination's LP (200 seeded nodes); none for shells.
      const std::vector<CheckItem> items = CheckStoredUtilisation(set, k, 200, kSeed + k);
      ASSERT_EQ(items.size(), box ? 2u : 0u) << c.name;
      for (const CheckItem& i : items) EXPECT_TRUE(i.pass) << c.name << ": " << i.name << " " << i.detail;
    }
  }
}

TEST(CombinationFailures, FileRoundTripIsReproducibleAndOtherLoadersRefuseIt) {
  const FailureSet& set = RefitSet(1.0, true);
  TempDir dir;
  const std::string a = dir.path() + "/a.h5", b = dir.path() + "/b.h5";
  WriteFailureSet(set, a);
  EXPECT_EQ(TableFileVersion(a), kCombinationFailureSetFormatVersion);
  const FailureSet loaded = LoadFailureSet(a);
  ASSERT_EQ(loaded.configurations.size(), set.configurations.size());
  EXPECT_EQ(loaded.layout_sha256, set.layout_sha256);
  for (size_t k = 0; k < set.configurations.size(); ++k) {
    const FailureConfiguration &x = set.configurations[k], &y = loaded.configurations[k];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.failed, y.failed);
    EXPECT_EQ(x.utilisation, y.utilisation) << x.name;
    ASSERT_EQ(x.set.tables.size(), y.set.tables.size()) << x.name;
    EXPECT_EQ(x.set.combinations, y.set.combinations) << x.name;
    for (size_t j = 0; j < x.set.tables.size(); ++j) EXPECT_EQ(x.set.tables[j].T, y.set.tables[j].T) << x.name << " " << j;
  }
  WriteFailureSet(loaded, b);
  EXPECT_EQ(test::ReadFile(a), test::ReadFile(b)) << "the same set must give the same bytes";
  // The table and set loaders say what the file is.
  try {
    LoadTable(a);
    ADD_FAILURE() << "LoadTable read a failure set";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is 5: the file is a failure set of combination sets"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadTableSet(a), InputError);
}

// Seeded tau per configuration inside and beyond capacity (10,000 in kN, 2,000 at other force
// scales s): failed thrusters exactly zero and held; working ones never in a zone, tunnels' T~y exactly
// 0, limits held; the force exact where the status is ok; no heap in switching, allocating or
// analysing.
void ExpectFailedZeroNoZoneHeapFree(double s) {
  SCOPED_TRACE(s);
  {
    const FailureSet& set = RefitSet(s, false);
    const auto rt = set.Runtime();
    CombinationConfigurationCheck check;
    auto a = std::make_unique<CombinationConfigurationAllocator>(rt->set_data, CombinationOptions{}, &check);
    ASSERT_TRUE(check.ok()) << ToString(check.error);
    ASSERT_EQ(a->configurations(), 5);
    std::mt19937_64 rng(kSeed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    ThrusterCommand cmd[kMaxThrusters];
    long allocations = 0, ok = 0, beyond = 0;
    const int samples = s == 1.0 ? 10000 : 2000;
    for (int k = 0; k < a->configurations(); ++k) {
      const FailureConfiguration& c = set.configurations[static_cast<size_t>(k)];
      const TableView& v = a->set_allocator(k).table_allocator(0).view();
      for (int q = 0; q < samples; ++q) {
        // Up to 1.5 times the grid's scale on each axis: inside and beyond capacity.
        const double tau[3] = {1.5 * (1.0 / v.inv_scale(0)) * u(rng), 1.5 * (1.0 / v.inv_scale(1)) * u(rng), 1.5 * (1.0 / v.inv_scale(2)) * u(rng)};
        test::AllocationCounter::Begin();
        if (q % 50 == 0) a->SetConfiguration(k);
        double produced[3];
        const AllocStatus st = a->Allocate(tau, cmd, produced);
        const Consequence cq = a->Analyse(tau);
        allocations += test::AllocationCounter::End();
        ASSERT_NE(st, AllocStatus::kInvalid);
        EXPECT_EQ(a->configuration(), k);
        EXPECT_GE(a->combination(), 0);
        (void)cq;
        for (int i = 0; i < set.thrusters(); ++i) {
          const Thruster& t = set.layout.thrusters[static_cast<size_t>(i)];
          if (Failed(c, i)) {
            ASSERT_EQ(cmd[i].tx, 0.0);
            ASSERT_EQ(cmd[i].ty, 0.0);
            ASSERT_EQ(cmd[i].thrust, 0.0);
            ASSERT_EQ(cmd[i].speed, 0.0);
            ASSERT_TRUE(cmd[i].held);
            continue;
          }
          if (t.fixed_axis()) {
            ASSERT_EQ(cmd[i].ty, 0.0) << t.name;
          }
          const double thrust = std::hypot(cmd[i].tx, cmd[i].ty);
          ASSERT_LE(thrust, t.max_thrust * (1.0 + kLimitTolerance)) << c.name << " " << t.name;
          if (thrust > 1e-9 * t.max_thrust && !t.fixed_axis()) {
            const double direction = t.mount_angle + std::atan2(cmd[i].ty, cmd[i].tx);
            ASSERT_TRUE(DirectionAllowed(t, direction, kAngleTolerance))
                << c.name << ": " << t.name << " thrusts along " << RadToDeg(direction) << " deg, inside its zone";
          }
        }
        if (st == AllocStatus::kOk) {
          ++ok;
          for (int ax = 0; ax < 3; ++ax) ASSERT_NEAR(produced[ax], tau[ax], kForceTolerance * (1.0 / v.inv_scale(ax))) << c.name;
        } else {
          ++beyond;
        }
      }
    }
    EXPECT_EQ(allocations, 0) << s;
    // Both sides of capacity exercised (of 5 x samples).
    EXPECT_GT(ok, samples / 4) << s;
    EXPECT_GT(beyond, samples / 4) << s;
    EXPECT_FALSE(a->SetConfiguration(5));
    EXPECT_FALSE(a->SetConfiguration(-1));
  }
}

TEST(CombinationFailures, FailedThrustersGetZeroNoUnitEntersAZoneAndSwitchingIsHeapFree) {
  ExpectFailedZeroNoZoneHeapFree(1.0);
}

// The same in kN scaled by 1e-3 and by 1e5: unit-free tolerances (two more sets to build; left out of
// the sanitized half with GenScaledUnits, .ci/run says why).
TEST(CombinationFailures, ScaledUnitsGiveTheSameFailedZeroNoZoneHeapFree) {
  ExpectFailedZeroNoZoneHeapFree(1e-3);
  ExpectFailedZeroNoZoneHeapFree(1e5);
}

// Per (configuration, table, cell): whether some corner of the cell is beyond that table's own
// combination's attainable set, by the combination's attainability LP (independent of the stored
// utilisation), and the LPs themselves.
struct CornerCache {
  std::map<std::pair<size_t, size_t>, std::unique_ptr<AttainabilityLp>> lps;
  std::map<std::tuple<size_t, size_t, long>, bool> out;
};

// A box table shows tau attainable when the blend of its cell's corner utilisations is <= 1, and
// that blend is <= 1 whenever every corner is attainable by the table's combination. So tau may be
// flagged lost though attainable only where every table of the configuration either does not
// cover tau or has a cell with a corner beyond its combination's set (the issue's "cells at the
// attainable boundary"). Checked here against the LPs at the corners.
bool EveryTableCellTouchesItsBoundary(const FailureSet& set, size_t k, const double tau[3], CornerCache* cache) {
  const FailureConfiguration& c = set.configurations[k];
  for (size_t j = 0; j < c.set.tables.size(); ++j) {
    const Table& t = c.set.tables[j];
    const bool covered = tau[0] >= t.axis_x.front() && tau[0] <= t.axis_x.back() && tau[1] >= t.axis_y.front() &&
                         tau[1] <= t.axis_y.back() && tau[2] >= t.axis_n.front() && tau[2] <= t.axis_n.back();
    if (!covered) continue;
    int i[3];
    const auto key = std::make_tuple(k, j, test::CellOf(t, tau, i));
    auto known = cache->out.find(key);
    if (known == cache->out.end()) {
      auto& lp = cache->lps[{k, j}];
      if (!lp) lp = std::make_unique<AttainabilityLp>(CombinationLayout(RemainingLayout(set.layout, c.failed), c.set.combinations[j]));
      AttainabilityLp* combination = lp.get();
      const bool out = test::SomeCorner(t, i, [combination](const Eigen::Vector3d& corner) {
        return combination->Utilisation(corner) > 1.0 + kUtilisationTolerance;
      });
      known = cache->out.emplace(key, out).first;
    }
    if (!known->second) return false;
  }
  return true;
}

// The consequence analysis against the exact attainability LP (the union over combinations): on
// 10,000 seeded tau per configuration, a configuration not flagged can give tau (never a false
// "attainable"), and the margin never overstates: worst_margin <= min over failures of 1 - u(tau).
// Box tables (with stored utilisation) and capacity shells; the disagreements (flagged though
// attainable) are counted and printed, and on box tables each is in a boundary cell of every table.
TEST(CombinationFailures, ConsequenceNeverCallsAnUnattainableDemandAttainable) {
  for (bool box : {false, true}) {
    for (double s : {1.0, 1e-3, 1e5}) {
      if (box && s != 1.0) continue;  // the box variant once, in kN
      const FailureSet& set = RefitSet(s, box);
      const auto rt = set.Runtime();
      auto a = std::make_unique<CombinationConfigurationAllocator>(rt->set_data);
      ASSERT_TRUE(a->ready());
      std::vector<std::unique_ptr<AttainabilityLp>> lps;
      for (const FailureConfiguration& c : set.configurations) lps.push_back(std::make_unique<AttainabilityLp>(set.layout, c.failed));
      const TableView& v = a->set_allocator(0).table_allocator(0).view();
      std::mt19937_64 rng(kSeed + 7);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      const int samples = s == 1.0 ? 10000 : 2000;
      std::vector<int> attainable(set.configurations.size()), disagree(set.configurations.size());
      CornerCache corner_cache;
      for (int q = 0; q < samples; ++q) {
        const double tau[3] = {(1.0 / v.inv_scale(0)) * u(rng), (1.0 / v.inv_scale(1)) * u(rng), (1.0 / v.inv_scale(2)) * u(rng)};
        const Consequence cq = a->Analyse(tau);
        ASSERT_FALSE(std::isnan(cq.worst_margin)) << "every failure table gives a margin (shells or utilisation)";
        double exact_margin = std::numeric_limits<double>::infinity();
        for (size_t k = 1; k < set.configurations.size(); ++k) {
          const double uk = lps[k]->Utilisation(Eigen::Vector3d(tau[0], tau[1], tau[2]));
          exact_margin = std::min(exact_margin, 1.0 - uk);
          const bool exact = uk <= 1.0 + kUtilisationTolerance;
          const bool flagged = (cq.lost >> k) & 1U;
          attainable[k] += exact ? 1 : 0;
          if (!flagged) {
            ASSERT_TRUE(exact) << set.configurations[k].name << (box ? " box" : " shells") << " x" << s
                               << ": shown attainable but the LP's u = " << uk << " at (" << tau[0] << ", " << tau[1]
                               << ", " << tau[2] << ")";
          } else if (exact) {
            ++disagree[k];
            if (box) {
              ASSERT_TRUE(EveryTableCellTouchesItsBoundary(set, k, tau, &corner_cache))
                  << set.configurations[k].name << ": flagged lost though attainable at (" << tau[0] << ", " << tau[1]
                  << ", " << tau[2] << "), where a table's cell has every corner attainable";
            }
          }
        }
        ASSERT_LE(cq.worst_margin, exact_margin + kUtilisationTolerance)
            << (box ? "box" : "shells") << " x" << s << ": the margin overstates the exact one";
      }
      for (size_t k = 1; k < set.configurations.size(); ++k) {
        std::printf("%s x%g, %s: %d of %d attainable, %d flagged lost though attainable\n", box ? "box" : "shells", s,
                    set.configurations[k].name.c_str(), attainable[k], samples, disagree[k]);
        EXPECT_GT(attainable[k], samples / 50) << set.configurations[k].name;
        EXPECT_LT(attainable[k], samples - samples / 20) << set.configurations[k].name;
        // Most attainable demands are shown attainable (the interpolated boundary is close).
        EXPECT_LT(disagree[k], attainable[k] / 2) << set.configurations[k].name;
      }
    }
  }
}

// Bad descriptions: each refused with its reason, nothing bound.
TEST(CombinationFailures, RuntimeRefusesBadData) {
  const FailureSet& set = RefitSet(1.0, true);
  const auto rt = set.Runtime();
  CombinationConfigurationCheck check;
  auto a = std::make_unique<CombinationConfigurationAllocator>(rt->set_data, CombinationOptions{}, &check);
  ASSERT_TRUE(check.ok()) << ToString(check.error);
  auto refused = [&](CombinationConfigurationData d) {
    CombinationConfigurationCheck c;
    auto b = std::make_unique<CombinationConfigurationAllocator>(d, CombinationOptions{}, &c);
    EXPECT_FALSE(b->ready());
    ThrusterCommand cmd[kMaxThrusters];
    const double tau[3] = {1.0, 0.0, 0.0};
    EXPECT_EQ(b->Allocate(tau, cmd), AllocStatus::kInvalid);
    return c;
  };
  CombinationConfigurationData d = rt->set_data;
  d.sets = nullptr;
  EXPECT_EQ(refused(d).error, ConfigurationError::kCount);
  d = rt->set_data;
  d.utilisation_length -= 1;
  EXPECT_EQ(refused(d).error, ConfigurationError::kUtilisation);
  d = rt->set_data;
  std::vector<double> nan_u(rt->set_data.utilisation, rt->set_data.utilisation + rt->set_data.utilisation_length);
  nan_u[3] = std::nan("");
  d.utilisation = nan_u.data();
  EXPECT_EQ(refused(d).error, ConfigurationError::kUtilisation);
  d = rt->set_data;
  std::vector<std::int8_t> active(rt->set_data.active, rt->set_data.active + rt->set_data.active_length);
  active[static_cast<size_t>(set.thrusters()) + 3] = 0;  // configuration 1 loses one more unit than its set has
  d.active = active.data();
  const CombinationConfigurationCheck m = refused(d);
  EXPECT_EQ(m.error, ConfigurationError::kMismatch);
  EXPECT_EQ(m.configuration, 1);
  d = rt->set_data;
  std::vector<TableSetData> sets(rt->sets);
  sets[2].count = 0;
  d.sets = sets.data();
  const CombinationConfigurationCheck t = refused(d);
  EXPECT_EQ(t.error, ConfigurationError::kTable);
  EXPECT_EQ(t.configuration, 2);
  EXPECT_EQ(t.set_check.error, SetError::kCount);
}

// The build's generated headers (tables/CMakeLists.txt: mss_osv_refit_failures) are the loaded
// set's byte for byte; the C++ header's kFailureSet and the C API over the same arrays give the
// HDF5 file's commands, combinations and consequence bit for bit in every configuration.
TEST(CombinationFailures, GeneratedHeadersAndTheCApiServeTheSameSet) {
  namespace gen = thrustlut::tables::mss_osv_refit_failures;
  static_assert(gen::kConfigurations == 5 && gen::kThrusters == 4 && gen::kFailureSetFormatVersion == 5);
  const FailureSet set = LoadFailureSet(MSS_OSV_REFIT_FAILURES_H5);
  ASSERT_TRUE(set.pieced());
  EXPECT_EQ(set.layout_sha256, gen::kLayoutSha256);
  FailureSet named = set;
  named.layout.source = "mss-osv-refit.yaml";
  const std::string h5 = MSS_OSV_REFIT_FAILURES_H5;
  const std::string stem = h5.substr(0, h5.size() - 3);
  EXPECT_TRUE(GenerateCppFailureHeader(named) == test::ReadFile(stem + ".hpp")) << "C++ header differs";
  EXPECT_TRUE(GenerateCFailureHeader(named) == test::ReadFile(stem + ".h")) << "C header differs";
  const auto rt = set.Runtime();
  CombinationConfigurationCheck check;
  auto from_header = std::make_unique<CombinationConfigurationAllocator>(gen::kFailureSet, CombinationOptions{}, &check);
  ASSERT_TRUE(check.ok()) << ToString(check.error);
  auto from_file = std::make_unique<CombinationConfigurationAllocator>(rt->set_data);
  ASSERT_TRUE(from_file->ready());
  // The C API over the file's arrays.
  test::CCombinationFailureSet c_set(*rt);
  const thrustlut_combination_failure_set& cset = c_set.set;
  auto c_alloc = std::make_unique<thrustlut_combination_configuration_allocator>();
  const char* why = nullptr;
  ASSERT_EQ(thrustlut_combination_configuration_allocator_init(c_alloc.get(), &cset, -1.0, -1.0, &why), 0) << why;
  std::mt19937_64 rng(kSeed + 11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ThrusterCommand a[kMaxThrusters], b[kMaxThrusters];
  thrustlut_command c[kMaxThrusters];
  long compared = 0;
  for (int k = 0; k < gen::kConfigurations; ++k) {
    from_header->SetConfiguration(k);
    from_file->SetConfiguration(k);
    ASSERT_EQ(thrustlut_set_combination_configuration(c_alloc.get(), k), 0);
    for (int q = 0; q < 500; ++q) {
      const double tau[3] = {1200.0 * u(rng), 800.0 * u(rng), 50000.0 * u(rng)};
      double pa[3], pb[3], pc[3];
      int combination = -2;
      const AllocStatus sa = from_header->Allocate(tau, a, pa), sb = from_file->Allocate(tau, b, pb);
      const thrustlut_status sc = thrustlut_allocate_combination_configured(c_alloc.get(), tau, c, pc, &combination);
      ASSERT_EQ(sa, sb);
      ASSERT_EQ(static_cast<int>(sc), static_cast<int>(sb));
      ASSERT_EQ(from_header->combination(), from_file->combination());
      ASSERT_EQ(combination, from_file->combination());
      for (int i = 0; i < gen::kThrusters; ++i) {
        ASSERT_EQ(a[i].tx, b[i].tx);
        ASSERT_EQ(a[i].theta, b[i].theta);
        ASSERT_EQ(c[i].tx, b[i].tx);
        ASSERT_EQ(c[i].ty, b[i].ty);
        ASSERT_EQ(c[i].theta, b[i].theta);
      }
      for (int ax = 0; ax < 3; ++ax) ASSERT_EQ(pc[ax], pb[ax]);
      const Consequence qa = from_header->Analyse(tau), qb = from_file->Analyse(tau);
      double margin = 0.0;
      ASSERT_EQ(qa.lost, qb.lost);
      ASSERT_EQ(thrustlut_combination_consequence(c_alloc.get(), tau, &margin), qb.lost);
      ASSERT_EQ(margin, qb.worst_margin);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 5 * 500);
  EXPECT_NE(thrustlut_set_combination_configuration(c_alloc.get(), 5), 0);
  // A bad set is refused with its reason.
  c_set.sets[2].count = 0;
  EXPECT_NE(thrustlut_combination_configuration_allocator_init(c_alloc.get(), &cset, -1.0, -1.0, &why), 0);
  EXPECT_STREQ(why, ToString(SetError::kCount));
  EXPECT_EQ(thrustlut_combination_configuration(c_alloc.get()), -1);
}

// The command line: generate --failure-tables writes format 5;
// check passes it; allocate --configuration --consequence gives the combination and lost_ columns,
// the failed units' columns zero.
TEST(CombinationFailures, CommandLineGeneratesChecksAndAllocates) {
  TempDir dir;
  const std::string exe = test::Q(test::Exe());
  const std::string layout = test::Q(kSource + "/tables/layouts/mss-osv-refit.yaml");
  const std::string out = dir / "refit.h5";
  const test::CommandResult gen = test::Run(exe + " generate " + layout + " --failure-tables -o " + test::Q(out));
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  EXPECT_NE(gen.out.find("stern-port        3 thrusters, 2 of 2 combinations retained"), std::string::npos) << gen.out;
  EXPECT_NE(gen.out.find("(failure set, format 5)"), std::string::npos) << gen.out;
  const test::CommandResult chk = test::Run(exe + " check " + test::Q(out));
  EXPECT_EQ(chk.exit_code, 0) << chk.out;
  EXPECT_NE(chk.out.find("PASS  stern-stbd (3 thrusters), 2 of 2 combinations"), std::string::npos) << chk.out;
  const test::CommandResult r = test::Run(exe + " allocate " + test::Q(out) + " --configuration stern-port --consequence",
                                          "X,Y,N\n100,50,1000\n800,0,0\n0,0,0\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream cs(line);
    std::string cell;
    while (std::getline(cs, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  ASSERT_EQ(rows.size(), 4u) << r.out;
  EXPECT_NE(r.out.find(",N_out,combination,lost_bow-tunnel-1,margin_bow-tunnel-1,lost_bow-tunnel-2,margin_bow-tunnel-2,"
                       "lost_stern-stbd,margin_stern-stbd,lost_stern-port,margin_stern-port,margin\n"),
            std::string::npos) << r.out;
  EXPECT_EQ(rows[1][3], "ok");
  // stern-port (thruster 4) failed: T4x, T4y, thrust4, speed4 zero.
  for (size_t col : {19u, 20u, 21u, 23u}) EXPECT_EQ(std::stod(rows[1][col]), 0.0) << rows[0][col];
  // 800 kN ahead is beyond either stern unit alone: lost after either stern failure.
  EXPECT_EQ(rows[2][3], "saturated");
  EXPECT_EQ(rows[2][rows[2].size() - 5], "1");  // lost_stern-stbd
  EXPECT_EQ(rows[2][rows[2].size() - 3], "1");  // lost_stern-port
  EXPECT_EQ(rows[3][rows[3].size() - 1], "1");  // tau = 0: the full margin
  {
    // 300 seeded rows inside and beyond capacity: margin_<group> is the runtime's margin of that
    // configuration (the least over its tables), margin the least of them.
    const FailureSet set = LoadFailureSet(out);
    const auto rt = set.Runtime();
    auto a = std::make_unique<CombinationConfigurationAllocator>(rt->set_data);
    ASSERT_TRUE(a->ready());
    std::vector<std::string> groups;
    for (const FailureConfiguration& c : set.configurations) groups.push_back(c.name);
    const TableView& v = a->set_allocator(0).table_allocator(0).view();
    const double scale[3] = {1.2 / v.inv_scale(0), 1.2 / v.inv_scale(1), 1.2 / v.inv_scale(2)};
    const test::CommandResult seeded = test::Run(exe + " allocate " + test::Q(out) + " --configuration stern-port --consequence",
                                                 test::SeededDemands(kSeed + 32, 300, scale));
    ASSERT_EQ(seeded.exit_code, 0) << seeded.err;
    EXPECT_EQ(test::ExpectConsequenceColumns(*a, groups, seeded.out), 300);
  }
  // attainable: the slices of a configuration of the set lie on the boundary of its remaining units'
  // union of combinations (the exact LP just inside attains them, just outside does not).
  const test::CommandResult att = test::Run(exe + " attainable " + test::Q(out) +
                                            " --configuration stern-stbd --directions 24 -o " + test::Q(dir / "a.csv"));
  ASSERT_EQ(att.exit_code, 0) << att.err;
  {
    const FailureSet set = LoadFailureSet(out);
    AttainabilityLp lp(set.layout, set.configurations[static_cast<size_t>(set.Find("stern-stbd"))].failed);
    int points = 0;
    const auto csv = test::CsvRows(test::ReadFile(dir / "a.csv"));
    for (size_t row = 1; row < csv.size(); ++row) {
      if (csv[row][0] == "box") continue;
      const Eigen::Vector3d p(std::stod(csv[row][3]), std::stod(csv[row][4]), std::stod(csv[row][5]));
      if (p.norm() == 0.0) continue;
      EXPECT_TRUE(lp.Attainable(0.999 * p)) << p.transpose();
      EXPECT_FALSE(lp.Attainable(1.001 * p)) << p.transpose();
      ++points;
    }
    EXPECT_EQ(points, 2 * 24);  // the N = 0 and Y = 0 slices, every direction a boundary point
  }
  // In the loop (the OSV vessel model with the refit's thrusters, the failure scenario's weather):
  // after stern-port fails, switching to its set holds position closer than keeping the intact
  // set, which commands the dead unit; no unit thrusts into a zone either way.
  double excursion[2] = {0.0, 0.0};
  for (int no_switch = 0; no_switch < 2; ++no_switch) {
    const std::string sim = dir / ("sim" + std::to_string(no_switch));
    const test::CommandResult d = test::Run(
        exe + " simulate dp --vessel " + test::Q(kSource + "/sim/vessels/mss-osv.yaml") + " --layout " + layout +
        " --table " + test::Q(out) + " --scenario " + test::Q(kSource + "/sim/scenarios/osv-failure.yaml") +
        " --fail stern-port@100 --quiet --out " + test::Q(sim) + (no_switch ? " --no-switch" : ""));
    ASSERT_EQ(d.exit_code, 0) << d.err;
    const std::string m = test::ReadFile(sim + "/metrics.json");
    const size_t at = m.find("\"position_excursion_m\": ");
    ASSERT_NE(at, std::string::npos) << m;
    excursion[no_switch] = std::stod(m.substr(at + 24));
    EXPECT_NE(m.find("\"zone_thrust_time_s\": 0.0,"), std::string::npos) << m;
  }
  std::printf("stern-port failure: excursion %.3f m switching, %.3f m keeping the intact set\n", excursion[0], excursion[1]);
  EXPECT_GT(excursion[0], 0.0);
  EXPECT_LT(excursion[0], excursion[1]);
}

}  // namespace
}  // namespace thrustlut
