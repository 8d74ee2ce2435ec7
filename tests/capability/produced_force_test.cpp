// The force the commands produce, always (issue 32; docs/allocation.md#thruster-command): whatever
// the status, `produced` (C++ and C API) and the CLI's X_out, Y_out, N_out are the force that the
// returned thrusts and angles give, computed here from the layout's thruster positions alone (an
// azimuth's thrust along its azimuth, a tunnel's signed thrust along its mount: not the runtime's
// A~ T~), and every command lies in its sector and within its rating. Over every configuration of
// the build's failure sets (mss_osv_360_failures, mss_osv_refit_failures) and of failure sets whose
// bow-pair failure leaves the quad layout's narrow aft sectors unable to push ahead (infeasible
// nodes, built with ALLOW_INFEASIBLE from tests/capability/layouts/): a convex one, also in units
// scaled by 1e-3 and 1e5, and one with a forbidden zone (combination sets).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "c_table.hpp"
#include "test_util.hpp"
#include "thrustlut/combination_configuration_allocator.hpp"
#include "thrustlut/configuration_allocator.hpp"
#include "thrustlut/runtime.h"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

/// Printed with every result, so a failure can be replayed.
constexpr std::uint64_t kSeed = 20261225;
/// Demands per configuration (C++); the C API and the CLI repeat fewer.
constexpr int kSamples = 10000;
constexpr int kCSamples = 1000;
constexpr int kCliRows = 100;
/// The commands' force and `produced` are two sums of a few thrusts times lever arms: they agree
/// to round-off, relative to the axis's force scale (the table's extent along it).
constexpr double kForceTolerance = 1e-12;
/// A thrust within its rating, a swing within its sector, to round-off (relative to the rating; rad).
constexpr double kLimitTolerance = 1e-12;
constexpr double kSectorTolerance = 1e-12;
/// Demand magnitudes, as a cube-norm fraction of the table's box: 0.1 % to 150 %, log-uniform.
constexpr double kSmallest = 1e-3;
constexpr double kLargest = 1.5;
constexpr double kTwoPi = 6.283185307179586;

const FailureSet& Committed(const std::string& path) {
  static std::map<std::string, std::unique_ptr<FailureSet>> loaded;
  auto& p = loaded[path];
  if (!p) p = std::make_unique<FailureSet>(LoadFailureSet(path));
  return *p;
}

// The quad layout with 40 deg sectors and the bow pair on one switchboard
// (tests/capability/layouts/quad-narrow*.yaml, built with ALLOW_INFEASIBLE): without it the aft
// pair points astern only, so most of the box is infeasible. Forces scaled by s = 1, 1e-3 or 1e5
// (positions kept); `zone`: a forbidden zone in aft-port's sector (a failure set of combination sets).
const FailureSet& NarrowSet(double s, bool zone) {
  if (zone) return Committed(QUAD_NARROW_ZONE_H5);
  return Committed(s == 1.0 ? QUAD_NARROW_H5 : s < 1.0 ? QUAD_NARROW_SMALL_H5 : QUAD_NARROW_LARGE_H5);
}

// The force of commands on `layout` from their thrusts and directions alone: an azimuth's thrust
// along its azimuth, a tunnel's signed thrust along its mount; the moment x F_y - y F_x
// (docs/allocation.md#frame). Cmd: ThrusterCommand or thrustlut_command.
template <class Cmd>
std::array<double, 3> CommandForce(const Layout& layout, const Cmd* cmd) {
  std::array<double, 3> f = {0.0, 0.0, 0.0};
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const Thruster& t = layout.thrusters[i];
    const double direction = t.fixed_axis() ? t.mount_angle : cmd[i].azimuth;
    const double fx = cmd[i].thrust * std::cos(direction), fy = cmd[i].thrust * std::sin(direction);
    f[0] += fx;
    f[1] += fy;
    f[2] += t.x * fy - t.y * fx;
  }
  return f;
}

// Sector and rating of every command (the layout's own unit: a pieced one's whole sector), and its
// azimuth the mount plus its swing. Returns the first violation, or "".
template <class Cmd>
std::string LimitViolation(const Layout& layout, const Cmd* cmd) {
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const Thruster& t = layout.thrusters[i];
    std::ostringstream why;
    why.precision(17);
    why << t.name << ": thrust " << cmd[i].thrust << ", theta " << cmd[i].theta << ", azimuth " << cmd[i].azimuth;
    const double rating = t.max_thrust * (1.0 + kLimitTolerance);
    if (t.fixed_axis()) {
      if (cmd[i].thrust > rating || -cmd[i].thrust > t.max_reverse_thrust * (1.0 + kLimitTolerance)) return why.str();
      if (cmd[i].azimuth != t.mount_angle || cmd[i].ty != 0.0) return why.str() + " (tunnel off its axis)";
      continue;
    }
    if (!(cmd[i].thrust >= 0.0) || cmd[i].thrust > rating) return why.str() + " (rating)";
    if (std::fabs(cmd[i].theta) > t.max_swing + kSectorTolerance) return why.str() + " (sector)";
    if (std::fabs(std::remainder(cmd[i].azimuth - t.mount_angle - cmd[i].theta, kTwoPi)) > kSectorTolerance) {
      return why.str() + " (azimuth is not mount + theta)";
    }
  }
  return "";
}

// Seeded demands: a uniform direction in the box's coordinates, a log-uniform cube norm from
// kSmallest to kLargest of the box (scale[a]: the table's extent along axis a).
class Demands {
 public:
  Demands(std::uint64_t seed, const double scale[3]) : rng_(seed), scale_{scale[0], scale[1], scale[2]} {}
  void Next(double tau[3]) {
    double d[3], norm = 0.0;
    do {
      for (double& x : d) x = u_(rng_);
      norm = std::max({std::fabs(d[0]), std::fabs(d[1]), std::fabs(d[2])});
    } while (norm == 0.0);
    const double m = std::exp(std::log(kSmallest) + (std::log(kLargest) - std::log(kSmallest)) * v_(rng_));
    for (int a = 0; a < 3; ++a) tau[a] = m * scale_[a] * d[a] / norm;
  }

 private:
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{-1.0, 1.0};
  std::uniform_real_distribution<double> v_{0.0, 1.0};
  double scale_[3];
};

// The worst disagreement found, relative to the force scale, and the rows per status.
struct Tally {
  double worst = 0.0;
  long rows = 0;
  long allocations = 0;
  std::map<std::string, long> statuses;
  std::string Text() const {
    std::ostringstream s;
    s << rows << " rows, worst |A commands - produced| / scale = " << worst << ", statuses:";
    for (const auto& [name, count] : statuses) s << " " << name << " " << count;
    return s.str();
  }
};

// One row: `produced` against the commands' own force, relative to the scale; limits.
template <class Cmd>
void Compare(const Layout& layout, const double tau[3], const char* status, const Cmd* cmd, const double produced[3],
             const double scale[3], Tally* tally, const std::string& where) {
  const std::array<double, 3> f = CommandForce(layout, cmd);
  double worst = 0.0;
  for (int a = 0; a < 3; ++a) worst = std::max(worst, std::fabs(f[a] - produced[a]) / scale[a]);
  tally->worst = std::max(tally->worst, worst);
  ++tally->rows;
  ++tally->statuses[status];
  ASSERT_LE(worst, kForceTolerance) << where << ", status " << status << ", tau (" << tau[0] << ", " << tau[1] << ", "
                                    << tau[2] << "): commands give (" << f[0] << ", " << f[1] << ", " << f[2]
                                    << "), produced (" << produced[0] << ", " << produced[1] << ", " << produced[2] << ")";
  const std::string limits = LimitViolation(layout, cmd);
  ASSERT_EQ(limits, "") << where << ", status " << status;
}

// Configuration k's force scale: its (first) table's extent per axis.
void ScaleOf(const TableView& v, double scale[3]) {
  for (int a = 0; a < 3; ++a) scale[a] = 1.0 / v.inv_scale(a);
}

// Every configuration of `set` through the C++ allocator of its kind: kSamples seeded demands
// each, no heap in switching and allocating.
Tally EveryConfiguration(const FailureSet& set, const std::string& label) {
  const auto rt = set.Runtime();
  std::unique_ptr<ConfigurationAllocator> convex;
  std::unique_ptr<CombinationConfigurationAllocator> pieced;
  if (set.pieced()) {
    pieced = std::make_unique<CombinationConfigurationAllocator>(rt->set_data);
    EXPECT_TRUE(pieced->ready()) << label;
  } else {
    convex = std::make_unique<ConfigurationAllocator>(rt->data);
    EXPECT_TRUE(convex->ready()) << label;
  }
  Tally tally;
  ThrusterCommand cmd[kMaxThrusters];
  for (size_t k = 0; k < set.configurations.size(); ++k) {
    const FailureConfiguration& c = set.configurations[k];
    const int kk = static_cast<int>(k);
    double scale[3];
    if (!c.authority) continue;  // no table: every thruster zero (tested in failure_tables_test)
    ScaleOf(pieced ? pieced->set_allocator(kk).table_allocator(0).view() : convex->table_allocator(kk).view(), scale);
    Demands demands(kSeed + k, scale);
    const std::string where = label + " configuration '" + c.name + "' (seed " + std::to_string(kSeed + k) + ")";
    for (int q = 0; q < kSamples; ++q) {
      double tau[3], produced[3];
      demands.Next(tau);
      test::AllocationCounter::Begin();
      if (q == 0) pieced ? (void)pieced->SetConfiguration(kk) : (void)convex->SetConfiguration(kk);
      const AllocStatus s = pieced ? pieced->Allocate(tau, cmd, produced) : convex->Allocate(tau, cmd, produced);
      tally.allocations += test::AllocationCounter::End();
      Compare(set.layout, tau, ToString(s), cmd, produced, scale, &tally, where);
      if (::testing::Test::HasFatalFailure()) return tally;
    }
  }
  EXPECT_EQ(tally.allocations, 0) << label << ": the runtime must not touch the heap";
  std::cout << "[ produced ] " << label << " (seed " << kSeed << "+k): " << tally.Text() << "\n";
  return tally;
}

TEST(ProducedForce, CommittedFailureSetsEveryConfiguration) {
  for (const std::string path : {MSS_OSV_360_FAILURES_H5, MSS_OSV_REFIT_FAILURES_H5}) {
    const FailureSet& set = Committed(path);
    const Tally t = EveryConfiguration(set, set.layout.name);
    EXPECT_EQ(t.rows, static_cast<long>(kSamples) * static_cast<long>(set.configurations.size())) << path;
  }
}

// The bow pair failed: the aft pair cannot push ahead, the table's cells touch infeasible nodes,
// whose least-violation forces leave the sectors; the commands are their projections, and produced
// says what they give (not the demand, as before the fix).
TEST(ProducedForce, InfeasibleNodesReportTheProjectedCommandsForce) {
  for (double s : {1.0, 1e-3, 1e5}) {
    const FailureSet& set = NarrowSet(s, false);
    long infeasible_nodes = 0;
    for (const FailureConfiguration& c : set.configurations) {
      for (std::int8_t st : c.table.status) infeasible_nodes += st == static_cast<std::int8_t>(NodeStatus::kInfeasible);
    }
    ASSERT_GT(infeasible_nodes, 0) << "the fixture must have infeasible nodes";
    std::ostringstream label;
    label << "quad-narrow x " << s;
    const Tally t = EveryConfiguration(set, label.str());
    EXPECT_GT(t.statuses.count("infeasible") ? t.statuses.at("infeasible") : 0, kSamples / 10) << t.Text();
  }
  const Tally z = EveryConfiguration(NarrowSet(1.0, true), "quad-narrow with a zone");
  EXPECT_GT(z.statuses.count("infeasible") ? z.statuses.at("infeasible") : 0, kSamples / 10) << z.Text();
}

// The reproduction of issue 32 (there on the quad layout with the bow pair failed): an infeasible
// row's produced force was the demand; now it is the commands' force, which here differs from it.
TEST(ProducedForce, TheIssuesReproductionNoLongerEchoesTheDemand) {
  const FailureSet& set = NarrowSet(1.0, false);
  const auto rt = set.Runtime();
  ConfigurationAllocator a(rt->data);
  ASSERT_TRUE(a.SetConfiguration(1));
  ASSERT_EQ(set.configurations[1].name, "bow");
  const double tau[3] = {0.8406, -0.5525, 0.8499};
  ThrusterCommand cmd[kMaxThrusters];
  double produced[3];
  ASSERT_EQ(a.Allocate(tau, cmd, produced), AllocStatus::kInfeasible);
  const std::array<double, 3> f = CommandForce(set.layout, cmd);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(produced[i], f[static_cast<size_t>(i)], kForceTolerance) << i;
  EXPECT_LT(produced[0], 0.0) << "two units pointing astern cannot push ahead";
}

// A combination set whose every answer is infeasible for tau chooses the combination whose
// commands miss tau least: each table's own allocator (a fresh Allocator, the whole command path)
// measures its miss independently of the set's choice. The zone set's bow failure leaves aft-port
// two pieces: 2 combinations.
TEST(ProducedForce, AmongInfeasibleAnswersTheSetTakesTheCommandsThatMissLeast) {
  const FailureSet& set = NarrowSet(1.0, true);
  const auto rt = set.Runtime();
  CombinationOptions stateless;
  stateless.hysteresis = 0.0;
  auto a = std::make_unique<CombinationConfigurationAllocator>(rt->set_data, stateless);
  ASSERT_TRUE(a->ready());
  ASSERT_EQ(set.configurations[1].name, "bow");
  ASSERT_TRUE(a->SetConfiguration(1));
  const CombinationAllocator& s = a->set_allocator(1);
  ASSERT_EQ(s.combinations(), 2);
  double scale[3];
  ScaleOf(s.table_allocator(0).view(), scale);
  auto miss = [&](const double p[3], const double tau[3]) {
    double e = 0.0;
    for (int k = 0; k < 3; ++k) e += ((p[k] - tau[k]) / scale[k]) * ((p[k] - tau[k]) / scale[k]);
    return e;
  };
  Demands demands(kSeed + 300, scale);
  ThrusterCommand cmd[kMaxThrusters];
  long infeasible = 0, differing = 0;
  for (int q = 0; q < kSamples; ++q) {
    double tau[3], produced[3];
    demands.Next(tau);
    if (a->Allocate(tau, cmd, produced) != AllocStatus::kInfeasible) continue;
    ++infeasible;
    double least = std::numeric_limits<double>::infinity(), most = 0.0;
    for (int j = 0; j < s.combinations(); ++j) {
      Allocator own(s.table_allocator(j).view());
      double p[3];
      own.Allocate(tau, cmd, p);
      least = std::min(least, miss(p, tau));
      most = std::max(most, miss(p, tau));
    }
    differing += most > least * (1.0 + 1e-6) + 1e-24;
    // kScoreTie: within it a tie keeps the earlier table.
    ASSERT_LE(miss(produced, tau), least * (1.0 + kScoreTie) + 1e-24) << "tau (" << tau[0] << ", " << tau[1] << ", " << tau[2] << ")";
  }
  EXPECT_GT(infeasible, kSamples / 10);
  EXPECT_GT(differing, infeasible / 10) << "the combinations must differ for the choice to matter";
}

// The C API's allocators: the same property over the same sets (fewer demands).
TEST(ProducedForce, CApiReportsTheCommandsForce) {
  for (const FailureSet* set : {&Committed(MSS_OSV_360_FAILURES_H5), &Committed(MSS_OSV_REFIT_FAILURES_H5),
                                &NarrowSet(1.0, false), &NarrowSet(1.0, true)}) {
    const auto rt = set->Runtime();
    Tally tally;
    thrustlut_command cmd[THRUSTLUT_MAX_THRUSTERS];
    const char* why = nullptr;
    if (!set->pieced()) {
      std::vector<thrustlut_table> tables;
      for (int k = 0; k < rt->data.count; ++k) tables.push_back(test::ToCTable(rt->tables[static_cast<size_t>(k)]));
      const thrustlut_failure_set cset{rt->data.count, tables.data(), rt->data.thrusters,
                                       reinterpret_cast<const signed char*>(rt->active.data()),
                                       reinterpret_cast<const signed char*>(rt->authority.data()), rt->data.utilisation,
                                       rt->data.utilisation_length};
      thrustlut_configuration_allocator c;
      ASSERT_EQ(thrustlut_configuration_allocator_init(&c, &cset, -1.0, &why), 0) << why;
      ConfigurationAllocator views(rt->data);
      for (int k = 0; k < rt->data.count; ++k) {
        if (!views.authority(k)) continue;
        double scale[3];
        ScaleOf(views.table_allocator(k).view(), scale);
        ASSERT_EQ(thrustlut_set_configuration(&c, k), 0);
        Demands demands(kSeed + 100 + static_cast<std::uint64_t>(k), scale);
        for (int q = 0; q < kCSamples; ++q) {
          double tau[3], produced[3];
          demands.Next(tau);
          const thrustlut_status s = thrustlut_allocate_configured(&c, tau, cmd, produced);
          Compare(set->layout, tau, thrustlut_status_name(s), cmd, produced, scale, &tally, set->layout.name + " (C)");
          if (HasFatalFailure()) return;
        }
      }
    } else {
      const test::CCombinationFailureSet c_set(*rt);
      const thrustlut_combination_failure_set& cset = c_set.set;
      auto c = std::make_unique<thrustlut_combination_configuration_allocator>();
      ASSERT_EQ(thrustlut_combination_configuration_allocator_init(c.get(), &cset, -1.0, -1.0, &why), 0) << why;
      auto views = std::make_unique<CombinationConfigurationAllocator>(rt->set_data);
      for (int k = 0; k < rt->set_data.count; ++k) {
        if (!views->authority(k)) continue;
        double scale[3];
        ScaleOf(views->set_allocator(k).table_allocator(0).view(), scale);
        ASSERT_EQ(thrustlut_set_combination_configuration(c.get(), k), 0);
        Demands demands(kSeed + 100 + static_cast<std::uint64_t>(k), scale);
        for (int q = 0; q < kCSamples; ++q) {
          double tau[3], produced[3];
          demands.Next(tau);
          const thrustlut_status s = thrustlut_allocate_combination_configured(c.get(), tau, cmd, produced, nullptr);
          Compare(set->layout, tau, thrustlut_status_name(s), cmd, produced, scale, &tally, set->layout.name + " (C)");
          if (HasFatalFailure()) return;
        }
      }
    }
    EXPECT_GT(tally.rows, 0) << set->layout.name;
    std::cout << "[ produced ] " << set->layout.name << " through the C API: " << tally.Text() << "\n";
  }
}

// The command line: `allocate FILE --configuration NAME` rows, X_out, Y_out, N_out against the
// force of the row's own thrust and angle columns (an azimuth's angle is its swing from the mount,
// a tunnel's its mount angle; docs/formats.md). Every configuration of the narrow set, the first
// failure of each committed one (a process per configuration: kept to a few).
TEST(ProducedForce, CommandLineRowsReportTheCommandsForce) {
  const std::string narrow = QUAD_NARROW_H5;
  for (const std::string& path : {std::string(MSS_OSV_360_FAILURES_H5), std::string(MSS_OSV_REFIT_FAILURES_H5), narrow}) {
    const FailureSet& set = Committed(path);
    const auto rt = set.Runtime();
    const Layout& layout = set.layout;
    const int n = set.thrusters();
    Tally tally;
    for (size_t k = 0; k < set.configurations.size(); ++k) {
      const FailureConfiguration& c = set.configurations[k];
      if (!c.authority || (path != narrow && k != 1)) continue;
      const Table& first = set.pieced() ? c.set.tables.front() : c.table;
      const TableView v = TableView::Create(first.Data());
      ASSERT_TRUE(v.valid());
      double scale[3];
      ScaleOf(v, scale);
      Demands demands(kSeed + 200 + k, scale);
      std::ostringstream in;
      in.precision(17);
      in << "X,Y,N\n";
      for (int q = 0; q < kCliRows; ++q) {
        double tau[3];
        demands.Next(tau);
        in << tau[0] << "," << tau[1] << "," << tau[2] << "\n";
      }
      const test::CommandResult r =
          test::Run(test::Q(test::Exe()) + " allocate " + test::Q(path) + " --configuration " + test::Q(c.name), in.str());
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const std::vector<std::vector<std::string>> rows = test::CsvRows(r.out);
      ASSERT_EQ(rows.size(), static_cast<size_t>(kCliRows) + 1) << r.out.substr(0, 400);
      ASSERT_EQ(rows[0][4 + 5 * n], "X_out");
      for (size_t q = 1; q < rows.size(); ++q) {
        const std::vector<std::string>& row = rows[q];
        std::vector<ThrusterCommand> cmd(static_cast<size_t>(n));
        for (int i = 0; i < n; ++i) {
          const Thruster& t = layout.thrusters[static_cast<size_t>(i)];
          ThrusterCommand& m = cmd[static_cast<size_t>(i)];
          m.tx = std::stod(row[static_cast<size_t>(4 + 5 * i)]);
          m.ty = std::stod(row[static_cast<size_t>(5 + 5 * i)]);
          m.thrust = std::stod(row[static_cast<size_t>(6 + 5 * i)]);
          const double angle = std::stod(row[static_cast<size_t>(7 + 5 * i)]);
          m.theta = t.fixed_axis() ? 0.0 : angle;
          m.azimuth = t.fixed_axis() ? angle : std::remainder(t.mount_angle + angle, kTwoPi);
        }
        const double tau[3] = {std::stod(row[0]), std::stod(row[1]), std::stod(row[2])};
        const double produced[3] = {std::stod(row[static_cast<size_t>(4 + 5 * n)]),
                                    std::stod(row[static_cast<size_t>(5 + 5 * n)]),
                                    std::stod(row[static_cast<size_t>(6 + 5 * n)])};
        Compare(layout, tau, row[3].c_str(), cmd.data(), produced, scale, &tally,
                path + " --configuration " + c.name + " row " + std::to_string(q));
        if (HasFatalFailure()) return;
      }
    }
    std::cout << "[ produced ] " << layout.name << " through thrustlut allocate: " << tally.Text() << "\n";
  }
}

}  // namespace
}  // namespace thrustlut
