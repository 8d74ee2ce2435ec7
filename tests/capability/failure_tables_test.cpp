// Failure tables (issue 22; docs/capability.md#failure-tables): the failure set's tables and their
// certificates, the file, the runtime's configuration switch and its consequence analysis.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "c_table.hpp"
#include "cell_corners.hpp"
#include "consequence_columns.hpp"
#include "test_util.hpp"
#include "thrustlut/attainability.hpp"
#include "thrustlut/codegen.hpp"
#include "thrustlut/configuration_allocator.hpp"
#include "thrustlut/failure_set_builder.hpp"
#include "thrustlut/runtime.h"
#include "thrustlut/saturation.hpp"
#include "mss_osv_360_failures.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"
#include "thrustlut/utilisation_check.hpp"

namespace thrustlut {
namespace {

using test::TempDir;

// Real-time code: every call of the configuration allocator is noexcept.
static_assert(noexcept(std::declval<ConfigurationAllocator&>().SetConfiguration(0)));
static_assert(noexcept(std::declval<ConfigurationAllocator&>().Allocate(nullptr, nullptr, nullptr)));
static_assert(noexcept(std::declval<const ConfigurationAllocator&>().Analyse(nullptr)));
static_assert(noexcept(ConfigurationAllocator(std::declval<const ConfigurationData&>())));

const std::string kSource = THRUSTLUT_SOURCE_DIR;

// The limited paper layout (three azimuths, each its own group) on a coarse box, or with its
// default capacity shells; the MSS OSV with its groups (the bow tunnels together).
Layout PaperLimited(bool shells) {
  Layout l = LoadLayout(kSource + "/tables/layouts/kajiwara2009-limited.yaml");
  if (shells) {
    std::string text = test::ReadFile(kSource + "/tables/layouts/kajiwara2009-limited.yaml");
    text = text.substr(0, text.find("\ngrid:")) + "\n";
    l = ParseLayout(text, "kajiwara2009-limited.yaml");
  } else {
    for (GridAxis* a : {&l.grid.X, &l.grid.Y, &l.grid.N}) a->points = 9;
  }
  return l;
}

BuildOptions Quiet() {
  BuildOptions o;
  o.jobs = 2;
  return o;
}

const FailureSet& OsvSet() {
  static const FailureSet set = [] {
    Layout l = LoadLayout(kSource + "/tables/layouts/mss-osv-360.yaml");
    for (GridAxis* a : {&l.grid.X, &l.grid.Y, &l.grid.N}) a->points = 11;
    return BuildFailureSet(l, Quiet(), nullptr);
  }();
  return set;
}

TEST(FailureTables, EveryConfigurationPassesTheTableCertificates) {
  for (bool shells : {false, true}) {
    SCOPED_TRACE(shells ? "capacity shells" : "box");
    FailureBuildStats st;
    const FailureSet set = BuildFailureSet(PaperLimited(shells), Quiet(), &st);
    ASSERT_EQ(set.configurations.size(), 4u);
    EXPECT_EQ(set.configurations[0].name, "intact");
    EXPECT_EQ(set.configurations[3].name, "bow");
    EXPECT_EQ(set.configurations[3].failed, (std::vector<int>{2}));
    for (const FailureConfiguration& c : set.configurations) {
      ASSERT_TRUE(c.authority) << c.name;
      EXPECT_EQ(c.table.thrusters(), 3 - static_cast<int>(c.failed.size()));
      const CheckReport r = CheckTable(c.table, 100, 7);
      EXPECT_TRUE(r.pass()) << c.name << "\n" << r.ToText();
    }
  }
  for (const FailureConfiguration& c : OsvSet().configurations) {
    const CheckReport r = CheckTable(c.table, 100, 7);
    EXPECT_TRUE(r.pass()) << c.name << "\n" << r.ToText();
  }
}

TEST(FailureTables, NoAuthorityIsStoredAndNamed) {
  // Two tunnels along y only: without one, the other cannot give surge at all.
  const Layout l = ParseLayout(
      "name: two\nthrusters:\n"
      "  - {name: a, type: azimuth-360, x: 10, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, max_thrust: 10}\n"
      "  - {name: b, type: azimuth-360, x: -10, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, max_thrust: 10}\n"
      "  - {name: c, type: tunnel, x: 0, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 10}\n"
      "redundancy_groups:\n  - {name: aft-room, thrusters: [a, b]}\n"
      "grid: {X: {points: 5}, Y: {points: 5}, N: {points: 5}}\n",
      "two.yaml");
  const FailureSet set = BuildFailureSet(l, Quiet(), nullptr);
  ASSERT_EQ(set.configurations.size(), 3u);
  EXPECT_FALSE(set.configurations[1].authority);
  EXPECT_EQ(set.configurations[1].lost, "surge and yaw");
  TempDir dir;
  WriteFailureSet(set, dir / "two.h5");
  const FailureSet back = LoadFailureSet(dir / "two.h5");
  EXPECT_FALSE(back.configurations[1].authority);
  EXPECT_EQ(back.configurations[1].lost, "surge and yaw");
  const auto rt = back.Runtime();
  ConfigurationAllocator a(rt->data);
  ASSERT_TRUE(a.ready());
  ASSERT_TRUE(a.SetConfiguration(1));
  ThrusterCommand cmd[kMaxThrusters];
  const double tau[3] = {1.0, 0.0, 0.0};
  double produced[3];
  EXPECT_EQ(a.Allocate(tau, cmd, produced), AllocStatus::kSaturated);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(cmd[i].thrust, 0.0);
  const Consequence c = a.Analyse(tau);
  EXPECT_TRUE(c.lost & 2U);
  // Its C header zeroes the missing table and still compiles on its own (C99, pedantic).
  const std::string h = GenerateCFailureHeader(back);
  EXPECT_NE(h.find("memset(&tables[1], 0, sizeof tables[1]);"), std::string::npos);
  EXPECT_EQ(h.find("configuration_1_table"), std::string::npos);
  EXPECT_NE(h.find("configuration_2_table"), std::string::npos);
  test::WriteFile(dir / "two.h", h);
  const test::CommandResult cc = test::Run(test::Q(THRUSTLUT_C_COMPILER) +
                                           " -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only -I" +
                                           test::Q(kSource + "/runtime/include") + " -include " + test::Q(dir / "two.h") +
                                           " -x c /dev/null");
  EXPECT_EQ(cc.exit_code, 0) << cc.err;
}

TEST(FailureTables, FileRoundTripIsReproducible) {
  TempDir dir;
  const FailureSet set = BuildFailureSet(PaperLimited(false), Quiet(), nullptr);
  WriteFailureSet(set, dir / "a.h5");
  WriteFailureSet(BuildFailureSet(PaperLimited(false), Quiet(), nullptr), dir / "b.h5");
  EXPECT_EQ(test::ReadFile(dir / "a.h5"), test::ReadFile(dir / "b.h5"));
  const FailureSet back = LoadFailureSet(dir / "a.h5");
  ASSERT_EQ(back.configurations.size(), set.configurations.size());
  for (size_t k = 0; k < set.configurations.size(); ++k) {
    EXPECT_EQ(back.configurations[k].name, set.configurations[k].name);
    EXPECT_EQ(back.configurations[k].failed, set.configurations[k].failed);
    EXPECT_EQ(back.configurations[k].table.T, set.configurations[k].table.T);
    EXPECT_EQ(back.configurations[k].utilisation, set.configurations[k].utilisation);
    EXPECT_EQ(back.configurations[k].utilisation.size(), static_cast<size_t>(set.configurations[k].table.nodes()));
  }
  EXPECT_EQ(back.layout.FailureGroups().size(), 3u);
  // A failure set is not a table: LoadTable says what it is.
  try {
    LoadTable(dir / "a.h5");
    ADD_FAILURE() << "loaded as a table";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("failure set"), std::string::npos) << e.what();
  }
  // Untrusted: read in a child first, then here.
  LoadOptions untrusted;
  untrusted.isolate = true;
  EXPECT_EQ(LoadFailureSet(dir / "a.h5", untrusted).configurations.size(), 4u);
}

// With the nodes' utilisation stored (box tables), the worst margin is a lower bound of the exact
// one, min over failures of 1 - u(tau), on tau inside and beyond the box; a utilisation array of the
// wrong length, with a negative value or a NaN, is refused by the runtime and by the loader.
TEST(FailureTables, UtilisationBoundsTheMarginAndBadArraysAreRefused) {
  const FailureSet& set = OsvSet();
  const auto rt = set.Runtime();
  ASSERT_NE(rt->data.utilisation, nullptr);
  ConfigurationAllocator a(rt->data);
  ASSERT_TRUE(a.ready());
  std::vector<AttainabilityLp> lps;
  for (size_t k = 1; k < set.configurations.size(); ++k) lps.emplace_back(set.layout, set.configurations[k].failed);
  const Table& t = set.configurations[0].table;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.3, 1.3);
  double gap = 0.0;
  int inside = 0;
  for (int s = 0; s < 2000; ++s) {
    // Half the samples small (most inside every failure's capacity), half up to 1.3x the box.
    const double size = s % 2 == 0 ? 0.1 : 1.0;
    const double tau[3] = {size * u(rng) * t.axis_x.back(), size * u(rng) * t.axis_y.back(),
                           size * u(rng) * t.axis_n.back()};
    double exact = std::numeric_limits<double>::infinity();
    for (AttainabilityLp& lp : lps) exact = std::min(exact, 1.0 - lp.Utilisation(Eigen::Vector3d(tau[0], tau[1], tau[2])));
    const double margin = a.Analyse(tau).worst_margin;
    ASSERT_FALSE(std::isnan(margin)) << "every failure table has utilisation";
    EXPECT_LE(margin, exact + 1e-9) << tau[0] << ", " << tau[1] << ", " << tau[2];
    if (std::isfinite(exact) && exact > 0.0) {
      gap = std::max(gap, exact - margin);
      ++inside;
    }
  }
  std::printf("margin bound: %d of 2000 tau inside every failure's capacity, the bound up to %.3f below the exact margin\n",
              inside, gap);
  EXPECT_GT(inside, 100);
  ConfigurationCheck check;
  ConfigurationData d = rt->data;
  d.utilisation_length -= 1;
  ConfigurationAllocator shorter(d, AllocatorOptions{}, &check);
  EXPECT_EQ(check.error, ConfigurationError::kUtilisation);
  EXPECT_FALSE(shorter.ready());
  std::vector<double> bad = rt->utilisation;
  for (double value : {-1.0, std::numeric_limits<double>::quiet_NaN()}) {
    bad[7] = value;
    d = rt->data;
    d.utilisation = bad.data();
    ConfigurationAllocator refused(d, AllocatorOptions{}, &check);
    EXPECT_EQ(check.error, ConfigurationError::kUtilisation) << value;
  }
  TempDir dir;
  FailureSet broken = set;
  broken.configurations[1].utilisation[3] = -0.5;
  WriteFailureSet(broken, dir / "broken.h5");
  try {
    LoadFailureSet(dir / "broken.h5");
    ADD_FAILURE() << "a negative utilisation loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tables/1/utilisation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("element 3"), std::string::npos) << e.what();
  }
  // A file without utilisation (written before it was stored) loads, and its analysis falls back
  // to the lookup rule: bit k where configuration k's lookup saturates; no margin.
  FailureSet older = set;
  for (FailureConfiguration& c : older.configurations) c.utilisation.clear();
  WriteFailureSet(older, dir / "older.h5");
  const FailureSet loaded = LoadFailureSet(dir / "older.h5");
  const auto old_rt = loaded.Runtime();
  EXPECT_EQ(old_rt->data.utilisation, nullptr);
  ConfigurationAllocator lookup_rule(old_rt->data);
  ASSERT_TRUE(lookup_rule.ready());
  int differ = 0;
  for (int s = 0; s < 500; ++s) {
    const double tau[3] = {u(rng) * t.axis_x.back(), u(rng) * t.axis_y.back(), u(rng) * t.axis_n.back()};
    const Consequence q = lookup_rule.Analyse(tau);
    EXPECT_TRUE(std::isnan(q.worst_margin));
    std::uint32_t want = 0;
    for (int k = 0; k < lookup_rule.configurations(); ++k) {
      double forces[2 * kMaxThrusters];
      const AllocStatus st = lookup_rule.table_allocator(k).Forces(tau, forces);
      if (st == AllocStatus::kSaturated || st == AllocStatus::kInfeasible || st == AllocStatus::kInvalid) want |= 1U << k;
    }
    EXPECT_EQ(q.lost, want);
    differ += q.lost != a.Analyse(tau).lost ? 1 : 0;
  }
  EXPECT_GT(differ, 0) << "the utilisation changed no answer";
  broken = set;
  broken.configurations[2].utilisation.clear();
  WriteFailureSet(broken, dir / "partial.h5");
  try {
    LoadFailureSet(dir / "partial.h5");
    ADD_FAILURE() << "a set with utilisation for some tables only loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("every table with authority has a utilisation, or none does"), std::string::npos)
        << e.what();
  }
}

// Each configuration: the failed thrusters get exactly zero and hold their angle; the working ones
// get what the configuration's own table gives; switching and allocating never touch the heap.
TEST(FailureTables, FailedThrustersGetExactlyZeroAndSwitchingIsHeapFree) {
  const FailureSet& set = OsvSet();
  const auto rt = set.Runtime();
  ConfigurationCheck check;
  ConfigurationAllocator a(rt->data, AllocatorOptions{}, &check);
  ASSERT_TRUE(check.ok()) << ToString(check.error);
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ThrusterCommand cmd[kMaxThrusters], own[kMaxThrusters];
  long allocations = 0;
  for (int k = 0; k < a.configurations(); ++k) {
    const FailureConfiguration& c = set.configurations[static_cast<size_t>(k)];
    Allocator reference(TableView::Create(c.table.Data()));
    for (int s = 0; s < 500; ++s) {
      const double tau[3] = {800.0 * u(rng), 500.0 * u(rng), 20000.0 * u(rng)};
      test::AllocationCounter::Begin();
      a.SetConfiguration(k);
      double produced[3];
      const AllocStatus st = a.Allocate(tau, cmd, produced);
      const Consequence q = a.Analyse(tau);
      allocations += test::AllocationCounter::End();
      (void)q;
      reference.SetAngles(std::vector<double>(4, 0.0).data());
      const AllocStatus want = reference.Allocate(tau, own);
      EXPECT_EQ(st, want);
      int j = 0;
      for (int i = 0; i < set.thrusters(); ++i) {
        if (std::find(c.failed.begin(), c.failed.end(), i) != c.failed.end()) {
          EXPECT_EQ(cmd[i].tx, 0.0);
          EXPECT_EQ(cmd[i].ty, 0.0);
          EXPECT_EQ(cmd[i].thrust, 0.0);
          EXPECT_EQ(cmd[i].speed, 0.0);
          EXPECT_TRUE(cmd[i].held);
        } else {
          EXPECT_EQ(cmd[i].tx, own[j].tx);
          EXPECT_EQ(cmd[i].ty, own[j].ty);
          ++j;
        }
      }
      if (st == AllocStatus::kOk) {
        for (int ax = 0; ax < 3; ++ax) EXPECT_NEAR(produced[ax], tau[ax], 1e-9 * (std::fabs(tau[ax]) + 1.0));
      }
    }
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_FALSE(a.SetConfiguration(a.configurations()));
  EXPECT_FALSE(a.SetConfiguration(-1));
}

// check's item on the stored utilisation: it passes on the built set (every node's u against its
// status, every node re-solved), and refuses a set whose u disagrees with a status or with the LP,
// naming the node.
TEST(FailureTables, CheckRefusesStoredUtilisationThatDisagrees) {
  FailureSet set = OsvSet();
  const size_t k = 1;
  const long nodes = set.configurations[k].table.nodes();
  for (size_t c = 0; c < set.configurations.size(); ++c) {
    const std::vector<CheckItem> items = CheckStoredUtilisation(set, c, c == k ? nodes : 100, 7);
    if (!set.configurations[c].authority) {
      EXPECT_TRUE(items.empty());
      continue;
    }
    ASSERT_EQ(items.size(), 2u) << set.configurations[c].name;
    for (const CheckItem& i : items) EXPECT_TRUE(i.pass) << set.configurations[c].name << ": " << i.name << " " << i.detail;
  }
  const Table& t = set.configurations[k].table;
  long saturated = -1, inside = -1;
  for (long j = 0; j < nodes; ++j) {
    const bool sat = t.status[static_cast<size_t>(j)] == static_cast<std::int8_t>(NodeStatus::kSaturated);
    if (sat && saturated < 0) saturated = j;
    if (!sat && inside < 0 && set.configurations[k].utilisation[static_cast<size_t>(j)] > 0.2) inside = j;
  }
  ASSERT_GE(saturated, 0);
  ASSERT_GE(inside, 0);
  // A saturated node stored as attainable: the status item fails.
  FailureSet bad = set;
  bad.configurations[k].utilisation[static_cast<size_t>(saturated)] = 0.5;
  std::vector<CheckItem> items = CheckStoredUtilisation(bad, k, 10, 7);
  ASSERT_EQ(items.size(), 2u);
  EXPECT_FALSE(items[0].pass);
  EXPECT_NE(items[0].detail.find("node " + std::to_string(saturated)), std::string::npos) << items[0].detail;
  // An attainable node's u off by 10 %, still below 1: the status item passes, the re-solve fails.
  bad = set;
  bad.configurations[k].utilisation[static_cast<size_t>(inside)] *= 0.9;
  items = CheckStoredUtilisation(bad, k, nodes, 7);
  ASSERT_EQ(items.size(), 2u);
  EXPECT_TRUE(items[0].pass) << items[0].detail;
  EXPECT_FALSE(items[1].pass);
  EXPECT_NE(items[1].detail.find("node " + std::to_string(inside)), std::string::npos) << items[1].detail;
}

// The consequence analysis against the exact attainability LP, 10,000 seeded tau per
// configuration: a table that gives tau exactly proves it attainable (never a disagreement); a
// table that saturates where the LP finds tau attainable is allowed only in a cell touching the
// attainable boundary (a corner node the LP finds unattainable).
TEST(FailureTables, ConsequenceAgreesWithTheExactAttainabilityTest) {
  const FailureSet& set = OsvSet();
  const auto rt = set.Runtime();
  ConfigurationAllocator a(rt->data);
  ASSERT_TRUE(a.ready());
  std::mt19937_64 rng(2022);
  for (int k = 1; k < a.configurations(); ++k) {
    const FailureConfiguration& c = set.configurations[static_cast<size_t>(k)];
    AttainabilityLp lp(set.layout, c.failed);
    const Table& t = c.table;
    std::uniform_real_distribution<double> ux(t.axis_x.front(), t.axis_x.back()), uy(t.axis_y.front(), t.axis_y.back()),
        un(t.axis_n.front(), t.axis_n.back());
    // The stored node utilisations are the LP's, and agree with the generator's node statuses.
    ASSERT_EQ(c.utilisation.size(), static_cast<size_t>(t.nodes())) << c.name;
    for (size_t j = 0; j < c.utilisation.size(); ++j) {
      const bool saturated = t.status[j] == static_cast<std::int8_t>(NodeStatus::kSaturated);
      if (saturated) {
        EXPECT_GE(c.utilisation[j], 1.0 - 1e-6) << c.name << " node " << j;
      } else {
        EXPECT_LE(c.utilisation[j], 1.0 + 1e-6) << c.name << " node " << j;
      }
    }
    int attainable = 0, lost = 0, boundary = 0, saturating = 0, beyond_lookup = 0;
    std::map<long, bool> cell_out;  // cell -> some corner unattainable
    for (int s = 0; s < 10000; ++s) {
      const double tau[3] = {ux(rng), uy(rng), un(rng)};
      const bool exact = lp.Attainable(Eigen::Vector3d(tau[0], tau[1], tau[2]));
      const bool flagged = (a.Analyse(tau).lost >> k) & 1U;
      // The rule without utilisation: the configuration's lookup saturates.
      double forces[2 * kMaxThrusters];
      const AllocStatus st = a.table_allocator(k).Forces(tau, forces);
      const bool saturates = st == AllocStatus::kSaturated || st == AllocStatus::kInfeasible || st == AllocStatus::kInvalid;
      saturating += saturates && exact ? 1 : 0;
      beyond_lookup += flagged && !saturates ? 1 : 0;
      attainable += exact ? 1 : 0;
      lost += flagged ? 1 : 0;
      if (!flagged) {
        EXPECT_TRUE(exact) << c.name << ": the table gives (" << tau[0] << ", " << tau[1] << ", " << tau[2]
                           << ") but the LP finds it unattainable";
      } else if (exact) {
        // The cell's corners: one of them must be beyond the attainable set (decided once per cell).
        int i[3];
        const long cell_index = test::CellOf(t, tau, i);
        auto known = cell_out.find(cell_index);
        if (known == cell_out.end()) {
          const bool out = test::SomeCorner(t, i, [&lp](const Eigen::Vector3d& corner) { return !lp.Attainable(corner); });
          known = cell_out.emplace(cell_index, out).first;
        }
        const bool corner_out = known->second;
        EXPECT_TRUE(corner_out) << c.name << ": flagged lost inside a cell whose corners are all attainable";
        ++boundary;
      }
    }
    std::printf("%s: %d of 10000 attainable, %d flagged lost, %d boundary-cell disagreements (%d where the lookup "
                "saturates)\n", c.name.c_str(), attainable, lost, boundary, saturating);
    EXPECT_GT(attainable, 500);  // both answers exercised
    EXPECT_GT(10000 - attainable, 500);
    // The utilisation bound flags only where the lookup saturates too, and fewer attainable tau.
    EXPECT_EQ(beyond_lookup, 0) << c.name;
    EXPECT_LT(boundary, saturating) << c.name;
  }
}

// With capacity-shell tables (the default grid of a fully limited layout) a configuration's table
// saturates exactly when rho = |tau|_c / c(p) > 1, c(p) the blend of the face cell's certified
// boundary nodes: an attainable point (a convex blend of attainable nodes), so the table never
// overstates the capacity: u(tau) <= rho(tau) for every tau (u the exact utilisation, homogeneous
// of degree 1). That is asserted on 10,000 seeded tau per configuration, with the agreement of
// the lost bits; the disagreements (flagged lost though attainable) lie between the interpolated
// and the exact boundary, and how far below the exact capacity (1 - u / rho) is reported.
TEST(FailureTables, ShellConsequenceNeverOverstatesCapacity) {
  std::string text = test::ReadFile(kSource + "/tables/layouts/mss-osv-360.yaml");
  text = text.substr(0, text.find("\ngrid:")) + "\n";
  const FailureSet set = BuildFailureSet(ParseLayout(text, "mss-osv-360.yaml"), Quiet(), nullptr);
  const auto rt = set.Runtime();
  ConfigurationAllocator a(rt->data);
  ASSERT_TRUE(a.ready());
  std::mt19937_64 rng(2023);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d span(1200.0, 700.0, 45000.0);
  for (int k = 1; k < a.configurations(); ++k) {
    const FailureConfiguration& c = set.configurations[static_cast<size_t>(k)];
    ASSERT_TRUE(c.table.is_shells()) << c.name;
    AttainabilityLp lp(set.layout, c.failed);
    const TableView& view = a.table_allocator(k).view();
    int attainable = 0, disagree = 0;
    double deepest = 0.0;
    for (int s = 0; s < 10000; ++s) {
      const double tau[3] = {span(0) * u(rng), span(1) * u(rng), span(2) * u(rng)};
      const double util = lp.Utilisation(Eigen::Vector3d(tau[0], tau[1], tau[2]));
      const bool exact = util <= 1.0 + kAttainabilitySlack;
      const Consequence q = a.Analyse(tau);
      const bool flagged = (q.lost >> k) & 1U;
      capacity_shells::Cell cell;
      ASSERT_TRUE(capacity_shells::Locate(view, tau, &cell));
      EXPECT_LE(util, cell.rho * (1.0 + 1e-9)) << c.name << ": the table's capacity exceeds the exact one";
      EXPECT_EQ(flagged, cell.rho > 1.0) << c.name;
      EXPECT_LE(q.worst_margin, 1.0 - cell.rho + 1e-12);
      attainable += exact ? 1 : 0;
      if (flagged && exact) {
        ++disagree;
        deepest = std::max(deepest, 1.0 - util / cell.rho);
      }
    }
    std::printf("%s (shells): %d of 10000 attainable, %d of them flagged lost, the interpolated capacity up to "
                "%.1f %% below the exact one there\n", c.name.c_str(), attainable, disagree, 100.0 * deepest);
    EXPECT_GT(attainable, 500);
    EXPECT_GT(10000 - attainable, 500);
  }
}

// The C API over a failure set gives the C++ allocator's commands and consequence bits.

TEST(FailureTables, CApiMatchesTheCppAllocator) {
  const FailureSet& set = OsvSet();
  const auto rt = set.Runtime();
  ConfigurationAllocator cpp(rt->data);
  std::vector<thrustlut_table> tables;
  for (int k = 0; k < rt->data.count; ++k) tables.push_back(test::ToCTable(rt->tables[static_cast<size_t>(k)]));
  thrustlut_failure_set cset{rt->data.count, tables.data(), rt->data.thrusters,
                             reinterpret_cast<const signed char*>(rt->active.data()),
                             reinterpret_cast<const signed char*>(rt->authority.data()),
                             rt->data.utilisation, rt->data.utilisation_length};
  thrustlut_configuration_allocator c;
  const char* why = nullptr;
  ASSERT_EQ(thrustlut_configuration_allocator_init(&c, &cset, -1.0, &why), 0) << why;
  EXPECT_EQ(thrustlut_configuration(&c), 0);
  EXPECT_NE(thrustlut_set_configuration(&c, 99), 0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ThrusterCommand want[kMaxThrusters];
  thrustlut_command got[THRUSTLUT_MAX_THRUSTERS];
  for (int k = 0; k < cpp.configurations(); ++k) {
    ASSERT_EQ(thrustlut_set_configuration(&c, k), 0);
    cpp.SetConfiguration(k);
    EXPECT_EQ(thrustlut_configuration(&c), k);
    for (int s = 0; s < 200; ++s) {
      const double tau[3] = {800.0 * u(rng), 500.0 * u(rng), 20000.0 * u(rng)};
      EXPECT_EQ(static_cast<int>(thrustlut_allocate_configured(&c, tau, got, nullptr)),
                static_cast<int>(cpp.Allocate(tau, want)));
      for (int i = 0; i < set.thrusters(); ++i) {
        EXPECT_EQ(got[i].thrust, want[i].thrust);
        EXPECT_EQ(got[i].azimuth, want[i].azimuth);
      }
      double margin = 0.0;
      EXPECT_EQ(thrustlut_consequence(&c, tau, &margin), static_cast<unsigned long>(cpp.Analyse(tau).lost));
    }
  }
  thrustlut_failure_set broken = cset;
  broken.count = 0;
  EXPECT_NE(thrustlut_configuration_allocator_init(&c, &broken, -1.0, &why), 0);
  EXPECT_EQ(thrustlut_configuration(&c), -1);
}

// The generated header's kFailureSet (thrustlut_add_table FAILURE_TABLES) is the HDF5 file's set:
// the same commands and consequence bits in every configuration.
TEST(FailureTables, GeneratedHeaderServesTheSameSet) {
  namespace gen = thrustlut::tables::mss_osv_360_failures;
  static_assert(gen::kConfigurations == 4 && gen::kThrusters == 4);
  EXPECT_STREQ(gen::kConfigurationNames[1], "bow");
  const FailureSet set = LoadFailureSet(MSS_OSV_360_FAILURES_H5);
  EXPECT_EQ(set.layout_sha256, gen::kLayoutSha256);
  // Both generated headers are what the loaded set gives: byte for byte (the banner names the
  // layout file the build used).
  FailureSet named = set;
  named.layout.source = "mss-osv-360.yaml";
  const std::string h5 = MSS_OSV_360_FAILURES_H5;
  const std::string stem = h5.substr(0, h5.size() - 3);
  EXPECT_TRUE(GenerateCppFailureHeader(named) == test::ReadFile(stem + ".hpp")) << "C++ header differs";
  EXPECT_TRUE(GenerateCFailureHeader(named) == test::ReadFile(stem + ".h")) << "C header differs";
  const auto rt = set.Runtime();
  ConfigurationCheck check;
  ConfigurationAllocator from_header(gen::kFailureSet, AllocatorOptions{}, &check);
  ASSERT_TRUE(check.ok()) << ToString(check.error);
  ConfigurationAllocator from_file(rt->data);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ThrusterCommand a[kMaxThrusters], b[kMaxThrusters];
  for (int k = 0; k < gen::kConfigurations; ++k) {
    from_header.SetConfiguration(k);
    from_file.SetConfiguration(k);
    for (int s = 0; s < 300; ++s) {
      const double tau[3] = {1200.0 * u(rng), 700.0 * u(rng), 40000.0 * u(rng)};
      EXPECT_EQ(from_header.Allocate(tau, a), from_file.Allocate(tau, b));
      for (int i = 0; i < gen::kThrusters; ++i) EXPECT_EQ(a[i].thrust, b[i].thrust);
      EXPECT_EQ(from_header.Analyse(tau).lost, from_file.Analyse(tau).lost);
    }
  }
}

TEST(FailureTables, CommandLineConfigurationAndConsequence) {
  TempDir dir;
  const std::string layout = kSource + "/tables/layouts/kajiwara2009-limited.yaml";
  const test::CommandResult g = test::Run(test::Q(test::Exe()) + " generate " + test::Q(layout) + " --failure-tables -o " +
                                          test::Q(dir / "k.h5") + " --c-header " + test::Q(dir / "k.h") + " --quiet");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  {
    // The C header is the written set's (past the banner, which names the layout file as given).
    const std::string written = test::ReadFile(dir / "k.h"), again = GenerateCFailureHeader(LoadFailureSet(dir / "k.h5"));
    EXPECT_TRUE(written.substr(written.find('\n')) == again.substr(again.find('\n')));
    EXPECT_NE(written.find("failure_set(thrustlut_table tables[4])"), std::string::npos);
  }
  const test::CommandResult ck = test::Run(test::Q(test::Exe()) + " check " + test::Q(dir / "k.h5"));
  EXPECT_EQ(ck.exit_code, 0) << ck.out;
  EXPECT_NE(ck.out.find("PASS  bow (2 thrusters)"), std::string::npos) << ck.out;
  const test::CommandResult r = test::Run(test::Q(test::Exe()) + " allocate " + test::Q(dir / "k.h5") +
                                              " --configuration bow --consequence",
                                          "X,Y,N\n0.1,0,0\n0.3,0.1,0.05\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = [&] {
    std::vector<std::string> v;
    std::string line;
    std::istringstream in(r.out);
    while (std::getline(in, line)) v.push_back(line);
    return v;
  }();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[0].find(",lost_aft-starboard,margin_aft-starboard,lost_aft-port,margin_aft-port,lost_bow,margin_bow,margin"),
            std::string::npos)
      << lines[0];
  // bow is thruster 3: its five columns (T3x, T3y, thrust3, angle3, speed3) are exactly zero.
  auto field = [](const std::string& row, int col) {
    std::istringstream in(row);
    std::string f;
    for (int c = 0; c <= col; ++c) std::getline(in, f, ',');
    return f;
  };
  for (int col = 14; col < 19; ++col) EXPECT_EQ(field(lines[1], col), "0") << col;
  EXPECT_EQ(field(lines[1], 3), "ok");
  EXPECT_EQ(field(lines[1], 22), "0");  // 0.1 surge: every single failure still gives it
  {
    // 300 seeded rows inside and beyond capacity: margin_<group> is the runtime's margin of that
    // configuration, margin the least of them.
    const FailureSet set = LoadFailureSet(dir / "k.h5");
    const auto rt = set.Runtime();
    ConfigurationAllocator a(rt->data);
    ASSERT_TRUE(a.ready());
    std::vector<std::string> groups;
    for (const FailureConfiguration& c : set.configurations) groups.push_back(c.name);
    const TableView& v = a.table_allocator(0).view();
    const double scale[3] = {1.2 / v.inv_scale(0), 1.2 / v.inv_scale(1), 1.2 / v.inv_scale(2)};
    const test::CommandResult seeded = test::Run(test::Q(test::Exe()) + " allocate " + test::Q(dir / "k.h5") +
                                                     " --configuration bow --consequence",
                                                 test::SeededDemands(/*seed=*/32, 300, scale));
    ASSERT_EQ(seeded.exit_code, 0) << seeded.err;
    EXPECT_EQ(test::ExpectConsequenceColumns(a, groups, seeded.out), 300);
  }
  const test::CommandResult bad = test::Run(test::Q(test::Exe()) + " allocate " + test::Q(dir / "k.h5") +
                                                " --configuration stern",
                                            "X,Y,N\n0,0,0\n");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--configuration = 'stern'"), std::string::npos) << bad.err;
  // The same message as attainable's (one helper): every configuration, the intact one first.
  EXPECT_NE(bad.err.find("has no such configuration (it has intact, "), std::string::npos) << bad.err;
  const test::CommandResult plain = test::Run(test::Q(test::Exe()) + " allocate " + test::Q(QUAD_H5) + " --consequence",
                                              "X,Y,N\n0,0,0\n");
  EXPECT_EQ(plain.exit_code, 2);
  EXPECT_NE(plain.err.find("is not a failure set"), std::string::npos) << plain.err;
}

// check on a failure set: --accuracy measures and gates every configuration's table as a table's;
// --layout compares the intact layout's hash and the redundancy groups.
TEST(FailureTables, CheckMeasuresEveryConfigurationAndMatchesTheLayout) {
  TempDir dir;
  const std::string layout = kSource + "/tables/layouts/kajiwara2009-limited.yaml";
  const std::string exe = test::Q(test::Exe());
  // The limited paper layout with its default capacity shells (the command once crashed planning
  // a shell failure set), and on its file's 17-point box.
  std::string text = test::ReadFile(layout);
  test::WriteFile(dir / "shells.yaml", text.substr(0, text.find("\ngrid:")) + "\n");
  ASSERT_EQ(test::Run(exe + " generate " + test::Q(dir / "shells.yaml") + " --failure-tables -o " + test::Q(dir / "s.h5") +
                      " --quiet")
                .exit_code,
            0);
  ASSERT_EQ(test::Run(exe + " generate " + test::Q(layout) + " --failure-tables -o " + test::Q(dir / "k.h5") + " --quiet")
                .exit_code,
            0);
  const test::CommandResult acc = test::Run(exe + " check " + test::Q(dir / "s.h5") + " --accuracy --samples 500");
  EXPECT_EQ(acc.exit_code, 0) << acc.out << acc.err;
  for (const char* name : {"intact", "aft-starboard", "aft-port", "bow"}) {
    EXPECT_NE(acc.out.find(std::string("PASS  ") + name + " ("), std::string::npos) << name << "\n" << acc.out;
  }
  EXPECT_NE(acc.out.find("accuracy OK"), std::string::npos) << acc.out;
  // On the box, two forward-only azimuths cannot give a small tau without fighting each other, so
  // the cells touching tau = 0 are far from optimal: the default gates fail those configurations.
  const test::CommandResult box = test::Run(exe + " check " + test::Q(dir / "k.h5") + " --accuracy --samples 500 --json");
  EXPECT_EQ(box.exit_code, 1) << box.out;
  const nlohmann::json j = nlohmann::json::parse(box.out);
  EXPECT_FALSE(j["pass"].get<bool>());
  ASSERT_EQ(j["configurations"].size(), 4u);
  EXPECT_TRUE(j["configurations"][0]["pass"].get<bool>()) << j["configurations"][0]["failures"];
  EXPECT_FALSE(j["configurations"][3]["pass"].get<bool>());
  EXPECT_EQ(j["configurations"][3]["name"], "bow");

  EXPECT_EQ(test::Run(exe + " check " + test::Q(dir / "k.h5") + " --layout " + test::Q(layout)).exit_code, 0);
  // The same thrusters with other groups hash alike (groups are not hashed), but the set does not
  // belong to them.
  test::WriteFile(dir / "grouped.yaml", test::ReadFile(layout) +
                                            "\nredundancy_groups:\n  - {name: aft, thrusters: [aft-starboard, aft-port]}\n");
  const test::CommandResult other = test::Run(exe + " check " + test::Q(dir / "k.h5") + " --layout " +
                                              test::Q(dir / "grouped.yaml"));
  EXPECT_EQ(other.exit_code, 1) << other.out;
  EXPECT_NE(other.out.find("redundancy_groups: the set has 3 group failures, the layout 2 groups"), std::string::npos)
      << other.out;
  const test::CommandResult wrong = test::Run(exe + " check " + test::Q(dir / "k.h5") + " --layout " +
                                              test::Q(kSource + "/tables/layouts/kajiwara2009.yaml"));
  EXPECT_EQ(wrong.exit_code, 1) << wrong.out;
  EXPECT_NE(wrong.out.find("does not belong to"), std::string::npos) << wrong.out;
}

// attainable on a failure set (and a combination set): each boundary point of the slices, found by
// the attainability LP, is on the boundary by the generator's exact test of the remaining
// thrusters: 0.1 % inside attainable, 0.1 % beyond not.
TEST(FailureTables, AttainableSlicesOfAConfigurationLieOnItsBoundary) {
  TempDir dir;
  const std::string exe = test::Q(test::Exe());
  const test::CommandResult r = test::Run(exe + " attainable " + test::Q(MSS_OSV_360_FAILURES_H5) +
                                          " --configuration stern-port-room --directions 36 -o " + test::Q(dir / "a.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const FailureSet set = LoadFailureSet(MSS_OSV_360_FAILURES_H5);
  const int k = set.Find("stern-port-room");
  ASSERT_GT(k, 0);
  const AllocationModel model(RemainingLayout(set.layout, set.configurations[static_cast<size_t>(k)].failed));
  const auto rows = test::CsvRows(test::ReadFile(dir / "a.csv"));
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0], (std::vector<std::string>{"slice", "value", "angle", "X", "Y", "N"}));
  int points = 0;
  for (size_t row = 1; row < rows.size(); ++row) {
    const std::vector<std::string>& f = rows[row];
    ASSERT_EQ(f.size(), 6u) << row;
    if (f[0] == "box") continue;
    const Eigen::Vector3d p(std::stod(f[3]), std::stod(f[4]), std::stod(f[5]));
    if (p.norm() == 0.0) continue;
    EXPECT_TRUE(Saturate(model, 0.999 * p, SaturationPolicy::kDirection).attainable) << p.transpose();
    EXPECT_FALSE(Saturate(model, 1.001 * p, SaturationPolicy::kDirection).attainable) << p.transpose();
    ++points;
  }
  EXPECT_GT(points, 2 * 36);
  // --configuration is refused on a table, and an unknown configuration is named with the others.
  const test::CommandResult bad = test::Run(exe + " attainable " + test::Q(QUAD_H5) + " --configuration bow");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("is a table, not a failure set"), std::string::npos) << bad.err;
  const test::CommandResult none = test::Run(exe + " attainable " + test::Q(MSS_OSV_360_FAILURES_H5) +
                                             " --configuration engine-room");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("has no such configuration (it has intact, bow, stern-stbd-room, stern-port-room)"),
            std::string::npos)
      << none.err;
}

}  // namespace

}  // namespace thrustlut
