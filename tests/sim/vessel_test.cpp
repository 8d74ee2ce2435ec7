// Your own vessel in the loop (issue 21; docs/vessels.md): vessel, environment and scenario files
// and their errors, the wind model's symmetries, MSS's OSV scenario with the three allocators, the
// supply vessel's box, slew limits, anti-windup, units, and the command line.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "test_util.hpp"
#include "thrustlut/sim/environment.hpp"
#include "thrustlut/sim/vessel_dp.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_io.hpp"
#include "thrustlut/table_set_builder.hpp"

namespace thrustlut::sim {
namespace {

using test::Exe;
using test::Q;
using test::RunCommand;
using test::TempDir;

constexpr double kPi = 3.14159265358979323846;
const std::string kSource = THRUSTLUT_SOURCE_DIR;
const std::string kOsv = kSource + "/sim/vessels/mss-osv.yaml";
const std::string kSupply = kSource + "/sim/vessels/mss-supply.yaml";
const std::string kSimOsv = kSource + "/sim/scenarios/simosv.yaml";
const std::string kBox = kSource + "/sim/scenarios/supply-box.yaml";
const std::string kSwing = kSource + "/sim/scenarios/osv-weather-swing.yaml";

// Round-off allowed where two computations of one number must agree (relative).
constexpr double kSameTolerance = 1e-12;
// A unit's commanded or actual angle may leave its sector by round-off only.
constexpr double kSectorTolerance = 1e-9;  // rad
// Scaled units: trajectories agree to this relative to the vessel's own excursion (the tables of
// the scaled layouts are generated anew; their nodes agree to the certificates' ~1e-9).
constexpr double kScaledTolerance = 1e-6;

// One plant per layout file, shared by the tests of one process: the OSV's 360-degree layout from
// the table the build generated (tables/CMakeLists.txt, hash-checked), any other generated in memory.
struct Plant {
  std::unique_ptr<GeneratedPlant> generated;
  Table loaded;
  DpPlant plant;
};
const DpPlant& PlantFor(const Vessel& v) {
  static std::map<std::string, Plant> cache;
  Plant& p = cache[v.layout_path];
  if (p.plant.table.valid()) return p.plant;
  if (LayoutSha256(v.layout) == LayoutSha256(LoadLayout(kSource + "/tables/layouts/mss-osv-360.yaml"))) {
    p.loaded = LoadTable(MSS_OSV_360_H5);
    EXPECT_EQ(p.loaded.layout_sha256, LayoutSha256(v.layout));
    p.plant.layout = p.loaded.layout;
    p.plant.table = TableView::Create(p.loaded.Data());
  } else {
    p.generated = GeneratePlant(v.layout, 2);
    p.plant = p.generated->plant;
  }
  return p.plant;
}

VesselDpResult Simulate(const Vessel& v, const Scenario& s, const std::string& allocator) {
  const DpPlant& plant = PlantFor(v);
  const std::unique_ptr<DpAllocator> a = MakeVesselAllocator(allocator, plant, v, s.control_dt);
  return RunVesselDp(v, s, plant, *a);
}

// The message of the InputError a parse throws ("" if none).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string OsvVesselText() { return test::ReadFile(kOsv); }

// --------------------------------------------------------------------------- files

TEST(VesselFiles, CommittedVesselsMatchTheirPublishedFormulas) {
  const Vessel osv = LoadVessel(kOsv);
  // osv.m: m = rho Cb L B T; M11 = m + MA11 (1.0e6 kg), in tonnes; D = diag(M11/T1, M22/T2, M66/T6).
  const double m = 1025.0 * 0.65 * 83.0 * 18.0 * 5.0 / 1000.0;
  EXPECT_NEAR(osv.mass[0][0], m + 1000.0, kSameTolerance * m);
  EXPECT_NEAR(osv.damping[0][0], osv.mass[0][0] / 100.0, kSameTolerance * m);
  EXPECT_NEAR(osv.damping[1][1], osv.mass[1][1] / 100.0, kSameTolerance * m);
  EXPECT_NEAR(osv.damping[2][2], osv.mass[2][2] / 1.0, kSameTolerance * osv.mass[2][2]);
  EXPECT_EQ(osv.layout.thrusters.size(), 4u);
  EXPECT_EQ(osv.wind.kind, WindModel::Kind::kBlendermann);
  EXPECT_DOUBLE_EQ(osv.wind.cdt, 0.90);  // Blendermann's offshore supply vessel row
  // supply.m: M = mass T^-2 (T M'' T^-1) with T = diag(1, 1, 1/L): M_ij = mass l_i l_j M''_ij.
  const Vessel sup = LoadVessel(kSupply);
  const double L = 76.2;
  EXPECT_NEAR(sup.mass[0][0], 6000.0 * 1.1274, kSameTolerance * 1e4);
  EXPECT_NEAR(sup.mass[1][2], 6000.0 * L * -0.0744, kSameTolerance * 1e5);
  EXPECT_NEAR(sup.mass[2][2], 6000.0 * L * L * 0.1278, kSameTolerance * 1e7);
  const double g = std::sqrt(9.81 / L);
  EXPECT_NEAR(sup.damping[2][1], 6000.0 * g * L * -0.0041, 1e-9 * 1e3);
  EXPECT_EQ(sup.layout.thrusters.size(), 6u);
}

struct BadFile {
  std::string replace, with;  // in the OSV vessel file's text
  std::string expect;         // part of the message
};

TEST(VesselFiles, BadVesselFilesAreRefusedWithFieldValueAndRule) {
  const std::string base = OsvVesselText();
  const std::vector<BadFile> cases = {
      {"  - [5976.8875, 0, 0]", "  - [5976.8875, 1, 0]", "mass_matrix[0][1] = 1: must equal mass_matrix[1][0]"},
      {"  - [5976.8875, 0, 0]", "  - [-5976.8875, 0, 0]", "mass_matrix: must be positive definite"},
      {"  - [59.768875, 0, 0]", "  - [-59.768875, 0, 0]", "damping_matrix: its symmetric part must be positive semi-definite"},
      {"name: mss-osv", "name: mss-osv\nmass: 3", "mass: unknown key"},
      {"layout: ../../tables/layouts/mss-osv-360.yaml", "layout: nowhere.yaml", "layout = 'nowhere.yaml': no such file"},
      {"vessel_type: offshore supply vessel", "vessel_type: barge", "wind_model.vessel_type = 'barge': must be one of"},
      {"force_unit: kN", "force_unit: lbf", "force_unit = 'lbf': must be N, kN or MN"},
      {"quadratic_damping: [2.302, 141.737, 2519949.35]", "quadratic_damping: [2.302, -1, 2519949.35]",
       "quadratic_damping[1] = -1: must be >= 0"},
      {"thruster_dynamics: {slew_rate_deg_s: 17.19", "thruster_dynamics: {slew_rate_deg_s: 0",
       "thruster_dynamics.slew_rate_deg_s = 0: must be > 0"},
  };
  TempDir dir;
  for (const BadFile& c : cases) {
    std::string text = base;
    const size_t at = text.find(c.replace);
    ASSERT_NE(at, std::string::npos) << c.replace;
    text.replace(at, c.replace.size(), c.with);
    const std::string msg = ErrorOf([&] { ParseVessel(text, "bad.yaml", kSource + "/sim/vessels"); });
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << msg;
    EXPECT_EQ(msg.rfind("bad.yaml:", 0), 0u) << msg;  // file and line first
  }
  // A thruster named in thruster_dynamics that the layout does not have.
  std::string text = base + "\n";
  text.replace(text.find("thruster_dynamics: {slew_rate_deg_s: 17.19, "),
               std::string("thruster_dynamics: {slew_rate_deg_s: 17.19, ").size(),
               "thruster_dynamics: {thrusters: {bow-9: {slew_rate_deg_s: 5}}, slew_rate_deg_s: 17.19, ");
  EXPECT_NE(ErrorOf([&] { ParseVessel(text, "bad.yaml", kSource + "/sim/vessels"); }).find("thrusters.bow-9: no thruster of this name"),
            std::string::npos);
  // A wind table whose directions do not increase.
  std::string table = base;
  table.replace(table.find("wind_model: {model: blendermann, vessel_type: offshore supply vessel}"),
                std::string("wind_model: {model: blendermann, vessel_type: offshore supply vessel}").size(),
                "wind_model: {model: table, coefficients: [[0, -0.6, 0, 0], [90, 0, -0.9, 0], [45, 0.5, 0, 0]]}");
  EXPECT_NE(ErrorOf([&] { ParseVessel(table, "bad.yaml", kSource + "/sim/vessels"); })
                .find("wind_model.coefficients[2][0] = 45: must be larger than the row before"),
            std::string::npos);
}

TEST(VesselFiles, BadScenarioFilesAreRefused) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"name: s\nduration_s: 100\nevents:\n  - {t: 50, setpoint: {x: 1}}\n  - {t: 20, setpoint: {x: 2}}\n",
       "s.yaml:5: events[1].t = 20: must not be before the event above it"},
      {"name: s\nduration_s: 100\nevents:\n  - {t: 150, setpoint: {x: 1}}\n", "events[0].t = 150: is after the end of the run"},
      {"name: s\nduration_s: 100\ncontrol_dt_s: 0.05\nplant_dt_s: 0.03\n", "must divide control_dt_s"},
      {"name: s\nduration_s: 100\nstart: 3\n", "start: unknown key"},
      {"name: s\nduration_s: 100\nenvironment: {current: {speed: 0.5, towards_deg: 10, from_deg: 190}}\n",
       "environment.current: give exactly one of towards_deg"},
      {"name: s\nduration_s: 100\nenvironment: {wind: {speed: -3, from_deg: 10}}\n", "environment.wind.speed = -3: must be >= 0"},
      {"name: s\nduration_s: 100\nevents:\n  - {t: 10}\n", "events[0]: changes nothing"},
      {"name: s\nduration_s: 100\ncontroller: {zeta: [1, 0, 1]}\n", "controller.zeta[1] = 0: must be > 0"},
      {"name: s\nduration_s: 100\ncontroller: {zeta: [1, 1, 1], gains: {kp: [1, 1, 1], kd: [1, 1, 1], ki: [0, 0, 0]}}\n",
       "controller.gains: replaces the design"},
      {"name: s\nduration_s: 100\nenvironment: {wave_drift: {mean: 10, from_deg: 0, time_constant_s: 0}}\n",
       "environment.wave_drift.time_constant_s = 0: must be > 0 s"},
  };
  for (const auto& c : cases) {
    const std::string& text = c.first;
    const std::string& expect = c.second;
    const std::string msg = ErrorOf([&] { ParseScenario(text, "s.yaml", "."); });
    EXPECT_NE(msg.find(expect), std::string::npos) << "expected '" << expect << "' in: " << msg;
  }
}

TEST(VesselFiles, DirectionConventionsAreExplicit) {
  const Scenario a = ParseScenario("name: s\nduration_s: 10\nenvironment: {current: {speed: 1, towards_deg: -140}}\n", "s", ".");
  const Scenario b = ParseScenario("name: s\nduration_s: 10\nenvironment: {current: {speed: 1, from_deg: 40}}\n", "s", ".");
  EXPECT_NEAR(std::remainder(a.environment.current.towards - b.environment.current.towards, 2 * kPi), 0.0, 1e-15);
  // A current flowing towards the east pushes a vessel heading north to starboard (+v in the body frame).
  double uc[2];
  Current east{1.0, kPi / 2};
  CurrentInBody(east, 0.0, uc);
  EXPECT_NEAR(uc[0], 0.0, 1e-15);
  EXPECT_NEAR(uc[1], 1.0, 1e-15);
}

// --------------------------------------------------------------------------- wind model

TEST(VesselWind, BlendermannLoadsHaveTheHullsSymmetriesAndScale) {
  const Vessel v = LoadVessel(kOsv);
  for (double deg = 5.0; deg < 180.0; deg += 10.0) {
    const double g = deg * kPi / 180.0;
    double p[3], s[3];
    WindCoefficients(v, g, p);   // from starboard
    WindCoefficients(v, -g, s);  // from port
    EXPECT_NEAR(p[0], s[0], 1e-15) << deg;   // surge even
    EXPECT_NEAR(p[1], -s[1], 1e-15) << deg;  // sway odd
    EXPECT_NEAR(p[2], -s[2], 1e-15) << deg;  // yaw odd
    EXPECT_LT(p[1], 0.0) << deg;             // a wind from starboard pushes to port
  }
  double head[3], stern[3];
  WindCoefficients(v, 0.0, head);
  WindCoefficients(v, kPi, stern);
  EXPECT_LT(head[0], 0.0);  // a head wind pushes astern
  EXPECT_GT(stern[0], 0.0);
  // Loads scale with V^2 and with the force unit; a vessel heading into the wind feels only surge.
  Wind w{10.0, 0.0};
  double f10[3], f20[3];
  WindLoad(v, w, 0.0, 0.0, 0.0, f10);
  w.speed = 20.0;
  WindLoad(v, w, 0.0, 0.0, 0.0, f20);
  EXPECT_NEAR(f20[0], 4.0 * f10[0], 1e-12 * std::fabs(f20[0]));
  EXPECT_NEAR(f10[0], 0.5 * kAirDensity * 100.0 * head[0] * v.frontal_wind_area / 1000.0, 1e-12 * std::fabs(f10[0]));
  EXPECT_NEAR(f10[1], 0.0, 1e-12);
  Vessel newtons = v;
  newtons.force_unit_newtons = 1.0;
  double fn[3];
  w.speed = 10.0;
  WindLoad(newtons, w, 0.0, 0.0, 0.0, fn);
  EXPECT_NEAR(fn[0], 1000.0 * f10[0], 1e-9 * std::fabs(fn[0]));
}

TEST(VesselWind, CurrentCoefficientsGiveTheTabulatedLoadAtTheCurrentsAngle) {
  // A head current (coming from the bow) on coefficients C_X(0) = -0.05, C_Y(90) = -0.6: the loads
  // q_w C_X B T ahead and q_w C_Y L T abeam, in the vessel's force unit (kN).
  std::string text = OsvVesselText();
  const std::string wind = "wind_model: {model: blendermann, vessel_type: offshore supply vessel}";
  text.replace(text.find(wind), wind.size(),
               wind + "\ncurrent_model: {coefficients: [[0, -0.05, 0, 0], [90, 0, -0.6, -0.01], [180, 0.04, 0, 0], [270, 0, 0.6, 0.01]]}");
  const Vessel v = ParseVessel(text, "c.yaml", kSource + "/sim/vessels");
  const double q = 0.5 * kWaterDensity * 0.25 / 1000.0;  // 0.5 m/s
  double f[3];
  CurrentLoad(v, Current{0.5, kPi}, 0.0, f);  // flowing south onto a vessel heading north
  EXPECT_NEAR(f[0], q * -0.05 * 18.0 * 5.0, 1e-12);
  EXPECT_NEAR(f[1], 0.0, 1e-12);
  CurrentLoad(v, Current{0.5, -kPi / 2}, 0.0, f);  // flowing west: it comes from starboard (90 deg)
  EXPECT_NEAR(f[1], q * -0.6 * 83.0 * 5.0, 1e-12);
  EXPECT_NEAR(f[2], q * -0.01 * 83.0 * 83.0 * 5.0, 1e-9);
  CurrentLoad(v, Current{0.5, -kPi / 4}, 0.0, f);  // from 135 deg: halfway between the rows
  EXPECT_NEAR(f[0], q * 0.02 * 18.0 * 5.0, 1e-12);
  // Coefficients need the underwater areas.
  std::string bare = text;
  const std::string dims = "dimensions: {length: 83, beam: 18, draught: 5, frontal_wind_area: 234, lateral_wind_area: 539.5}";
  ASSERT_NE(bare.find(dims), std::string::npos);
  bare.replace(bare.find(dims), dims.size(), "dimensions: {length: 83, frontal_wind_area: 234, lateral_wind_area: 539.5}");
  EXPECT_NE(ErrorOf([&] { ParseVessel(bare, "c.yaml", kSource + "/sim/vessels"); }).find("current_model: needs dimensions.length, beam and draught"),
            std::string::npos);
}

TEST(VesselWind, NorsokGustsHaveTheSpectrumsVarianceAndFollowTheSeed) {
  // The series' variance is the spectrum's integral over its band (trapezoid in log f, fine grid).
  const double u0 = 12.0;
  const GustSeries g(u0, 7);
  double integral = 0.0;
  const int steps = 20000;
  const double a = std::log(GustSeries::kLowest), b = std::log(GustSeries::kHighest);
  for (int k = 0; k < steps; ++k) {
    const double f0 = std::exp(a + (b - a) * k / steps), f1 = std::exp(a + (b - a) * (k + 1) / steps);
    integral += 0.5 * (FroyaSpectrum(f0, u0) + FroyaSpectrum(f1, u0)) * (f1 - f0);
  }
  EXPECT_NEAR(g.variance(), integral, 0.02 * integral);
  // The sampled series over ten hours has that variance (within 20 %: a few dozen slow periods).
  double sum = 0.0, sum2 = 0.0;
  const int n = 36000;
  for (int k = 0; k < n; ++k) {
    const double v = g(k * 1.0);
    sum += v;
    sum2 += v * v;
  }
  const double var = sum2 / n - (sum / n) * (sum / n);
  EXPECT_NEAR(var, g.variance(), 0.2 * g.variance());
  // NORSOK's turbulence at 12 m/s: a standard deviation of roughly a tenth of the mean.
  EXPECT_GT(std::sqrt(g.variance()), 0.05 * u0);
  EXPECT_LT(std::sqrt(g.variance()), 0.2 * u0);
  EXPECT_EQ(GustSeries(u0, 7)(123.4), g(123.4));
  EXPECT_NE(GustSeries(u0, 8)(123.4), g(123.4));
}

// --------------------------------------------------------------------------- the loop

// Every commanded and actual angle inside its sector, every commanded thrust within its limits.
void ExpectWithinLimits(const VesselMetrics& m, const std::string& what) {
  EXPECT_LE(m.dp.max_angle_excess_commanded, kSectorTolerance) << what;
  EXPECT_LE(m.max_sector_excess_actual, kSectorTolerance) << what;
  EXPECT_LE(m.dp.max_thrust_excess, 1e-9 * 1000.0) << what;  // kN; relative to the ratings (~1e3)
  EXPECT_FALSE(m.dp.diverged) << what;
}

TEST(VesselLoop, SimOsvTableHoldsWithinTenPercentOfTheOnlineQp) {
  const Vessel v = LoadVessel(kOsv);
  const Scenario s = LoadScenario(kSimOsv);
  const VesselDpResult lut = Simulate(v, s, "lut");
  const VesselDpResult qp = Simulate(v, s, "qp");
  const VesselDpResult pinv = Simulate(v, s, "pinv");
  ExpectWithinLimits(lut.metrics, "lut");
  ExpectWithinLimits(qp.metrics, "qp");
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(lut.metrics.dp.rms_error[a], 1.1 * qp.metrics.dp.rms_error[a]) << "axis " << a;
  }
  // The heading change happens: at the end the vessel heads 40 deg within 1 deg, near the origin.
  const DpSample& end = lut.samples.back();
  EXPECT_NEAR(end.eta[2], 40.0 * kPi / 180.0, 1.0 * kPi / 180.0);
  EXPECT_LT(std::hypot(end.eta[0], end.eta[1]), 1.0);
  // qp's reach: each step's command within slew x dt of the present angle (azimuths only).
  const double reach = v.dynamics[2].slew_rate * s.control_dt;
  double worst = 0.0;
  for (const DpSample& row : qp.samples) {
    for (int i = 2; i < 4; ++i) worst = std::max(worst, std::fabs(row.theta_cmd[i] - row.theta[i]) - reach);
  }
  EXPECT_LE(worst, kSectorTolerance);
  // pinv holds its fixed angles: after the first turn no more travel than the turn to them.
  double cond = 0.0;
  const std::vector<double> angles = FixedPinvAngles(v.layout, &cond);
  double turn = 0.0;
  for (int i = 0; i < 4; ++i) turn += std::fabs(angles[static_cast<size_t>(i)]);
  EXPECT_NEAR(pinv.metrics.dp.azimuth_travel_total, turn, 1e-6);
}

TEST(VesselLoop, RefitOsvCombinationSetNeverPushesInsideItsZones) {
  // The OSV refitted with forbidden zones (tables/layouts/mss-osv-refit.yaml, a combination set):
  // SIMosv with the set's allocator, with and without hysteresis. No commanded or actual angle in a
  // zone (the 360-degree units turn the way round that avoids them), and the hold as good as the
  // zone-free layout's within 10 %.
  const Vessel base = LoadVessel(kOsv);
  const Vessel refit = WithLayout(base, kSource + "/tables/layouts/mss-osv-refit.yaml");
  const Scenario s = LoadScenario(kSimOsv);
  BuildOptions b;
  b.jobs = 2;
  const TableSet set = BuildTableSet(refit.layout, b, nullptr);
  const std::unique_ptr<TableSetRuntime> rt = set.Runtime();
  DpPlant plant;
  plant.layout = set.layout;
  long switches[2] = {};
  for (int k = 0; k < 2; ++k) {
    const std::unique_ptr<DpAllocator> a = MakeSetAllocator(rt->data, k == 0 ? 0.05 : 0.0);
    const VesselDpResult r = RunVesselDp(refit, s, plant, *a);
    ExpectWithinLimits(r.metrics, k == 0 ? "hysteresis" : "stateless");
    EXPECT_EQ(r.metrics.zone_thrust_time, 0.0);
    switches[k] = r.metrics.combination_switches;
    const VesselDpResult free = Simulate(base, s, "lut");
    for (int ax = 0; ax < 3; ++ax) EXPECT_LE(r.metrics.dp.rms_error[ax], 1.1 * free.metrics.dp.rms_error[ax]) << ax;
  }
  EXPECT_GT(switches[1], 0);  // the heading change moves the demand across the combinations
  EXPECT_LE(switches[0], switches[1]);
  // A layout of other thruster names does not fit the vessel's dynamics.
  EXPECT_NE(ErrorOf([&] { WithLayout(base, kSource + "/tables/layouts/mss-supply.yaml"); }).find("are not vessel 'mss-osv's"),
            std::string::npos);
}

TEST(VesselLoop, FixedPinvAnglesAreALocalMinimumOfTheConditionNumber) {
  const Vessel v = LoadVessel(kOsv);
  double best = 0.0;
  const std::vector<double> a = FixedPinvAngles(v.layout, &best);
  double at_mount = 0.0;
  Layout straight = v.layout;
  for (Thruster& t : straight.thrusters) {
    if (!t.fixed_axis()) t.type = ThrusterType::kAzimuth, t.max_swing = 1e-3;
  }
  FixedPinvAngles(straight, &at_mount);  // all but fixed at the mounts
  EXPECT_LT(best, at_mount);
  // No single unit's 1-degree step lowers the condition number (a local minimum on the grid).
  auto condition = [&](const std::vector<double>& angles) {
    Eigen::MatrixXd b(3, static_cast<Eigen::Index>(angles.size()));
    for (size_t i = 0; i < angles.size(); ++i) {
      const Thruster& t = v.layout.thrusters[i];
      const double d = t.mount_angle + angles[i];
      b.col(static_cast<Eigen::Index>(i)) << std::cos(d), std::sin(d), t.x * std::sin(d) - t.y * std::cos(d);
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(b);
    return svd.singularValues()(0) / svd.singularValues()(2);
  };
  EXPECT_NEAR(condition(a), best, 1e-12 * best);
  for (size_t i = 0; i < a.size(); ++i) {
    if (v.layout.thrusters[i].fixed_axis()) continue;
    for (double step : {-kPi / 180.0, kPi / 180.0}) {
      std::vector<double> moved = a;
      moved[i] += step;
      EXPECT_GE(condition(moved), best * (1.0 - 1e-12)) << "unit " << i << " step " << step;
    }
  }
  // The two stern units of a port-starboard symmetric pair take mirrored angles (up to the grid).
  EXPECT_NEAR(a[2], -a[3], 1.0 * kPi / 180.0 + 1e-12);
}

TEST(VesselLoop, SupplyBoxManoeuvreCompletesAndFixedAxesAgreeAcrossAllocators) {
  const Vessel v = LoadVessel(kSupply);
  const Scenario s = LoadScenario(kBox);
  const VesselDpResult lut = Simulate(v, s, "lut");
  ExpectWithinLimits(lut.metrics, "lut");
  // At the end of each leg (just before the next move) the vessel is within 1.5 m and 1.5 deg.
  std::vector<double> leg_ends;
  for (const ScenarioEvent& e : s.events) leg_ends.push_back(e.t - s.control_dt);
  leg_ends.push_back(s.duration);
  for (double t : leg_ends) {
    const DpSample& row = lut.samples[static_cast<size_t>(std::lround(t / s.control_dt))];
    double goal[3] = {s.setpoint[0], s.setpoint[1], s.setpoint[2]};
    for (const ScenarioEvent& e : s.events) {
      for (int a = 0; a < 3; ++a) {
        if (e.t <= t && e.has_setpoint[a]) goal[a] = e.setpoint[a];
      }
    }
    EXPECT_LT(std::hypot(row.eta[0] - goal[0], row.eta[1] - goal[1]), 1.5) << "t = " << t;
    EXPECT_LT(std::fabs(row.eta[2] - goal[2]), 1.5 * kPi / 180.0) << "t = " << t;
  }
  // Six fixed axes and no saturation: the table, the pseudoinverse and the QP solve one linear
  // problem, so the runs agree to round-off.
  const VesselDpResult pinv = Simulate(v, s, "pinv");
  EXPECT_EQ(lut.metrics.dp.time_saturated, 0.0);
  for (size_t k = 0; k < lut.samples.size(); k += 500) {
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(lut.samples[k].eta[a], pinv.samples[k].eta[a], 1e-6) << k;
  }
}

TEST(VesselLoop, NothingDivergesWithSlewLimitsFrom10To30DegPerSecond) {
  Vessel v = LoadVessel(kOsv);
  Scenario s = LoadScenario(kSimOsv);
  s.duration = 120.0;
  for (double slew : {10.0, 20.0, 30.0}) {
    for (ThrusterDynamics& d : v.dynamics) d.slew_rate = slew * kPi / 180.0;
    const VesselDpResult r = Simulate(v, s, "lut");
    ExpectWithinLimits(r.metrics, "slew " + std::to_string(slew));
    EXPECT_LT(r.metrics.position_error_max, 5.0) << slew;
  }
}

TEST(VesselLoop, AntiWindupCutsTheOvershootAfterSaturation) {
  const Vessel v = LoadVessel(kOsv);
  Scenario s = LoadScenario(kSwing);
  const double back = s.events.back().t;  // the weather is back within reach
  auto after = [&](bool anti_windup, double* recovery) {
    s.controller.anti_windup = anti_windup;
    const VesselDpResult r = Simulate(v, s, "lut");
    EXPECT_GT(r.metrics.dp.time_saturated, 30.0);  // the abeam phase saturates
    double worst = 0.0;
    *recovery = -1.0;
    for (const DpSample& row : r.samples) {
      if (row.t < back) continue;
      const double e = std::hypot(row.eta[0] - row.ref[0], row.eta[1] - row.ref[1]);
      worst = std::max(worst, e);
      if (e > 2.0) *recovery = row.t - back;  // the last time it was more than 2 m off
    }
    return worst;
  };
  double rec_on = 0.0, rec_off = 0.0;
  const double on = after(true, &rec_on);
  const double off = after(false, &rec_off);
  EXPECT_LT(on, 0.8 * off);
  EXPECT_LT(rec_on, rec_off);
}

TEST(VesselLoop, ScaledUnitsGiveTheSameTrajectory) {
  // The OSV without wind (the wind model needs N, kN or MN), its layout and model scaled by 1e-3
  // and 1e5: the same motion. Force scale s: thrust coefficients, limits, M, D and D_q times s.
  const Vessel base = LoadVessel(kOsv);
  Scenario sc = LoadScenario(kSimOsv);
  sc.duration = 40.0;
  auto scaled = [&](double f) {
    Vessel v = base;
    v.wind.kind = WindModel::Kind::kNone;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        v.mass[a][b] *= f;
        v.damping[a][b] *= f;
      }
      v.quadratic_damping[a] *= f;
    }
    for (Thruster& t : v.layout.thrusters) {
      t.thrust_coefficient *= f;
      t.max_thrust *= f;
      if (t.fixed_axis()) t.max_reverse_thrust *= f;
    }
    if (f != 1.0) v.layout_path += "#scaled" + std::to_string(f);
    return v;
  };
  const VesselDpResult one = Simulate(scaled(1.0), sc, "lut");
  double excursion = 0.0;
  for (const DpSample& row : one.samples) excursion = std::max(excursion, std::hypot(row.eta[0], row.eta[1]));
  for (double f : {1e-3, 1e5}) {
    const VesselDpResult r = Simulate(scaled(f), sc, "lut");
    ASSERT_EQ(r.samples.size(), one.samples.size());
    double worst = 0.0;
    for (size_t k = 0; k < r.samples.size(); ++k) {
      worst = std::max(worst, std::hypot(r.samples[k].eta[0] - one.samples[k].eta[0], r.samples[k].eta[1] - one.samples[k].eta[1]));
      worst = std::max(worst, excursion * std::fabs(r.samples[k].eta[2] - one.samples[k].eta[2]));
    }
    EXPECT_LE(worst, kScaledTolerance * excursion) << "scale " << f;
  }
}

TEST(VesselLoop, SameInputsSameOutputsAndTheSeedMatters) {
  const Vessel v = LoadVessel(kOsv);
  Scenario s = LoadScenario(kSwing);
  s.duration = 60.0;
  s.environment.drift.spread = 100.0;
  // The metrics' allocation times are measured, not computed: compare the time series.
  auto series = [&] {
    const VesselDpResult r = Simulate(v, s, "lut");
    return TimeseriesCsv({r.metrics.dp, r.samples}, 4);
  };
  const std::string a = series();
  const std::string b = series();
  EXPECT_EQ(a, b);
  s.seed = 2;
  const std::string c = series();
  EXPECT_NE(a, c);
}

// --------------------------------------------------------------------------- options of the files

// controller.wind_feedforward: the demand gains minus the modelled wind load at the measured
// heading, exactly; the position error drops (head wind of 20 m/s, first 120 s).
TEST(VesselOptions, WindFeedforwardAddsMinusTheModelledWindLoad) {
  const Vessel v = LoadVessel(kOsv);
  Scenario s = LoadScenario(kSwing);
  s.duration = 120.0;
  s.events.clear();
  s.environment.current.speed = 0.0;  // the wind alone: what the feed-forward knows of
  s.environment.drift.mean = 0.0;
  s.controller.wind_feedforward = false;
  const VesselDpResult off = Simulate(v, s, "lut");
  s.controller.wind_feedforward = true;
  const VesselDpResult on = Simulate(v, s, "lut");
  ASSERT_FALSE(on.samples.empty());
  // The first step: the same state, so the PID parts agree and the difference is the feed-forward.
  double w[3];
  WindLoad(v, s.environment.wind, on.samples.front().eta[2], 0.0, 0.0, w);
  const double scale = std::max({std::fabs(w[0]), std::fabs(w[1]), std::fabs(w[2]), 1.0});
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(on.samples.front().tau_cmd[a] - off.samples.front().tau_cmd[a], -w[a], 1e-12 * scale) << a;
  }
  EXPECT_GT(std::fabs(w[0]), 10.0);  // a head wind of 20 m/s pushes the OSV aft by tens of kN
  EXPECT_LT(on.metrics.position_error_rms, 0.8 * off.metrics.position_error_rms);
  std::printf("wind feed-forward: rms position error %.4g m with, %.4g m without\n", on.metrics.position_error_rms,
              off.metrics.position_error_rms);
}

// thruster_dynamics.reduce_thrust_while_turning: with the interlock off, a unit keeps pushing while
// it turns (thrust above the interlock's cos(theta_cmd - theta) share); the 40-degree turn of
// SIMosv then strays further.
TEST(VesselOptions, ReduceThrustWhileTurningCanBeSwitchedOff) {
  Vessel v = LoadVessel(kOsv);
  Scenario s = LoadScenario(kSimOsv);
  s.duration = 150.0;
  const VesselDpResult on = Simulate(v, s, "lut");
  for (ThrusterDynamics& d : v.dynamics) d.reduce_while_turning = false;
  const VesselDpResult off = Simulate(v, s, "lut");
  // Where a stern unit is more than 90 degrees from its command, the interlock commands no thrust.
  auto pushing_the_wrong_way = [](const VesselDpResult& r) {
    int n = 0;
    for (const DpSample& row : r.samples) {
      for (int i = 2; i < 4; ++i) {
        if (std::cos(row.theta_cmd[i] - row.theta[i]) < 0.0 && std::fabs(row.thrust[i]) > 1.0) ++n;
      }
    }
    return n;
  };
  std::printf("reduce_thrust_while_turning: samples pushing > 90 deg off the command %d on, %d off; max "
              "position error %.4g m on, %.4g m off\n",
              pushing_the_wrong_way(on), pushing_the_wrong_way(off), on.metrics.position_error_max,
              off.metrics.position_error_max);
  EXPECT_GT(pushing_the_wrong_way(off), pushing_the_wrong_way(on));
  EXPECT_NE(on.metrics.position_error_max, off.metrics.position_error_max);
}

// thruster_dynamics.azimuth_gain_1_s: a lower angle-loop gain follows the command more slowly.
TEST(VesselOptions, AzimuthGainSetsHowFastTheAnglesFollow) {
  Vessel v = LoadVessel(kOsv);
  Scenario s = LoadScenario(kSimOsv);
  s.duration = 100.0;
  auto lag = [&](double gain) {
    for (ThrusterDynamics& d : v.dynamics) d.azimuth_gain = gain;
    const VesselDpResult r = Simulate(v, s, "lut");
    double sum = 0.0;
    for (const DpSample& row : r.samples) {
      for (int i = 2; i < 4; ++i) sum += std::fabs(std::remainder(row.theta_cmd[i] - row.theta[i], 2.0 * kPi));
    }
    return sum / static_cast<double>(2 * r.samples.size());
  };
  const double fast = lag(20.0), slow = lag(0.05);
  std::printf("azimuth gain: mean |theta_cmd - theta| %.4g rad at 20 1/s, %.4g rad at 0.05 1/s\n", fast, slow);
  EXPECT_GT(slow, 2.0 * fast);
}

// sensor_noise: the measured position and heading carry the sine; the commands follow it (more
// azimuth travel), and a zero amplitude changes nothing.
TEST(VesselOptions, SensorNoiseReachesTheCommandsAndZeroIsNone) {
  const Vessel v = LoadVessel(kOsv);
  Scenario s = LoadScenario(kSimOsv);
  s.duration = 100.0;
  const VesselDpResult clean = Simulate(v, s, "lut");
  s.noise_frequency = 0.2;
  const VesselDpResult zero = Simulate(v, s, "lut");
  EXPECT_EQ(TimeseriesCsv({zero.metrics.dp, zero.samples}, 4), TimeseriesCsv({clean.metrics.dp, clean.samples}, 4));
  s.noise_amplitude[0] = s.noise_amplitude[1] = 0.1;
  s.noise_amplitude[2] = 0.1 * kPi / 180.0;
  const VesselDpResult noisy = Simulate(v, s, "lut");
  std::printf("sensor noise (0.1 m, 0.1 deg, 0.2 Hz): azimuth travel %.4g rad, without %.4g rad\n",
              noisy.metrics.dp.azimuth_travel_total, clean.metrics.dp.azimuth_travel_total);
  EXPECT_GT(noisy.metrics.dp.azimuth_travel_total, 1.2 * clean.metrics.dp.azimuth_travel_total);
  EXPECT_TRUE(noisy.metrics.dp.noise);
}

// --------------------------------------------------------------------------- command line

TEST(VesselCli, RunsWritesOutputsAndRefusesBadInput) {
  TempDir dir;
  const test::CommandResult ok = RunCommand(Exe() + " simulate dp --vessel " + Q(kOsv) + " --scenario " + Q(kSimOsv) +
                                            " --table " + Q(MSS_OSV_360_H5) + " --duration 20 --allocator pinv --out " +
                                            Q(dir / "run"));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const nlohmann::json m = nlohmann::json::parse(test::ReadFile(dir / "run/metrics.json"));
  for (const char* key : {"rms_error", "time_saturated_s", "energy", "position_error_max_m", "heading_error_max_rad",
                          "slew_limited_time_s", "allocation_time_per_step_s", "vessel", "scenario"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  EXPECT_EQ(m["allocator"], "pinv");
  test::WriteFile(dir / "bad.yaml", "name: x\nlayout: ../nowhere.yaml\nmass_matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
                                    "damping_matrix: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n");
  const test::CommandResult bad = RunCommand(Exe() + " simulate dp --vessel " + Q(dir / "bad.yaml"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.yaml:2: layout = '../nowhere.yaml': no such file"), std::string::npos) << bad.err;
  const test::CommandResult mixed = RunCommand(Exe() + " simulate dp --vessel " + Q(kOsv) + " --case 3");
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_NE(mixed.err.find("--case is an option of the paper's cases"), std::string::npos) << mixed.err;
  const test::CommandResult lone = RunCommand(Exe() + " simulate dp --scenario " + Q(kSimOsv));
  EXPECT_EQ(lone.exit_code, 2);
  EXPECT_NE(lone.err.find("--scenario needs --vessel"), std::string::npos) << lone.err;
  EXPECT_FALSE(std::ifstream(dir / "bad/metrics.json").good());
}

}  // namespace
}  // namespace thrustlut::sim
