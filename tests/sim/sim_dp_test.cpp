// DP closed loop (issue 4): the paper's cases 1-4 as numbers, the allocators against each other,
// divergence of the literal omega, reproducible outputs, and bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <numeric>

#include "test_util.hpp"
#include "thrustlut/sim/builtin_table.hpp"
#include "thrustlut/sim/dp.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::sim {
namespace {

using test::Exe;
using test::Q;
using test::RunCommand;
using test::TempDir;

// Commanded angles come from the table's sector-clamped runtime: inside up to round-off.
constexpr double kCommandedExcessLimit = 1e-9;  // rad
// The azimuth servo (zeta = 1/sqrt 2) overshoots a step by ~4 %: at most ~0.09 rad on a full-sector
// step; 0.2 rad is the issue's bound.
constexpr double kActualExcessLimit = 0.2;  // rad

DpPlant BuiltinPlant() {
  DpPlant p;
  p.layout = BuiltinLayout();
  p.table = TableView::Create(BuiltinTable());
  return p;
}

DpMetrics RunCase(int case_id, const std::string& allocator = "", double omega = 0.0) {
  const DpPlant plant = BuiltinPlant();
  DpCase c = PaperCase(case_id);
  if (!allocator.empty()) c.allocator = allocator;
  if (omega > 0.0) c.options.azimuth_omega = omega;
  auto a = MakeAllocator(c.allocator, plant);
  return RunDp(plant, *a, c.options).metrics;
}

double Sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

class PaperCases : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (int c = 1; c <= 4; ++c) metrics_[c] = RunCase(c);
  }
  static DpMetrics metrics_[5];
};
DpMetrics PaperCases::metrics_[5];

TEST_F(PaperCases, DefaultsDoNotDiverge) {
  for (int c = 1; c <= 4; ++c) EXPECT_FALSE(metrics_[c].diverged) << "case " << c;
}

TEST_F(PaperCases, Case2HoldsTheSectorsCase1DoesNot) {
  EXPECT_LE(metrics_[2].max_angle_excess_commanded, kCommandedExcessLimit);
  EXPECT_LE(metrics_[2].max_angle_excess_actual, kActualExcessLimit);
  EXPECT_GT(metrics_[1].max_angle_excess_commanded, 1.0) << "the pseudoinverse should leave the sectors";
}

TEST_F(PaperCases, SensorSignalMakesTheTableSwingAndTheFilterEasesIt) {
  const double travel2 = Sum(metrics_[2].azimuth_travel);
  const double travel3 = Sum(metrics_[3].azimuth_travel);
  const double travel4 = Sum(metrics_[4].azimuth_travel);
  EXPECT_GE(travel3, 2.0 * travel2) << "case 3 should reproduce the frequent swinging";
  EXPECT_LE(travel4, 0.7 * travel3) << "case 4's filter and dead zone should ease it";
  bool worse = false;
  for (int a = 0; a < 3; ++a) worse = worse || metrics_[4].rms_error[a] > metrics_[2].rms_error[a];
  EXPECT_TRUE(worse) << "case 4 should pay for it in DP performance";
}

TEST_F(PaperCases, Cases1And2Track) {
  for (int c : {1, 2}) {
    EXPECT_LE(metrics_[c].rms_error[0], 0.08) << "case " << c;
    EXPECT_LE(metrics_[c].rms_error[1], 0.08) << "case " << c;
    EXPECT_LE(metrics_[c].rms_error[2], 0.05) << "case " << c;
  }
}

TEST_F(PaperCases, ProducedForceFollowsTheCommand) {
  // First-order shaft lag (0.1 s) and the servo: the produced force trails the command but its
  // mean error stays a small fraction of the forces involved (|tau| up to ~1).
  for (int c : {1, 2}) {
    for (int a = 0; a < 3; ++a) EXPECT_LT(metrics_[c].mean_abs_force_error[a], 0.05) << "case " << c << " axis " << a;
  }
}

TEST(DpAllocators, TableMatchesTheExactOnlineQpInClosedLoop) {
  const DpMetrics lut = RunCase(2, "lut");
  const DpMetrics qp = RunCase(2, "qp");
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(lut.rms_error[a], qp.rms_error[a], 0.02 * qp.rms_error[a]) << "axis " << a;
  }
  EXPECT_NEAR(Sum(lut.azimuth_travel), Sum(qp.azimuth_travel), 0.10 * Sum(qp.azimuth_travel));
  EXPECT_LE(qp.max_angle_excess_commanded, kCommandedExcessLimit);
}

TEST(DpDivergence, LiteralPaperOmegaDiverges) {
  const DpMetrics m = RunCase(2, "", 0.1);
  EXPECT_TRUE(m.diverged);
  EXPECT_GT(m.diverged_at, 0.0);
  EXPECT_LT(m.diverged_at, 60.0);
}

TEST(DpReference, PaperTrajectories) {
  double r[3];
  PaperReference(0.0, r);
  EXPECT_EQ(r[0], 0.0);
  PaperReference(7.5, r);
  EXPECT_DOUBLE_EQ(r[0], 0.5);
  PaperReference(20.0, r);
  EXPECT_DOUBLE_EQ(r[0], 1.0);
  EXPECT_DOUBLE_EQ(r[2], -M_PI / 6.0);
  PaperReference(27.5, r);
  EXPECT_DOUBLE_EQ(r[1], 0.5);
  PaperReference(42.5, r);
  EXPECT_DOUBLE_EQ(r[0], 0.5);
  EXPECT_DOUBLE_EQ(r[1], 0.5);
  EXPECT_DOUBLE_EQ(r[2], -M_PI / 12.0);
  PaperReference(50.0, r);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[1], 0.0);
  EXPECT_EQ(r[2], 0.0);
}

TEST(DpOptions, DefaultsAreValidAndBadFieldsNamed) {
  std::string why;
  EXPECT_TRUE(DpOptions{}.IsValid(&why)) << why;
  DpOptions o;
  o.duration = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("duration"), std::string::npos);
  o = DpOptions{};
  o.plant_dt = 0.003;  // does not divide 0.01
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("plant_dt"), std::string::npos);
}

TEST(DpCli, AllWritesCasesSummaryAndTableWithTheIssueKeys) {
  TempDir dir;
  const auto r = RunCommand(Exe() + " simulate dp --all --out " + Q(dir / "dp"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("DIVERGED"), std::string::npos) << "no default case diverges";
  const auto summary = nlohmann::json::parse(test::ReadFile(dir / "dp/summary.json"));
  ASSERT_EQ(summary["cases"].size(), 4u);
  for (int c = 1; c <= 4; ++c) {
    const std::string sub = dir / ("dp/case" + std::to_string(c));
    const auto m = nlohmann::json::parse(test::ReadFile(sub + "/metrics.json"));
    for (const char* key : {"case", "allocator", "noise", "diverged", "rms_error", "max_abs_error",
                            "azimuth_travel_rad", "swing_reversals", "max_angle_excess_rad", "max_shaft_speed",
                            "shaft_speed_integral", "mean_abs_force_error"}) {
      EXPECT_TRUE(m.contains(key)) << key;
    }
    EXPECT_EQ(m["case"], c);
    EXPECT_EQ(m["azimuth_travel_rad"].size(), 3u);
    EXPECT_EQ(summary["cases"][static_cast<size_t>(c - 1)], m);
    const std::string csv = test::ReadFile(sub + "/timeseries.csv");
    const std::string header = csv.substr(0, csv.find('\n'));
    EXPECT_EQ(header,
              "t,x_ref,y_ref,psi_ref,x,y,psi,u,v,r,X_cmd,Y_cmd,N_cmd,X_prod,Y_prod,N_prod,"
              "n1,theta1,theta_cmd1,thrust1,n2,theta2,theta_cmd2,thrust2,n3,theta3,theta_cmd3,thrust3");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6002) << "header + 6001 rows at 10 ms over 60 s";
  }
  for (const char* word : {"case", "pinv", "lut"}) EXPECT_NE(r.out.find(word), std::string::npos) << word;
}

TEST(DpCli, SameInputsGiveIdenticalBytes) {
  TempDir dir;
  for (const char* run : {"a", "b"}) {
    const auto r = RunCommand(Exe() + " simulate dp --case 3 --quiet --out " + Q(dir / run));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(test::ReadFile(dir / "a/timeseries.csv"), test::ReadFile(dir / "b/timeseries.csv"));
  EXPECT_EQ(test::ReadFile(dir / "a/metrics.json"), test::ReadFile(dir / "b/metrics.json"));
  EXPECT_FALSE(test::ReadFile(dir / "a/metrics.json").empty());
}

TEST(DpCli, OwnLayoutGetsATableGeneratedAndHoldsItsSectors) {
  TempDir dir;
  const std::string layout = std::string(THRUSTLUT_SOURCE_DIR) + "/tables/layouts/quad-azimuth.yaml";
  const auto r = RunCommand(Exe() + " simulate dp --case 2 --layout " + Q(layout) + " --out " + Q(dir / "q"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(test::ReadFile(dir / "q/metrics.json"));
  EXPECT_EQ(m["azimuth_travel_rad"].size(), 4u);
  EXPECT_LE(m["max_angle_excess_rad"]["commanded"].get<double>(), kCommandedExcessLimit);
  EXPECT_FALSE(m["diverged"].get<bool>());
}

struct BadInput {
  const char* name;
  std::string args;
  const char* message;
};

TEST(DpCli, BadInputIsAClearErrorWithExitCode2) {
  TempDir dir;
  test::WriteFile(dir / "corrupt.h5", "this is not an HDF5 file");
  const std::string quad = std::string(THRUSTLUT_SOURCE_DIR) + "/tables/layouts/quad-azimuth.yaml";
  const BadInput cases[] = {
      {"unknown case", "--case 6", "case"},
      {"zero max thrust", "--max-thrust 0", "--max-thrust"},
      {"max thrust with a table", std::string("--max-thrust 0.5 --table ") + KAJIWARA_H5, "--table"},
      {"unknown saturation policy", "--max-thrust 0.5 --saturation heading", "--saturation"},
      {"saturation without limits", "--saturation yaw-first", "--saturation"},
      {"case 5 on an unlimited table", std::string("--case 5 --table ") + KAJIWARA_H5, "case 5"},
      {"zero reference scale", "--reference-scale 0", "reference_scale"},
      {"unknown allocator", "--allocator simplex", "allocator"},
      {"missing table", "--table " + Q(dir / "missing.h5"), "missing.h5"},
      {"corrupt table", "--table " + Q(dir / "corrupt.h5"), "corrupt.h5"},
      {"layout differs from table", std::string("--table ") + KAJIWARA_H5 + " --layout " + Q(quad), "layout"},
      {"zero duration", "--duration 0", "duration"},
      {"negative duration", "--duration -5", "duration"},
      {"case and all", "--case 2 --all", "--all"},
  };
  for (const BadInput& b : cases) {
    const auto r = RunCommand(Exe() + " simulate dp --quiet " + b.args);
    EXPECT_EQ(r.exit_code, 2) << b.name << ": " << r.err;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << b.name << ": " << r.err;
  }
}

// ---- Case 5: thrust limits and saturation (issue 9 §6)

// Commanded thrust within max_thrust to round-off (issue 9 §4: 1e-12 relative).
constexpr double kThrustExcessRelative = 1e-12;
// Case 5 must actually saturate: the table and the QP at least this long (measured ~6.5-7.3 s,
// docs/results.md#dp-closed-loop-kajiwara-et-al).
// pinv, ignoring the sectors, has more capacity and clips for less (measured 0.66 s): only > 0.
constexpr double kMinSaturatedTime = 2.0;  // s
// yaw-first keeps heading: its RMS heading error while saturated at most this fraction of
// direction's (measured 0.21 vs 0.40 rad).
constexpr double kYawFirstHeadingGain = 0.8;
// A coarser table than the CLI's 17^3 keeps the fixture's two generations to seconds; every property
// below holds for any grid (limits by the inscribed polygon, saturation by the plant).
constexpr int kTestGridPoints = 9;

struct Case5Run {
  DpMetrics metrics;
  std::vector<DpSample> samples;
};

class SimCase5 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One generated limited table per policy (17^3 nodes, automatic box), the plant also limited.
    for (const SaturationPolicy policy : {SaturationPolicy::kDirection, SaturationPolicy::kYawFirst}) {
      const Layout layout = LimitedLayout(BuiltinLayout(), kCase5MaxThrust, kTestGridPoints, policy);
      auto g = GeneratePlant(layout, 1);
      const DpCase c = PaperCase(5);
      for (const char* name : {"lut", "qp", "pinv"}) {
        if (policy == SaturationPolicy::kYawFirst && std::string(name) == "pinv") continue;  // no policy
        auto a = MakeAllocator(name, g->plant);
        DpResult r = RunDp(g->plant, *a, c.options);
        runs_[Key(name, policy)] = Case5Run{r.metrics, std::move(r.samples)};
      }
    }
  }
  static std::string Key(const std::string& name, SaturationPolicy p) { return name + "/" + ToString(p); }
  static const Case5Run& Run(const std::string& name, SaturationPolicy p = SaturationPolicy::kDirection) {
    return runs_.at(Key(name, p));
  }
  static std::map<std::string, Case5Run> runs_;
};
std::map<std::string, Case5Run> SimCase5::runs_;

// (Few tests: ctest runs each in its own process, and each process generates the fixture's tables.)
TEST_F(SimCase5, RunsAndNoAllocatorCommandsMoreThanMaxThrust) {
  for (const auto& [key, run] : runs_) {
    EXPECT_FALSE(run.metrics.diverged) << key;
    EXPECT_EQ(run.metrics.case_id, 5) << key;
    EXPECT_EQ(run.samples.size(), 6001u) << key;
  }
  // lut and qp by construction (inscribed polygon), pinv by its clipping.
  for (const auto& [key, run] : runs_) {
    EXPECT_LE(run.metrics.max_thrust_excess, kThrustExcessRelative * kCase5MaxThrust) << key;
    EXPECT_TRUE(std::isfinite(run.metrics.max_thrust_excess)) << key;
  }
}

TEST_F(SimCase5, SaturatesForSecondsAndYawFirstKeepsTheHeading) {
  for (const auto& [key, run] : runs_) {
    EXPECT_GT(run.metrics.time_saturated, key.rfind("pinv", 0) == 0 ? 0.0 : kMinSaturatedTime) << key;
    EXPECT_GT(run.metrics.psi_error_max_while_saturated, 0.0) << key;
    EXPECT_LE(run.metrics.psi_error_rms_while_saturated, run.metrics.psi_error_max_while_saturated) << key;
  }
  // The table and the QP say so through the status; pinv only clips.
  EXPECT_GT(Run("lut").metrics.allocation_status_counts[static_cast<int>(AllocStatus::kSaturated)], 0);
  EXPECT_GT(Run("qp").metrics.allocation_status_counts[static_cast<int>(AllocStatus::kSaturated)], 0);
  EXPECT_EQ(Run("pinv").metrics.allocation_status_counts[static_cast<int>(AllocStatus::kSaturated)], 0);
  // yaw-first keeps the heading better than direction.
  for (const char* name : {"lut", "qp"}) {
    const DpMetrics& d = Run(name, SaturationPolicy::kDirection).metrics;
    const DpMetrics& y = Run(name, SaturationPolicy::kYawFirst).metrics;
    EXPECT_LT(y.psi_error_rms_while_saturated, kYawFirstHeadingGain * d.psi_error_rms_while_saturated) << name;
    EXPECT_LT(y.rms_error[2], kYawFirstHeadingGain * d.rms_error[2]) << name;
  }
}

TEST_F(SimCase5, PlantThrustNeverExceedsTheLimit) {
  // The thrust the plant produced (timeseries column), whatever the allocator; the commands of
  // this fixture are within the limits already, SimPlant below overdrives.
  const double tol = kThrustExcessRelative * kCase5MaxThrust;
  for (const auto& [key, run] : runs_) {
    double largest = 0.0;
    for (const DpSample& s : run.samples) {
      for (int i = 0; i < 3; ++i) largest = std::max(largest, std::fabs(s.thrust[i]));
    }
    EXPECT_LE(largest, kCase5MaxThrust + tol) << key;
    EXPECT_GT(largest, 0.9 * kCase5MaxThrust) << key << ": case 5 should drive some thruster near its limit";
  }
}

TEST(SimPlant, ThrustIsCappedAtMaxThrust) {
  Thruster t;
  t.thrust_coefficient = 10.0;
  t.max_thrust = 0.5;
  EXPECT_DOUBLE_EQ(PlantThrust(t, 0.1), 0.1);
  EXPECT_DOUBLE_EQ(PlantThrust(t, -0.1), -0.1);
  EXPECT_EQ(PlantThrust(t, 1.0), 0.5);
  EXPECT_EQ(PlantThrust(t, -1.0), -0.5);
  Thruster unlimited = t;
  unlimited.max_thrust = INFINITY;
  EXPECT_DOUBLE_EQ(PlantThrust(unlimited, 1.0), 10.0);
}

// Commands every thruster at 10x the shaft speed its limit needs: the plant must clip.
class Overdrive final : public DpAllocator {
 public:
  const char* name() const override { return "overdrive"; }
  void Allocate(const double*, const double*, DpCommand* out) override {
    for (int i = 0; i < 3; ++i) {
      out->thruster[i] = ThrusterCommand{};
      out->thruster[i].thrust = 100.0 * kCase5MaxThrust;
      out->thruster[i].speed = std::sqrt(100.0 * kCase5MaxThrust / 10.0);
      out->theta_cmd[i] = 0.0;
    }
  }
};

TEST(SimPlant, ClosedLoopClipsAnOverdrivingAllocator) {
  DpPlant plant = BuiltinPlant();
  for (Thruster& t : plant.layout.thrusters) t.max_thrust = kCase5MaxThrust;
  DpOptions o = PaperCase(5).options;
  o.duration = 2.0;
  Overdrive a;
  const DpResult r = RunDp(plant, a, o);
  EXPECT_GT(r.metrics.max_thrust_excess, 10.0) << "the commands exceed the limit";
  const DpSample& last = r.samples.back();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(last.thrust[i], kCase5MaxThrust, kThrustExcessRelative) << "thruster " << i;
  // All three at max_thrust along their mounts: the produced force is that of the limited units.
  double expect[3] = {0.0, 0.0, 0.0};
  for (const Thruster& t : plant.layout.thrusters) {
    const double fx = kCase5MaxThrust * std::cos(t.mount_angle);
    const double fy = kCase5MaxThrust * std::sin(t.mount_angle);
    expect[0] += fx;
    expect[1] += fy;
    expect[2] += -t.y * fx + t.x * fy;
  }
  for (int a3 = 0; a3 < 3; ++a3) EXPECT_NEAR(last.tau_prod[a3], expect[a3], 1e-9) << "axis " << a3;
}

TEST(DpCli, Case5WritesTheSaturationMetrics) {
  TempDir dir;
  const auto r = RunCommand(Exe() + " simulate dp --case 5 --allocator qp --grid-points 9 --jobs 1 --out " + Q(dir / "c5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(test::ReadFile(dir / "c5/metrics.json"));
  for (const char* key : {"time_saturated_s", "psi_error_rms_while_saturated", "psi_error_max_while_saturated",
                          "max_thrust_excess", "rms_error", "allocation_status"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  EXPECT_EQ(m["case"], 5);
  EXPECT_GT(m["time_saturated_s"].get<double>(), kMinSaturatedTime);
  EXPECT_LE(m["max_thrust_excess"].get<double>(), kThrustExcessRelative * kCase5MaxThrust);
  EXPECT_NE(r.out.find("max_thrust 0.5"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace thrustlut::sim
