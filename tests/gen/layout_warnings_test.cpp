// Unit slips (issue 19): FindLayoutWarnings on slipped layouts, at its thresholds, and on every
// committed layout (none). The CLI side (warning lines, --strict) is in tests/cli/cli_generate_test.cpp.
#include "thrustlut/layout_warnings.hpp"

#include <gtest/gtest.h>

#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut {
namespace {

struct Unit {
  double x, y, mount, swing, k, max_thrust;  // max_thrust <= 0: unlimited
};

// Four units at the corners of a rectangle, diagonal mounts: full rank, symmetric attainable box.
std::vector<Unit> Quad(double max_thrust = 150.0) {
  return {{-1.0, -0.5, -135, 75, 8, max_thrust},
          {-1.0, 0.5, 135, 75, 8, max_thrust},
          {1.0, -0.4, -45, 75, 5, max_thrust},
          {1.0, 0.4, 45, 75, 5, max_thrust}};
}

Layout Make(const std::vector<Unit>& units, const std::string& grid = "") {
  std::ostringstream s;
  s.precision(17);
  s << "name: slip\nthrusters:\n";
  for (size_t i = 0; i < units.size(); ++i) {
    const Unit& u = units[i];
    s << "  - {name: u" << i << ", x: " << u.x << ", y: " << u.y << ", mount_angle_deg: " << u.mount
      << ", max_swing_deg: " << u.swing << ", thrust_coefficient: " << u.k;
    if (u.max_thrust > 0) s << ", max_thrust: " << u.max_thrust;
    s << "}\n";
  }
  s << (grid.empty() ? (units[0].max_thrust > 0 ? "grid:\n  X: {points: 5}\n  Y: {points: 5}\n  N: {points: 5}\n"
                                                : "grid:\n  X: {min: -1, max: 1, points: 5}\n  Y: {min: -1, max: 1, points: 5}\n"
                                                  "  N: {min: -1, max: 1, points: 5}\n")
                       : grid);
  return ParseLayout(s.str(), "slip.yaml");
}

std::vector<LayoutWarning> Of(const Layout& l, LayoutWarningKind kind) {
  std::vector<LayoutWarning> all = FindLayoutWarnings(l), out;
  std::copy_if(all.begin(), all.end(), std::back_inserter(out), [kind](const LayoutWarning& w) { return w.kind == kind; });
  return out;
}

TEST(GenLayoutWarnings, CommittedLayoutsHaveNone) {
  const std::string dir = std::string(THRUSTLUT_SOURCE_DIR) + "/tables/layouts";
  DIR* d = opendir(dir.c_str());
  ASSERT_NE(d, nullptr) << dir;
  int layouts = 0;
  while (const dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() < 5 || name.substr(name.size() - 5) != ".yaml") continue;
    ++layouts;
    const std::vector<LayoutWarning> w = FindLayoutWarnings(LoadLayout(dir + "/" + name));
    if (name == "mss-osv.yaml") {
      // The MSS OSV as published: its stern azimuths push forward only (+-60 deg, thrust >= 0) and
      // the tunnels push sideways, so its attainable X is [~0, 1075] kN. The lopsided-box warning
      // is true of it, and the only one expected.
      ASSERT_EQ(w.size(), 1u) << (w.empty() ? "" : w.front().Text());
      EXPECT_EQ(w[0].kind, LayoutWarningKind::kLopsidedBox) << w[0].Text();
      EXPECT_EQ(w[0].field, "attainable X") << w[0].Text();
      continue;
    }
    EXPECT_TRUE(w.empty()) << name << ": " << (w.empty() ? "" : w.front().Text());
  }
  closedir(d);
  EXPECT_GE(layouts, 14);
}

TEST(GenLayoutWarnings, MaxThrustInNewtonsAmongKilonewtons) {
  std::vector<Unit> u = Quad(150.0);
  u[2].max_thrust = 1e5;  // the slip
  const auto w = Of(Make(u), LayoutWarningKind::kMaxThrustRatio);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].units, std::vector<int>{2});
  EXPECT_EQ(w[0].observed, 1e5);
  EXPECT_EQ(w[0].reference, 150.0);
  EXPECT_NE(w[0].Text().find("thrusters[2] (\"u2\").max_thrust = 100000"), std::string::npos) << w[0].Text();
  EXPECT_NE(w[0].Text().find("median 150"), std::string::npos) << w[0].Text();
}

TEST(GenLayoutWarnings, RatioThresholdIsMoreThan100xEitherWay) {
  std::vector<Unit> u = Quad(2.0);
  u[0].max_thrust = 200.0;  // exactly 100x: no warning
  EXPECT_TRUE(Of(Make(u), LayoutWarningKind::kMaxThrustRatio).empty());
  u[0].max_thrust = 200.0001;
  EXPECT_EQ(Of(Make(u), LayoutWarningKind::kMaxThrustRatio).size(), 1u);
  u = Quad(100.0);
  u[3].max_thrust = 1.0;  // exactly 100x below
  EXPECT_TRUE(Of(Make(u), LayoutWarningKind::kMaxThrustRatio).empty());
  u[3].max_thrust = 0.999;
  const auto w = Of(Make(u), LayoutWarningKind::kMaxThrustRatio);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].units, std::vector<int>{3});
}

TEST(GenLayoutWarnings, TwoUnitsApartAreBothNamed) {
  std::vector<Unit> u = {{-1, 0, 180, 90, 8, 150}, {1, 0.3, 0, 90, 8, 1e5}};
  const auto w = Of(Make(u), LayoutWarningKind::kMaxThrustRatio);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].units, std::vector<int>{0});
  EXPECT_EQ(w[1].units, std::vector<int>{1});
}

TEST(GenLayoutWarnings, ThrustCoefficientRatio) {
  std::vector<Unit> u = Quad(-1);
  for (Unit& x : u) x.k = 4.0;
  u[1].k = 400.0;  // exactly 100x
  EXPECT_TRUE(Of(Make(u), LayoutWarningKind::kThrustCoefficientRatio).empty());
  u[1].k = 401.0;
  auto w = Of(Make(u), LayoutWarningKind::kThrustCoefficientRatio);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].units, std::vector<int>{1});
  EXPECT_NE(w[0].Text().find("thrust_coefficient = 401"), std::string::npos) << w[0].Text();
  u[1].k = 0.0399;  // below
  w = Of(Make(u), LayoutWarningKind::kThrustCoefficientRatio);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].units, std::vector<int>{1});
}

TEST(GenLayoutWarnings, EveryAngleBelowTwoPiIsRadians) {
  std::vector<Unit> u = Quad();
  const double mounts[4] = {-2.356, 2.356, -0.785, 0.785};
  for (int i = 0; i < 4; ++i) u[i].mount = mounts[i], u[i].swing = 1.309;
  auto w = Of(Make(u), LayoutWarningKind::kRadians);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].units.size(), 4u);
  EXPECT_NE(w[0].Text().find("u0 (-2.356, 1.309)"), std::string::npos) << w[0].Text();
  // The threshold: the largest angle just below 2 pi fires, just above does not.
  u[0].mount = -6.2831;
  EXPECT_EQ(Of(Make(u), LayoutWarningKind::kRadians).size(), 1u);
  u[0].mount = -6.2832;  // no longer every angle; each unit still reads as radians on its own
  w = Of(Make(u), LayoutWarningKind::kRadians);
  ASSERT_EQ(w.size(), 4u);
  EXPECT_EQ(w[0].units, std::vector<int>{0});
  EXPECT_NE(w[0].Text().find("max_swing_deg = 1.309"), std::string::npos) << w[0].Text();
}

TEST(GenLayoutWarnings, OneUnitInRadians) {
  std::vector<Unit> u = Quad();
  u[1].mount = 2.35619;  // 135 deg
  u[1].swing = 1.309;    // 75 deg
  const auto w = Of(Make(u), LayoutWarningKind::kRadians);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].units, std::vector<int>{1});
  EXPECT_NE(w[0].Text().find("thrusters[1] (\"u1\")"), std::string::npos) << w[0].Text();
  EXPECT_NE(w[0].Text().find("135"), std::string::npos) << w[0].Text();
}

TEST(GenLayoutWarnings, OneSwingInRadians) {
  std::vector<Unit> u = Quad();
  u[0].mount = 180;
  u[0].swing = 0.785;  // 45 deg typed in radians (docs/user-guide.md's amplification example)
  const auto w = Of(Make(u), LayoutWarningKind::kRadians);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].Text().find("thrusters[0] (\"u0\").max_swing_deg = 0.785"), std::string::npos) << w[0].Text();
}

TEST(GenLayoutWarnings, ThinSectorsInDegreesAreNotRadians) {
  std::vector<Unit> u = Quad();
  u[2].mount = 0;  // a fixed unit modelled as a thin sector: 0.5 deg, 1 deg, 0.1 deg (the minimum)
  for (double swing : {0.5, 1.0, 0.1, 1.2}) {
    u[2].swing = swing;
    EXPECT_TRUE(Of(Make(u), LayoutWarningKind::kRadians).empty()) << swing;
  }
  u[2].mount = 90;  // a tunnel thruster
  u[2].swing = 0.5;
  EXPECT_TRUE(Of(Make(u), LayoutWarningKind::kRadians).empty());
}

TEST(GenLayoutWarnings, LopsidedGridBoxAtTenX) {
  const std::vector<Unit> u = Quad(-1);
  const std::string rest = "  Y: {min: -1, max: 1, points: 5}\n  N: {min: -1, max: 1, points: 5}\n";
  EXPECT_TRUE(Of(Make(u, "grid:\n  X: {min: -0.125, max: 1.25, points: 5}\n" + rest), LayoutWarningKind::kLopsidedBox)
                  .empty());  // exactly 10x
  const auto w = Of(Make(u, "grid:\n  X: {min: -0.125, max: 1.26, points: 5}\n" + rest), LayoutWarningKind::kLopsidedBox);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].Text().find("grid.X = [-0.125, 1.26]"), std::string::npos) << w[0].Text();
}

TEST(GenLayoutWarnings, LopsidedAttainableBox) {
  // Every unit pushes ahead; the astern one has a thousandth of their thrust.
  std::vector<Unit> u = {{-1, -0.5, 0, 80, 8, 150}, {-1, 0.5, 0, 80, 8, 150}, {1, 0, 180, 80, 8, 150}};
  EXPECT_TRUE(Of(Make(u), LayoutWarningKind::kLopsidedBox).empty());
  u[2].max_thrust = 1.4;
  const auto w = Of(Make(u), LayoutWarningKind::kLopsidedBox);
  ASSERT_FALSE(w.empty());
  EXPECT_NE(w[0].Text().find("attainable X"), std::string::npos) << w[0].Text();
}

}  // namespace
}  // namespace thrustlut
