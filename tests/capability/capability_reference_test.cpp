// The capability analysis against an independent reference (issue 32; docs/capability.md#sign-convention,
// docs/capability.md#search). For three layouts whose attainable sets are not symmetric, the
// limiting wind speed per heading, intact and after every group failure, must equal the one found
// here by another formulation: not the project's AttainabilityLp (half-plane rows, the smallest
// utilisation, bisection on speed) but one LP per heading in the thrusters' own allowed sets written
// as convex combinations of their vertices, maximising the scale s of the thrust -load(V_ref) that
// they can produce; V* = V_ref sqrt(s). With wind alone the load is load(V_ref) (V / V_ref)^2 on one
// ray from 0, and every convex piece combination contains 0, so the attainable speeds are [0, V*]
// and a union of pieces gives the largest of its combinations' V*.
#include <gtest/gtest.h>

#include <ClpSimplex.hpp>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "thrustlut/capability/capability.hpp"
#include "thrustlut/layout.hpp"

namespace thrustlut::capability {
namespace {

const std::string kSource = THRUSTLUT_SOURCE_DIR;
constexpr double kPi = 3.14159265358979323846;

// Round-off allowed on a speed, relative to the search's ceiling: both LPs solve to about 1e-10 on
// rows scaled to the largest thrust, and the project accepts a utilisation up to 1 + 1e-9.
constexpr double kSpeedRoundOff = 1e-6;

// One thruster's allowed set as the generator models it (docs/allocation.md#thrust-limits,
// docs/allocation.md#combinations), built here from the layout's numbers: a union of convex pieces,
// each conv{0, vertices} in the vessel frame.
struct ReferenceUnit {
  double x = 0.0, y = 0.0;
  std::vector<std::vector<Eigen::Vector2d>> pieces;
};

// The inscribed polygon over directions centre +- half (rad): k = max(1, ceil(chords 2 half / 2 pi))
// equal chords, their ends on the circle of radius t_max.
std::vector<Eigen::Vector2d> SectorPolygon(double centre, double half, double t_max, int chords) {
  const int k = std::max(1, static_cast<int>(std::ceil(chords * 2.0 * half / (2.0 * kPi) - 1e-12)));
  std::vector<Eigen::Vector2d> v;
  for (int j = 0; j <= k; ++j) {
    const double a = centre - half + j * 2.0 * half / k;
    v.emplace_back(t_max * std::cos(a), t_max * std::sin(a));
  }
  return v;
}

ReferenceUnit Reference(const Thruster& t, int chords) {
  ReferenceUnit u;
  u.x = t.x;
  u.y = t.y;
  const Eigen::Vector2d axis(std::cos(t.mount_angle), std::sin(t.mount_angle));
  if (t.fixed_axis()) {
    u.pieces.push_back({t.max_thrust * axis, -t.max_reverse_thrust * axis});  // the segment
  } else if (t.forbidden_zones.empty()) {
    const double half = t.type == ThrusterType::kAzimuth360 ? kPi : t.max_swing;
    EXPECT_TRUE(half <= kPi / 2 || half == kPi) << t.name << ": a wide sector is not built by this reference";
    u.pieces.push_back(SectorPolygon(t.mount_angle, half, t.max_thrust, chords));
  } else {
    // A full turn less one zone: an arc of width w > 180 deg from the zone's end, covered by
    // ceil(w / 180 deg) half-planes spread evenly over it (docs/allocation.md#combinations).
    EXPECT_EQ(t.type, ThrusterType::kAzimuth360) << t.name;
    EXPECT_EQ(t.forbidden_zones.size(), 1u) << t.name << ": one zone only in this reference";
    const double start = t.forbidden_zones[0].to, w = 2.0 * kPi - t.forbidden_zones[0].width();
    EXPECT_GT(w, kPi) << t.name;
    const int k = static_cast<int>(std::ceil(w / kPi - 1e-12));
    for (int j = 0; j < k; ++j) {
      u.pieces.push_back(SectorPolygon(start + kPi / 2 + j * (w - kPi) / (k - 1), kPi / 2, t.max_thrust, chords));
    }
  }
  return u;
}

// The largest s >= 0 with s d produced by one piece of each unit: the variables are the weights
// lambda >= 0 of each piece's vertices, sum <= 1 per unit (conv{0, vertices}), and s.
double MaxScale(const std::vector<ReferenceUnit>& units, const std::vector<int>& piece, const Eigen::Vector3d& d) {
  double force = 0.0, lever = 1.0;  // rows scaled to the layout's size, so Clp's tolerances are relative
  for (const ReferenceUnit& u : units) {
    for (const auto& p : u.pieces) {
      for (const Eigen::Vector2d& v : p) force = std::max(force, v.norm());
    }
    lever = std::max({lever, std::fabs(u.x), std::fabs(u.y)});
  }
  std::vector<CoinBigIndex> start;
  std::vector<int> index;
  std::vector<double> value;
  const int rows = 3 + static_cast<int>(units.size());
  for (size_t i = 0; i < units.size(); ++i) {
    for (const Eigen::Vector2d& v : units[i].pieces[static_cast<size_t>(piece[i])]) {
      start.push_back(static_cast<CoinBigIndex>(index.size()));
      const double f[3] = {v.x() / force, v.y() / force, (units[i].x * v.y() - units[i].y * v.x()) / (force * lever)};
      for (int a = 0; a < 3; ++a) {
        index.push_back(a);
        value.push_back(f[a]);
      }
      index.push_back(3 + static_cast<int>(i));
      value.push_back(1.0);
    }
  }
  const double dn = d.norm();
  start.push_back(static_cast<CoinBigIndex>(index.size()));  // s, in units of force / |d|
  const double g[3] = {d(0) / dn, d(1) / dn, d(2) / (dn * lever)};
  for (int a = 0; a < 3; ++a) {
    index.push_back(a);
    value.push_back(-g[a]);
  }
  const int cols = static_cast<int>(start.size());
  start.push_back(static_cast<CoinBigIndex>(index.size()));
  std::vector<double> lower(static_cast<size_t>(cols), 0.0), upper(static_cast<size_t>(cols), COIN_DBL_MAX);
  std::vector<double> cost(static_cast<size_t>(cols), 0.0);
  cost.back() = -1.0;  // maximise s
  std::vector<double> row_lower(static_cast<size_t>(rows), -COIN_DBL_MAX), row_upper(static_cast<size_t>(rows), 1.0);
  for (int a = 0; a < 3; ++a) row_lower[static_cast<size_t>(a)] = row_upper[static_cast<size_t>(a)] = 0.0;
  ClpSimplex lp;
  lp.setLogLevel(0);
  lp.loadProblem(cols, rows, start.data(), index.data(), value.data(), lower.data(), upper.data(), cost.data(),
                 row_lower.data(), row_upper.data());
  lp.scaling(0);  // scaled above
  lp.primal();
  EXPECT_EQ(lp.status(), 0) << "the reference LP is feasible (s = 0) and bounded";
  return std::max(0.0, -lp.objectiveValue()) * force / dn;
}

// Every combination of one piece per unit.
std::vector<std::vector<int>> Combinations(const std::vector<ReferenceUnit>& units) {
  std::vector<std::vector<int>> out{{}};
  for (const ReferenceUnit& u : units) {
    std::vector<std::vector<int>> next;
    for (const std::vector<int>& c : out) {
      for (int p = 0; p < static_cast<int>(u.pieces.size()); ++p) {
        next.push_back(c);
        next.back().push_back(p);
      }
    }
    out = next;
  }
  return out;
}

// The reference limiting speed of the working units at a heading: the thrusters produce -load.
double ReferenceSpeed(const std::vector<ReferenceUnit>& units, const CapabilityEnvironment& env, double from_deg) {
  const double v_ref = env.wind_reference_speed;
  const Eigen::Vector3d thrust = -env.Load(from_deg, v_ref);  // the load on the hull, balanced
  double s = 0.0;
  for (const std::vector<int>& c : Combinations(units)) s = std::max(s, MaxScale(units, c, thrust));
  return v_ref * std::sqrt(s);
}

// Analyse's curves against the reference, intact and per failure group; returns the intact
// reference speeds.
std::vector<double> ExpectMatchesReference(const Layout& layout, const CapabilityEnvironment& env) {
  EXPECT_TRUE(env.QuadraticInSpeed() && env.current.empty()) << "the reference's load path is one ray from 0";
  const CapabilityResult r = Analyse(layout, env);
  EXPECT_EQ(r.headings_deg.size(), 36u);
  std::vector<std::vector<int>> configurations{{}};
  std::vector<const Curve*> curves{&r.intact};
  const std::vector<RedundancyGroup> groups = layout.FailureGroups();
  EXPECT_EQ(r.groups.size(), groups.size());
  for (size_t g = 0; g < groups.size() && g < r.groups.size(); ++g) {
    configurations.push_back(groups[g].thrusters);
    curves.push_back(&r.groups[g]);
  }
  const double slack = kSpeedRoundOff * env.max_wind_speed;
  std::vector<double> intact;
  for (size_t k = 0; k < configurations.size(); ++k) {
    std::vector<ReferenceUnit> units;
    for (size_t i = 0; i < layout.thrusters.size(); ++i) {
      const std::vector<int>& failed = configurations[k];
      if (std::find(failed.begin(), failed.end(), static_cast<int>(i)) == failed.end()) {
        units.push_back(Reference(layout.thrusters[i], layout.polygon_chords));
      }
    }
    for (size_t h = 0; h < r.headings_deg.size(); ++h) {
      const double want = ReferenceSpeed(units, env, r.headings_deg[h]), got = curves[k]->speed[h];
      if (k == 0) intact.push_back(want);
      SCOPED_TRACE(layout.name + " " + curves[k]->name + " at " + std::to_string(r.headings_deg[h]) + " deg: reference " +
                   std::to_string(want) + " m/s");
      if (want > env.max_wind_speed + slack) {
        EXPECT_EQ(got, env.max_wind_speed);  // held at the ceiling
      } else if (want > env.max_wind_speed - slack) {
        EXPECT_GT(got, want - env.resolution - slack);  // at the ceiling within round-off: either answer
      } else {
        // The largest speed proved attainable, less than one resolution below the edge, never above.
        EXPECT_LE(got, want + slack);
        EXPECT_GT(got, want - env.resolution - slack);
      }
    }
  }
  return intact;
}

// (a) Issue 32's case: two stern azimuths that push only ahead (+-30 deg about the bow) and a bow
// tunnel, forces times `force`; examples/capability/forward-azimuths.yaml at force 1.
std::string ForwardAzimuths(double force) {
  auto f = [force](double v) { return std::to_string(v * force); };
  return "name: forward-azimuths\nthrusters:\n"
         "  - {name: bow-tunnel, type: tunnel, x: 35, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.01, max_thrust: " +
         f(150) + "}\n"
         "  - {name: stern-stbd, type: azimuth, x: -40, y: 6, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: "
         "0.02, max_thrust: " + f(300) + "}\n"
         "  - {name: stern-port, type: azimuth, x: -40, y: -6, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: "
         "0.02, max_thrust: " + f(300) + "}\n";
}

// Issue 32's wind table (loads on the hull at 20 m/s), forces times `force`, yaw rows given.
std::string Wind(double force, const std::vector<std::vector<double>>& rows, double allowance) {
  std::string s = "dynamic_allowance: " + std::to_string(allowance) + "\nwind:\n  reference_speed: 20\n  loads:\n";
  for (const std::vector<double>& r : rows) {
    s += "    - [" + std::to_string(r[0]) + ", " + std::to_string(r[1] * force) + ", " + std::to_string(r[2] * force) +
         ", " + std::to_string(r[3] * force) + "]\n";
  }
  return s;
}

const std::vector<std::vector<double>> kIssueWind = {
    {0, -100, 0, 0}, {90, 0, -30, 0}, {180, 100, 0, 0}, {270, 0, 30, 0}, {360, -100, 0, 0}};

TEST(CapabilityReference, ForwardOnlyAzimuthsHoldTheBowAndNothingFromAstern) {
  for (double force : {1.0, 1e-3, 1e5}) {
    SCOPED_TRACE("force scale " + std::to_string(force));
    const Layout layout = ParseLayout(ForwardAzimuths(force), "forward-azimuths.yaml");
    const CapabilityEnvironment env = ParseCapabilityEnvironment(Wind(force, kIssueWind, 1.0), "wind.yaml", "");
    const std::vector<double> reference = ExpectMatchesReference(layout, env);
    const CapabilityResult r = Analyse(layout, env);
    // By hand: from the bow both azimuths push straight ahead, at the middle of one of their 11
    // chords over 60 deg: 2 x 300 cos(30/11 deg) = 100 (V / 20)^2.
    const double bow = 20.0 * std::sqrt(6.0 * std::cos(30.0 / 11.0 * kPi / 180.0));
    EXPECT_NEAR(reference[0], bow, kSpeedRoundOff * bow);
    EXPECT_LE(r.intact.speed[0], bow);
    EXPECT_GT(r.intact.speed[0], bow - env.resolution);
    // From astern the thrusters would have to push astern: nothing can.
    EXPECT_EQ(r.intact.speed[18], 0.0);
    EXPECT_EQ(reference[18], 0.0);
  }
  // The committed example is this fixture (docs/capability.md#example-forward-only-stern-azimuths).
  const Layout example = LoadLayout(kSource + "/examples/capability/forward-azimuths.yaml");
  const CapabilityEnvironment env = LoadCapabilityEnvironment(kSource + "/capability/environments/forward-azimuths-wind.yaml");
  const CapabilityResult a = Analyse(example, env);
  const CapabilityResult b =
      Analyse(ParseLayout(ForwardAzimuths(1.0), "forward-azimuths.yaml"),
              ParseCapabilityEnvironment(Wind(1.0, kIssueWind, 1.0), "wind.yaml", ""));
  EXPECT_EQ(a.intact.speed, b.intact.speed);
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (size_t g = 0; g < a.groups.size(); ++g) EXPECT_EQ(a.groups[g].speed, b.groups[g].speed) << a.groups[g].name;
}

// The reference itself tells the sign apart: the old convention (the load as the demand) gives the
// reverse of the right answer on this layout, so agreement above is not a symmetric accident.
TEST(CapabilityReference, TheLoadItselfIsNotWhatTheThrustersProduce) {
  const Layout layout = ParseLayout(ForwardAzimuths(1.0), "forward-azimuths.yaml");
  const CapabilityEnvironment env = ParseCapabilityEnvironment(Wind(1.0, kIssueWind, 1.0), "wind.yaml", "");
  std::vector<ReferenceUnit> units;
  for (const Thruster& t : layout.thrusters) units.push_back(Reference(t, layout.polygon_chords));
  const Eigen::Vector3d bow = env.Load(0.0, env.wind_reference_speed), stern = env.Load(180.0, env.wind_reference_speed);
  EXPECT_GT(MaxScale(units, {0, 0, 0}, -bow), 1.0);    // balancing the bow's load: held past 20 m/s
  EXPECT_EQ(MaxScale(units, {0, 0, 0}, bow), 0.0);     // producing the load itself: impossible
  EXPECT_EQ(MaxScale(units, {0, 0, 0}, -stern), 0.0);  // balancing the stern's: impossible
}

// (b) Tunnels whose reverse is half their forward rating, with two 360-deg stern azimuths; a yawing
// beam load so that port and starboard weather differ.
TEST(CapabilityReference, TunnelsWithAWeakerReverseMatchTheReference) {
  const std::string layout_text =
      "name: weak-reverse-tunnels\nthrusters:\n"
      "  - {name: bow-tunnel-1, type: tunnel, x: 32, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.01, max_thrust: 200, "
      "max_reverse_thrust: 100}\n"
      "  - {name: bow-tunnel-2, type: tunnel, x: 28, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.01, max_thrust: 200, "
      "max_reverse_thrust: 100}\n"
      "  - {name: stern-tunnel, type: tunnel, x: -30, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.01, max_thrust: 150, "
      "max_reverse_thrust: 75}\n"
      "  - {name: stern-stbd, type: azimuth-360, x: -40, y: 5, mount_angle_deg: 0, thrust_coefficient: 0.02, max_thrust: 250}\n"
      "  - {name: stern-port, type: azimuth-360, x: -40, y: -5, mount_angle_deg: 0, thrust_coefficient: 0.02, max_thrust: 250}\n"
      "redundancy_groups:\n  - {name: bow, thrusters: [bow-tunnel-1, bow-tunnel-2]}\n";
  const Layout layout = ParseLayout(layout_text, "weak-reverse-tunnels.yaml");
  const std::vector<std::vector<double>> wind = {{0, -120, 0, 0},     {60, -60, -180, 1500}, {90, 0, -220, 2500},
                                                 {120, 60, -180, 1500}, {180, 100, 0, 0},     {240, 60, 180, -1500},
                                                 {270, 0, 220, -2500}, {300, -60, 180, -1500}};
  const CapabilityEnvironment env = ParseCapabilityEnvironment(Wind(1.0, wind, 1.25), "wind.yaml", "");
  const std::vector<double> reference = ExpectMatchesReference(layout, env);
  // Weather from starboard needs the tunnels' forward thrust (+y), from port their weaker reverse.
  EXPECT_GT(reference[9], reference[27] + 1.0);
}

// (c) The refit OSV: 360-deg stern azimuths with forbidden zones facing each other (combinations).
TEST(CapabilityReference, RefitOsvWithZonesMatchesTheReference) {
  const Layout layout = LoadLayout(kSource + "/tables/layouts/mss-osv-refit.yaml");
  ASSERT_TRUE(layout.pieced());
  const std::vector<std::vector<double>> wind = {{0, -250, 0, 0},      {45, -200, -300, -3000}, {90, 0, -450, -2000},
                                                 {135, 150, -300, 3000}, {180, 200, 0, 0},       {225, 150, 300, -3000},
                                                 {270, 0, 450, 2000},   {315, -200, 300, 3000}};
  const CapabilityEnvironment env = ParseCapabilityEnvironment(Wind(1.0, wind, 1.25), "wind.yaml", "");
  ExpectMatchesReference(layout, env);
}

}  // namespace
}  // namespace thrustlut::capability
