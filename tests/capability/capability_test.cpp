// Redundancy groups, the attainability LP and the capability analysis (issue 22;
// docs/capability.md, docs/capability.md).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "thrustlut/allocation_model.hpp"
#include "thrustlut/attainability.hpp"
#include "thrustlut/capability/capability.hpp"
#include "thrustlut/saturation.hpp"

namespace thrustlut::capability {
namespace {

using test::TempDir;

const std::string kSource = THRUSTLUT_SOURCE_DIR;

// Four tunnels, symmetric: two pushing along x at y = +-5 m, two along y at x = +-20 m, each
// max_thrust T both ways. Forces scaled by `force` (the user's units), lengths in metres.
std::string CrossLayout(double force, const std::string& groups = "") {
  const std::string t = std::to_string(100.0 * force);
  return "name: cross\nthrusters:\n"
         "  - {name: surge-stbd, type: tunnel, x: 0, y: 5, mount_angle_deg: 0, thrust_coefficient: 1, max_thrust: " + t + "}\n"
         "  - {name: surge-port, type: tunnel, x: 0, y: -5, mount_angle_deg: 0, thrust_coefficient: 1, max_thrust: " + t + "}\n"
         "  - {name: bow, type: tunnel, x: 20, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: " + t + "}\n"
         "  - {name: stern, type: tunnel, x: -20, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: " + t + "}\n" +
         groups;
}

// A wind table at 10 m/s: from the bow -q_x, from the beam -q_y, nothing else (force units).
std::string WindOnly(double force, double qx, double qy, const std::string& extra = "") {
  auto f = [force](double v) { return std::to_string(v * force); };
  return "wind:\n  reference_speed: 10\n  loads:\n"
         "    - [0, " + f(-qx) + ", 0, 0]\n    - [90, 0, " + f(-qy) + ", 0]\n    - [180, " + f(qx) + ", 0, 0]\n"
         "    - [270, 0, " + f(qy) + ", 0]\n" + extra;
}

CapabilityEnvironment Env(const std::string& text) { return ParseCapabilityEnvironment(text, "env.yaml", ""); }

// The hand-checkable case: at heading 0 the load is -1.25 q_x (V / 10)^2 in X alone, balanced by the
// two surge tunnels at T each: V* = 10 sqrt(2 T / (1.25 q_x)); one surge tunnel failed, the other
// alone (its moment taken by the sway tunnels): V* = 10 sqrt(T / (1.25 q_x)). Likewise abeam with
// q_y; and a current load C from the bow lowers it to 10 sqrt((2 T - 1.25 C) / (1.25 q_x)).
TEST(Capability, HandCheckableCrossLayoutMatchesTheClosedForm) {
  for (double force : {1.0, 1e-3, 1e5}) {
    SCOPED_TRACE("force scale " + std::to_string(force));
    const Layout layout = ParseLayout(CrossLayout(force), "cross.yaml");
    const double T = 100.0 * force, qx = 40.0 * force, qy = 60.0 * force;
    CapabilityEnvironment env = Env(WindOnly(force, 40.0, 60.0));
    const CapabilityResult r = Analyse(layout, env);
    ASSERT_EQ(r.headings_deg.size(), 36u);
    EXPECT_FALSE(r.scanned);
    const double head = 10.0 * std::sqrt(2.0 * T / (1.25 * qx)), beam = 10.0 * std::sqrt(2.0 * T / (1.25 * qy));
    // The answer is the largest speed proved attainable, within the resolution below the edge.
    EXPECT_LE(r.intact.speed[0], head + 1e-9);
    EXPECT_GT(r.intact.speed[0], head - env.resolution);
    EXPECT_LE(r.intact.speed[9], beam + 1e-9);
    EXPECT_GT(r.intact.speed[9], beam - env.resolution);
    EXPECT_EQ(r.intact.limiting[0], (std::vector<int>{0, 1}));
    EXPECT_EQ(r.intact.limiting[9], (std::vector<int>{2, 3}));
    ASSERT_EQ(r.groups.size(), 4u);  // default: each thruster its own group, named after it
    EXPECT_EQ(r.groups[0].name, "surge-stbd");
    const double one = 10.0 * std::sqrt(T / (1.25 * qx));
    EXPECT_LE(r.groups[0].speed[0], one + 1e-9);
    EXPECT_GT(r.groups[0].speed[0], one - env.resolution);
    EXPECT_EQ(r.groups[0].limiting[0], (std::vector<int>{1}));
    EXPECT_LE(r.wcsf[0], one + 1e-9);
    // A current of C = 50 force units from every direction's bow... here a table from the bow only.
    env = Env(WindOnly(force, 40.0, 60.0, "current:\n  loads: [[0, " + std::to_string(-50.0 * force) +
                                                ", 0, 0], [180, " + std::to_string(50.0 * force) + ", 0, 0]]\n"));
    const CapabilityResult c = Analyse(layout, env);
    const double with_current = 10.0 * std::sqrt((2.0 * T - 1.25 * 50.0 * force) / (1.25 * qx));
    EXPECT_LE(c.intact.speed[0], with_current + 1e-9);
    EXPECT_GT(c.intact.speed[0], with_current - env.resolution);
  }
}

TEST(Capability, MoreThrustNeverLowersAndAFailureNeverRaisesCapability) {
  for (const char* name : {"mss-osv-360", "mss-supply"}) {
    SCOPED_TRACE(name);
    const std::string env_file = std::string(name) == "mss-supply" ? "supply-dnv-level1.yaml" : "osv-dnv-level1.yaml";
    Layout layout = LoadLayout(kSource + "/tables/layouts/" + name + ".yaml");
    const CapabilityEnvironment env = LoadCapabilityEnvironment(kSource + "/capability/environments/" + env_file);
    const CapabilityResult base = Analyse(layout, env);
    for (const Curve& g : base.groups) {
      for (size_t h = 0; h < base.headings_deg.size(); ++h) {
        EXPECT_LE(g.speed[h], base.intact.speed[h]) << g.name << " heading " << base.headings_deg[h];
        EXPECT_LE(base.wcsf[h], g.speed[h]);
      }
    }
    for (Thruster& t : layout.thrusters) {
      t.max_thrust *= 1.1;
      if (t.fixed_axis()) t.max_reverse_thrust *= 1.1;
    }
    const CapabilityResult more = Analyse(layout, env);
    int raised = 0;
    for (size_t h = 0; h < base.headings_deg.size(); ++h) {
      EXPECT_GE(more.intact.speed[h], base.intact.speed[h]) << base.headings_deg[h];
      EXPECT_GE(more.wcsf[h], base.wcsf[h]) << base.headings_deg[h];
      raised += more.intact.speed[h] > base.intact.speed[h] ? 1 : 0;
    }
    EXPECT_GT(raised, 0);  // 10 % more thrust shows somewhere below the ceiling
  }
}

TEST(Capability, OsvGroupsAndSummary) {
  const Layout layout = LoadLayout(kSource + "/tables/layouts/mss-osv-360.yaml");
  const CapabilityEnvironment env = LoadCapabilityEnvironment(kSource + "/capability/environments/osv-dnv-level1.yaml");
  EXPECT_TRUE(env.wind_from_vessel);
  const CapabilityResult r = Analyse(layout, env);
  ASSERT_EQ(r.groups.size(), 3u);
  EXPECT_EQ(r.groups[0].name, "bow");
  EXPECT_EQ(r.groups[0].failed, (std::vector<int>{0, 1}));
  EXPECT_TRUE(r.scanned);  // wave drift grows with Hs^2 ~ V^4
  // The bow tunnels carry the beam: losing both is the worst failure abeam.
  EXPECT_EQ(r.groups[static_cast<size_t>(r.wcsf_group[9])].name, "bow");
  EXPECT_LT(r.wcsf[9], r.intact.speed[9]);
  EXPECT_DOUBLE_EQ(BowMinimum(r.headings_deg, r.wcsf), std::fmin(std::fmin(r.wcsf[0], r.wcsf[1]),
                                                                 std::fmin(std::fmin(r.wcsf[2], r.wcsf[3]),
                                                                           std::fmin(r.wcsf[33], std::fmin(r.wcsf[34], r.wcsf[35])))));
  const nlohmann::json j = nlohmann::json::parse(ToJson(layout, env, r));
  for (const char* key : {"headings_deg", "intact", "groups", "wcsf", "wcsf_group", "limiting_thrusters", "summary"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["groups"]["bow"].size(), 36u);
  EXPECT_EQ(j["wcsf"].size(), 36u);
  EXPECT_EQ(j["limiting_thrusters"]["intact"].size(), 36u);
}

// The analysis' speeds do not depend on the force unit (every tolerance is relative to the layout's scale).
TEST(Capability, ScaledUnitsGiveTheSameSpeeds) {
  const Layout base = LoadLayout(kSource + "/tables/layouts/mss-osv-360.yaml");
  const CapabilityEnvironment env = LoadCapabilityEnvironment(kSource + "/capability/environments/osv-dnv-level1.yaml");
  const CapabilityResult r = Analyse(base, env);
  for (double s : {1e-3, 1e5}) {
    Layout layout = base;
    for (Thruster& t : layout.thrusters) {
      t.max_thrust *= s;
      t.max_reverse_thrust *= s;
    }
    CapabilityEnvironment scaled = env;
    for (LoadTable* t : {&scaled.wind, &scaled.current, &scaled.drift}) {
      for (auto* v : {&t->x, &t->y, &t->n}) {
        for (double& x : *v) x *= s;
      }
    }
    const CapabilityResult q = Analyse(layout, scaled);
    for (size_t h = 0; h < r.headings_deg.size(); ++h) {
      EXPECT_NEAR(q.intact.speed[h], r.intact.speed[h], env.resolution) << s << " at " << r.headings_deg[h];
      EXPECT_NEAR(q.wcsf[h], r.wcsf[h], env.resolution) << s << " at " << r.headings_deg[h];
    }
  }
}

// The attainability LP against the generator's exact method (Saturate: certified QP optima and
// proofs of infeasibility) on seeded demands, intact and with a thruster removed from the layout.
TEST(Attainability, AgreesWithTheExactMethodOnSeededDemands) {
  const Layout layout = LoadLayout(kSource + "/tables/layouts/mss-supply.yaml");
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int failed : {-1, 1, 4}) {
    SCOPED_TRACE("failed " + std::to_string(failed));
    Layout rest = layout;
    std::vector<int> out;
    if (failed >= 0) {
      rest.thrusters.erase(rest.thrusters.begin() + failed);
      out.push_back(failed);
    }
    const AllocationModel model(rest);
    AttainabilityLp lp(layout, out);
    EXPECT_EQ(lp.rank(), 3);
    const Eigen::Vector3d hi = model.AttainableMax();
    int near_boundary = 0, inside = 0, outside = 0;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d tau(1.3 * u(rng) * hi(0), 1.3 * u(rng) * hi(1), 1.3 * u(rng) * hi(2));
      const SaturationResult exact = Saturate(model, tau, SaturationPolicy::kDirection);
      const double util = lp.Utilisation(tau);
      // The direction factor s (largest s <= 1 with s tau attainable) is 1 / utilisation on rays,
      // since the thrust sets scale with their limits; away from s = 1 both must agree on the answer.
      if (std::fabs(exact.scale - 1.0) < 1e-7 && !exact.attainable) {
        ++near_boundary;
        continue;
      }
      (exact.attainable ? inside : outside) += 1;
      EXPECT_EQ(exact.attainable, util <= 1.0 + kAttainabilitySlack) << TauText(tau) << " u " << util;
      if (!exact.attainable) {
        EXPECT_NEAR(exact.scale * util, 1.0, 1e-6) << TauText(tau);
      }
    }
    EXPECT_LT(near_boundary, 20);
    EXPECT_GT(inside, 200);  // both answers are exercised
    EXPECT_GT(outside, 200);
    std::printf("failed %d: %d attainable, %d not, %d at the boundary\n", failed, inside, outside, near_boundary);
  }
}

TEST(Attainability, LostAuthorityIsNamed) {
  // Only the two surge tunnels left: no sway.
  const Layout layout = ParseLayout(CrossLayout(1.0), "cross.yaml");
  AttainabilityLp lp(layout, {2, 3});
  EXPECT_EQ(lp.rank(), 2);
  EXPECT_EQ(lp.LostAuthority(), "sway");
  EXPECT_TRUE(lp.Attainable(Eigen::Vector3d(50.0, 0.0, 100.0)));
  EXPECT_FALSE(lp.Attainable(Eigen::Vector3d(0.0, 1.0, 0.0)));
  EXPECT_TRUE(std::isinf(lp.Utilisation(Eigen::Vector3d(0.0, 1.0, 0.0))));
  AttainabilityLp one(layout, {0, 2, 3});
  EXPECT_EQ(one.rank(), 1);
  EXPECT_EQ(one.LostAuthority(), "sway and yaw");
}

TEST(RedundancyGroups, LayoutKeyIsValidated) {
  const Layout ok = ParseLayout(
      CrossLayout(1.0, "redundancy_groups:\n  - {name: surge, thrusters: [surge-stbd, surge-port]}\n"), "cross.yaml");
  const std::vector<RedundancyGroup> g = ok.FailureGroups();
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0].name, "surge");
  EXPECT_EQ(g[0].thrusters, (std::vector<int>{0, 1}));
  EXPECT_EQ(g[1].name, "bow");
  EXPECT_EQ(g[2].name, "stern");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"  - {name: a, thrusters: [surge-stbd, nobody]}\n", "'nobody': is not a thruster of the layout"},
      {"  - {name: a, thrusters: [surge-stbd]}\n  - {name: b, thrusters: [bow, surge-stbd]}\n",
       "is already in group 'a'"},
      {"  - {name: a, thrusters: [bow]}\n  - {name: a, thrusters: [stern]}\n", "duplicate group name"},
      {"  - {name: stern, thrusters: [bow]}\n", "is the name of a thruster in no group"},
      {"  - {name: Bow, thrusters: [bow]}\n", "must match [a-z][a-z0-9_-]*"},
      {"  - {name: a, thrusters: []}\n", "must be a non-empty list of thruster names"},
  };
  for (const auto& [groups, message] : bad) {
    try {
      ParseLayout(CrossLayout(1.0, "redundancy_groups:\n" + groups), "cross.yaml");
      ADD_FAILURE() << "accepted: " << groups;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cross.yaml:"), std::string::npos) << e.what();
    }
  }
}

TEST(CapabilityEnvironmentFile, BadInputIsRefusedWithFieldAndRule) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"wind: {reference_speed: 10}\n", "wind.loads: missing required key"},
      {"wind: {loads: [[0, 1, 0, 0], [90, 0, 1, 0]]}\n", "wind.reference_speed: missing required key"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [90, 0, 1, 0], [45, 0, 0, 0]]}\n",
       "directions must increase strictly"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0], [90, 0, 1, 0]]}\n", "must be a row [direction_deg, X, Y, N]"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [370, 0, 1, 0]]}\n", "must be within one turn"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [360, 0, 1, 0]]}\n", "must repeat its loads"},
      {"wind: {model: vessel}\n", "needs the top-level key `vessel`"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [90, 0, 1, 0]]}\ncurrent: {speed: 0.5}\n",
       "needs the top-level key `vessel`"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [90, 0, 1, 0]]}\nheading_step_deg: 7\n", "must divide 360"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [90, 0, 1, 0]]}\ndynamic_allowance: 0.9\n", "must be in [1, 10]"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [90, 0, 1, 0]]}\nwave_drift: {loads: [[0, 1, 0, 0], [90, 0, 1, 0]], "
       "reference_hs: 2, hs: [[0, 0], [10, 3], [5, 4]]}\n",
       "wind speeds must be >= 0 and increase strictly"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [90, 0, 1, 0]]}\nwaves: 3\n", "waves"},
      // Rows that are not finite (issue 32): the file's line, the field, the value, the rule.
      {"wind:\n  reference_speed: 10\n  loads:\n    - [0, 1, 0, 0]\n    - [90, 0, .nan, 0]\n",
       "env.yaml:5: wind.loads[1][2] = .nan: must be finite"},
      {"wind: {reference_speed: 10, loads: [[0, .inf, 0, 0], [90, 0, 1, 0]]}\n", "wind.loads[0][1] = .inf: must be finite"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [90, 0, 1, 0]]}\ncurrent: {loads: [[0, 1, 0, -.Inf], [90, 0, 1, 0]]}\n",
       "current.loads[0][3] = -.Inf: must be finite"},
      {"wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [90, 0, 1, 0]]}\nwave_drift: {loads: [[0, 1, 0, 0], [.NaN, 0, 1, 0]], "
       "reference_hs: 2, hs: pierson-moskowitz}\n",
       "wave_drift.loads[1][0] = .NaN: must be finite"},
  };
  for (const auto& [text, message] : bad) {
    try {
      Env(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("env.yaml:"), std::string::npos) << e.what();
    }
  }
}

// The environment's vessel file gives the hull's models only (issue 32): a vessel whose own layout
// is broken, or is not the analysed one, still gives its wind and current models, the same loads as
// through the intact vessel file; and the command analyses the layout it is given.
TEST(CapabilityEnvironmentFile, TheVesselGivesOnlyTheHullsModels) {
  TempDir dir;
  std::string vessel = test::ReadFile(kSource + "/sim/vessels/mss-osv.yaml");
  const size_t at = vessel.find("layout: ../../tables/layouts/mss-osv-360.yaml");
  ASSERT_NE(at, std::string::npos);
  vessel.replace(at, std::string("layout: ../../tables/layouts/mss-osv-360.yaml").size(), "layout: broken-layout.yaml");
  const std::string dynamics = "thruster_dynamics: {";
  ASSERT_NE(vessel.find(dynamics), std::string::npos);
  // Dynamics that name a unit of neither layout: the vessel file's business, not the analysis'.
  vessel.replace(vessel.find(dynamics), dynamics.size(), dynamics + "thrusters: {no-such-unit: {slew_rate_deg_s: 10}}, ");
  test::WriteFile(dir / "broken-layout.yaml", "name: broken\nthrusters: 3\n");
  test::WriteFile(dir / "vessel.yaml", vessel);
  const std::string models = "wind: {model: vessel}\ncurrent: {speed: 0.5}\n";
  test::WriteFile(dir / "env.yaml", "vessel: vessel.yaml\n" + models);
  const CapabilityEnvironment hull = LoadCapabilityEnvironment(dir / "env.yaml");
  const CapabilityEnvironment whole = ParseCapabilityEnvironment(
      "vessel: " + kSource + "/sim/vessels/mss-osv.yaml\n" + models, "env.yaml", "");
  for (double from : {0.0, 45.0, 90.0, 200.0}) {
    EXPECT_EQ(hull.Load(from, 12.0), whole.Load(from, 12.0)) << from;
    EXPECT_NE(hull.Load(from, 12.0).norm(), 0.0) << from;
  }
  const test::CommandResult r = test::Run(test::Q(test::Exe()) + " capability " +
                                          test::Q(kSource + "/examples/capability/forward-azimuths.yaml") +
                                          " --environment " + test::Q(dir / "env.yaml") + " --out " + test::Q(dir / "out") +
                                          " --no-plot");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("thrustlut capability forward-azimuths:"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(test::ReadFile(dir / "out/capability.json"));
  EXPECT_EQ(j["layout"], "forward-azimuths");
  EXPECT_EQ(j["group_members"].size(), 3u);  // the example's three units, not the vessel's four
}

TEST(CapabilityEnvironmentFile, TablesInterpolatePeriodically) {
  const CapabilityEnvironment env =
      Env("dynamic_allowance: 1\nwind: {reference_speed: 10, loads: [[-90, 0, 10, 0], [0, -20, 0, 4], [90, 0, -10, 0]]}\n");
  EXPECT_NEAR(env.Load(45.0, 10.0)(0), -10.0, 1e-12);
  EXPECT_NEAR(env.Load(45.0, 10.0)(1), -5.0, 1e-12);
  EXPECT_NEAR(env.Load(180.0, 20.0)(1), 0.0, 1e-12);  // halfway between 90 and 270 (= -90), times 4
  EXPECT_NEAR(env.Load(360.0, 5.0)(2), 1.0, 1e-12);    // 4 (5 / 10)^2
}

TEST(CapabilityCli, WritesReproducibleOutputsAndRefusesBadInput) {
  TempDir dir;
  const std::string cmd = test::Q(test::Exe()) + " capability " + test::Q(kSource + "/tables/layouts/mss-osv-360.yaml") +
                          " --environment " + test::Q(kSource + "/capability/environments/osv-dnv-level1.yaml") +
                          " --out " + test::Q(dir / "out") + " --table " + test::Q(MSS_OSV_360_H5) + " --no-plot";
  const test::CommandResult a = test::Run(cmd);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("WCSF"), std::string::npos) << a.out;
  const std::string json = test::ReadFile(dir / "out/capability.json");
  const std::string csv = test::ReadFile(dir / "out/capability.csv");
  ASSERT_EQ(test::Run(cmd).exit_code, 0);
  EXPECT_EQ(test::ReadFile(dir / "out/capability.json"), json);
  EXPECT_EQ(test::ReadFile(dir / "out/capability.csv"), csv);
  const nlohmann::json j = nlohmann::json::parse(json);
  ASSERT_TRUE(j.contains("cross_check"));
  // The box table saturates at or before the exact edge: never later by more than the resolution.
  EXPECT_EQ(j["cross_check"]["headings_saturated_late"].get<int>(), 0);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "heading_deg,intact,without_bow,without_stern-stbd-room,without_stern-port-room,wcsf,wcsf_group,"
            "intact_limiting,wcsf_limiting,intact_utilisation_bow-tunnel-1,intact_utilisation_bow-tunnel-2,"
            "intact_utilisation_stern-stbd,intact_utilisation_stern-port,wcsf_utilisation_bow-tunnel-1,"
            "wcsf_utilisation_bow-tunnel-2,wcsf_utilisation_stern-stbd,wcsf_utilisation_stern-port");
  // A failure set: every configuration's table against its own curve, none saturating late.
  const test::CommandResult f = test::Run(test::Q(test::Exe()) + " capability " +
                                          test::Q(kSource + "/tables/layouts/mss-osv-360.yaml") + " --environment " +
                                          test::Q(kSource + "/capability/environments/osv-dnv-level1.yaml") + " --out " +
                                          test::Q(dir / "failures") + " --table " + test::Q(MSS_OSV_360_FAILURES_H5) +
                                          " --no-plot");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const nlohmann::json jf = nlohmann::json::parse(test::ReadFile(dir / "failures/capability.json"));
  ASSERT_EQ(jf["cross_check"]["configurations"].size(), 4u);
  for (const auto& [name, c] : jf["cross_check"]["configurations"].items()) {
    EXPECT_EQ(c["headings_saturated_late"].get<int>(), 0) << name;
  }
  // A bad environment: exit 2, the earlier outputs untouched.
  test::WriteFile(dir / "bad.yaml", "wind: {reference_speed: 10, loads: [[0, 1, 0, 0], [0, 0, 1, 0]]}\n");
  const test::CommandResult b = test::Run(test::Q(test::Exe()) + " capability " +
                                          test::Q(kSource + "/tables/layouts/mss-osv-360.yaml") + " --environment " +
                                          test::Q(dir / "bad.yaml") + " --out " + test::Q(dir / "out"));
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("bad.yaml:1: wind.loads[1][0] = 0: directions must increase strictly"), std::string::npos)
      << b.err;
  EXPECT_EQ(test::ReadFile(dir / "out/capability.json"), json);
  // A layout with an unlimited thruster: exit 2 naming it.
  test::WriteFile(dir / "free.yaml",
                  "name: free\nthrusters:\n  - {name: a, x: 1, y: 0, mount_angle_deg: 0, max_swing_deg: 90, thrust_coefficient: 1}\n"
                  "  - {name: b, x: -1, y: 0, mount_angle_deg: 180, max_swing_deg: 90, thrust_coefficient: 1}\n");
  const test::CommandResult c = test::Run(test::Q(test::Exe()) + " capability " + test::Q(dir / "free.yaml") +
                                          " --environment " + test::Q(kSource + "/capability/environments/osv-dnv-level1.yaml") +
                                          " --out " + test::Q(dir / "out2"));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("thruster 'a' has no max_thrust"), std::string::npos) << c.err;
}

// The command draws its figures into --out (issue 32), and the JSON gives every working thruster's
// utilisation at the limiting load: the limiting ones at their limit there, none beyond it. Without
// matplotlib it says so and succeeds with the JSON and CSV; --no-plot draws nothing.
TEST(CapabilityCli, DrawsItsFiguresAndRecordsTheUtilisationAtTheLimit) {
  TempDir dir;
  const std::string args = " capability " + test::Q(kSource + "/examples/capability/forward-azimuths.yaml") +
                           " --environment " + test::Q(kSource + "/capability/environments/forward-azimuths-wind.yaml");
  const test::CommandResult a = test::Run(test::Q(test::Exe()) + args + " --out " + test::Q(dir / "out"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  for (const char* png : {"capability.png", "capability_utilisation.png"}) {
    const std::string bytes = test::ReadFile(dir / (std::string("out/") + png));
    EXPECT_GT(bytes.size(), 10000u) << png;
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << png;
  }
  const nlohmann::json j = nlohmann::json::parse(test::ReadFile(dir / "out/capability.json"));
  const double cap = j["max_speed_m_s"], res = j["resolution_m_s"];
  // A limiting unit at V* pushes at least on a chord's middle (64 chords a turn): cos(pi / 64) of
  // its rating; at the reported speed, less than one resolution below V*, by (V / (V + res))^2.
  const double chord = std::cos(3.14159265358979323846 / 64.0);
  constexpr double kRoundOff = 1e-6;  // the LP's tolerance on a fraction of order 1
  int checked = 0;
  for (const auto& [config, rows] : j["utilisation"].items()) {
    const nlohmann::json& speeds = config == "intact" ? j["intact"] : j["groups"][config];
    ASSERT_EQ(rows.size(), 36u) << config;
    ASSERT_EQ(rows[0].size(), config == "intact" ? 3u : 2u) << config;  // the working units
    for (size_t h = 0; h < rows.size(); ++h) {
      for (const auto& [name, u] : rows[h].items()) EXPECT_LE(u.get<double>(), 1.0 + kRoundOff) << config << " " << name;
      const double v = speeds[h];
      if (v <= 0.0 || v >= cap) continue;
      for (const auto& name : j["limiting_thrusters"][config][h]) {
        EXPECT_GE(rows[h][name.get<std::string>()].get<double>(), chord * (v / (v + res)) * (v / (v + res)) - kRoundOff)
            << config << " at heading " << h << ": " << name;
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 20);  // 28 limiting units at headings inside the search
  // Python without matplotlib (site-packages off): a message, exit 0, the JSON and CSV written.
  test::WriteFile(dir / "python", "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n");
  std::filesystem::permissions(dir / "python", std::filesystem::perms::owner_all);
  const test::CommandResult b =
      test::Run("THRUSTLUT_PYTHON=" + test::Q(dir / "python") + " " + test::Q(test::Exe()) + args + " --out " +
                test::Q(dir / "bare"));
  EXPECT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.err.find("no figure drawn"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("has no matplotlib"), std::string::npos) << b.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "bare/capability.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "bare/capability.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "bare/capability.png"));
  const test::CommandResult c = test::Run(test::Q(test::Exe()) + args + " --out " + test::Q(dir / "plain") + " --no-plot");
  EXPECT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(c.err, "");
  EXPECT_FALSE(std::filesystem::exists(dir / "plain/capability.png"));
  EXPECT_EQ(test::ReadFile(dir / "plain/capability.json"), test::ReadFile(dir / "out/capability.json"));
}

}  // namespace
}  // namespace thrustlut::capability
