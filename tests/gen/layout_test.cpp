// Layout files (issue 2 §2): parsing, every validation rule and its message, the grid, the hash.
// The same broken layouts go through the CLI in cli_generate_test.cpp.
#include "thrustlut/layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "fixtures.hpp"
#include "test_util.hpp"
#include "thrustlut/table.hpp"

namespace thrustlut {
namespace {

constexpr double kHalfPi = 1.57079632679489661923;

class GenLayoutInvalid : public ::testing::TestWithParam<test::BadLayout> {};

TEST_P(GenLayoutInvalid, ParseLayoutThrowsWithFileLineFieldValueRule) {
  const test::BadLayout& b = GetParam();
  const std::string text = test::BadLayoutText(b);
  try {
    const Layout l = ParseLayout(text, "/somewhere/bad.yaml");
    FAIL() << "accepted:\n" << text;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("/somewhere/bad.yaml", 0), 0u) << "message must start with the file: " << what;
    for (const std::string& s : b.expect)
      EXPECT_NE(what.find(s), std::string::npos) << "want '" << s << "' in: " << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Rules, GenLayoutInvalid, ::testing::ValuesIn(test::BadLayouts()),
                         [](const auto& p) { return std::string(p.param.name); });

TEST(GenLayout, FixturesParseWithAnglesInRadians) {
  const Layout q = ParseLayout(test::kQuadYaml, "/a/b/quad.yaml");
  EXPECT_EQ(q.name, "test-quad");
  EXPECT_EQ(q.description, "four azimuth thrusters");
  EXPECT_EQ(q.source, "quad.yaml") << "file name without folder";
  ASSERT_EQ(q.thrusters.size(), 4u);
  EXPECT_EQ(q.thrusters[0].name, "aft-port");
  EXPECT_EQ(q.thrusters[0].x, -1.0);
  EXPECT_EQ(q.thrusters[0].y, -0.5);
  EXPECT_DOUBLE_EQ(q.thrusters[0].mount_angle, -135.0 * test::kPi / 180.0);
  EXPECT_DOUBLE_EQ(q.thrusters[0].max_swing, 75.0 * test::kPi / 180.0);
  EXPECT_EQ(q.thrusters[3].thrust_coefficient, 5.0);
  EXPECT_EQ(q.grid.X.points, 5);
  EXPECT_EQ(CppIdentifier(q.name), "test_quad");
}

TEST(GenLayout, DefaultsWhenGridAndDescriptionAreOmitted) {
  const Layout l = ParseLayout(test::kOnePointYaml, "p.yaml");
  EXPECT_EQ(l.description, "");
  for (const GridAxis* a : {&l.grid.X, &l.grid.Y, &l.grid.N}) {
    EXPECT_EQ(a->points, 33);
    EXPECT_EQ(a->min, -1.0);
    EXPECT_EQ(a->max, 1.0);
  }
}

TEST(GenLayout, BoundariesOfTheRangesAreAccepted) {
  // (-180, 180] includes 180; (0, 90] includes 90, exactly pi/2; points >= 2.
  const Layout l = ParseLayout(test::EditQuad(7, "    mount_angle_deg: 180"), "ok.yaml");
  EXPECT_EQ(l.thrusters[0].mount_angle, test::kPi);
  const Layout l2 = ParseLayout(test::EditQuad(8, "    max_swing_deg: 90"), "ok.yaml");
  EXPECT_EQ(l2.thrusters[0].max_swing, kHalfPi);
  EXPECT_NO_THROW(ParseLayout(test::EditQuad(7, "    mount_angle_deg: -179.999"), "ok.yaml"));
  EXPECT_NO_THROW(ParseLayout(test::EditQuad(8, "    max_swing_deg: 0.1"), "ok.yaml"));  // the thin-sector minimum
  EXPECT_THROW(ParseLayout(test::EditQuad(8, "    max_swing_deg: 0.0999"), "thin.yaml"), InputError);
  EXPECT_NO_THROW(ParseLayout(test::EditQuad(29, "  X: {min: -1e-3, max: 5.0, points: 2}"), "ok.yaml"));
  EXPECT_NO_THROW(ParseLayout(test::ManyThrusters(16), "ok.yaml"));
  EXPECT_NO_THROW(ParseLayout(test::ManyThrusters(2), "ok.yaml"));
}

TEST(GenLayout, ValidateLayoutChecksBuiltLayouts) {
  Layout l = test::ParseFixture(test::kQuad);
  l.source = "table.h5";
  EXPECT_NO_THROW(ValidateLayout(l));
  l.thrusters[1].max_swing = 4.0;  // rad, > pi
  try {
    ValidateLayout(l);
    FAIL() << "max_swing 2 rad accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("table.h5"), std::string::npos) << what;
    EXPECT_NE(what.find("thrusters[1] (\"aft-starboard\").max_swing_deg"), std::string::npos) << what;
    EXPECT_NE(what.find("(0, 180]"), std::string::npos) << what;
  }
  l = test::ParseFixture(test::kQuad);
  l.thrusters[2].x = std::nan("");
  EXPECT_THROW(ValidateLayout(l), InputError);
  l = test::ParseFixture(test::kQuad);
  l.grid.N.points = 1;
  EXPECT_THROW(ValidateLayout(l), InputError);
}

TEST(GenLayout, MissingFileNamesThePath) {
  try {
    LoadLayout("/nonexistent/folder/ship.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder/ship.yaml"), std::string::npos) << e.what();
  }
}

TEST(GenLayout, GridAxisEndsExactlyAndContainsZero) {
  for (int points : {2, 3, 4, 7, 33, 1025}) {
    GridAxis a;
    a.min = -1.3;
    a.max = 0.7;
    a.points = points;
    const std::vector<double> v = a.Values();
    ASSERT_EQ(v.size(), static_cast<size_t>(points));
    EXPECT_EQ(v.front(), -1.3);
    EXPECT_EQ(v.back(), 0.7);
    for (size_t i = 1; i < v.size(); ++i) EXPECT_LT(v[i - 1], v[i]) << "points " << points << " at " << i;
  }
  GridAxis s;  // symmetric, odd: tau = 0 is a node, exactly
  s.points = 33;
  const std::vector<double> v = s.Values();
  EXPECT_EQ(v[16], 0.0);
}

TEST(GenLayout, HashIgnoresFormattingNameAndGridButNotThrusters) {
  const Layout block = ParseLayout(test::kQuadYaml, "a.yaml");
  // The same thrusters in flow style, another name, description and grid.
  const Layout flow = ParseLayout(R"(name: other-name
thrusters:
  - {name: aft-port, x: -1, y: -0.50, mount_angle_deg: -135.0, max_swing_deg: 75, thrust_coefficient: 8.0}
  - {name: aft-starboard, x: -1.0, y: 5e-1, mount_angle_deg: 135, max_swing_deg: 75, thrust_coefficient: 8}
  - {name: bow-port, x: 1.0, y: -0.4, mount_angle_deg: -45, max_swing_deg: 75, thrust_coefficient: 5}
  - {name: bow-starboard, x: 1.0, y: 0.4, mount_angle_deg: 45, max_swing_deg: 75, thrust_coefficient: 5}
grid:
  X: {min: -3, max: 2, points: 9}
)",
                                  "b.yaml");
  const std::string h = LayoutSha256(block);
  EXPECT_EQ(h.size(), 64u);
  EXPECT_EQ(h.find_first_not_of("0123456789abcdef"), std::string::npos) << h;
  EXPECT_EQ(LayoutSha256(flow), h);
  Layout moved = block;
  moved.thrusters[2].x = std::nextafter(moved.thrusters[2].x, 2.0);  // one ulp
  EXPECT_NE(LayoutSha256(moved), h);
  Layout renamed = block;
  renamed.thrusters[0].name = "aft-port2";
  EXPECT_NE(LayoutSha256(renamed), h);
  Layout swapped = block;
  std::swap(swapped.thrusters[0], swapped.thrusters[1]);
  EXPECT_NE(LayoutSha256(swapped), h) << "thruster order is part of the layout";
}

}  // namespace
}  // namespace thrustlut

namespace thrustlut {
namespace {

void PutU32(std::string* s, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) s->push_back(static_cast<char>((v >> (8 * b)) & 0xffu));
}
void PutF64(std::string* s, double v) {
  std::uint64_t u = 0;
  std::memcpy(&u, &v, 8);
  for (int b = 0; b < 8; ++b) s->push_back(static_cast<char>((u >> (8 * b)) & 0xffu));
}

TEST(GenLayout, HashIsSha256OfTheDocumentedCanonicalBytes) {
  // The canonical form of table.hpp: "thrustlut-layout-v1\0", u32 n, per thruster u32 length +
  // name, x, y, mount_angle, max_swing, thrust_coefficient as f64, little-endian. Hashed here by
  // coreutils' sha256sum, not by the library the generator uses.
  // Format v2 adds max_thrust and idle_thrust per thruster, then u32 polygon_chords and u32
  // saturation policy, under the domain string "thrustlut-layout-v2".
  for (int version : {1, 2}) {
    Layout l = test::ParseFixture(test::kPaper);
    l.thrusters[1].max_thrust = 0.75;
    l.thrusters[2].idle_thrust = 0.01;
    l.saturation = SaturationPolicy::kYawFirst;
    std::string bytes(version == 1 ? "thrustlut-layout-v1" : "thrustlut-layout-v2", 19);
    bytes.push_back('\0');
    PutU32(&bytes, static_cast<std::uint32_t>(l.thrusters.size()));
    for (const Thruster& t : l.thrusters) {
      PutU32(&bytes, static_cast<std::uint32_t>(t.name.size()));
      bytes += t.name;
      for (double v : {t.x, t.y, t.mount_angle, t.max_swing, t.thrust_coefficient}) PutF64(&bytes, v);
      if (version == 2) {
        PutF64(&bytes, t.max_thrust);
        PutF64(&bytes, t.idle_thrust);
      }
    }
    if (version == 2) {
      PutU32(&bytes, static_cast<std::uint32_t>(l.polygon_chords));
      PutU32(&bytes, 1u);
    }
    test::TempDir dir;
    test::WriteFile(dir / "canonical.bin", bytes);
    const test::CommandResult r = test::Run("sha256sum " + test::Q(dir / "canonical.bin"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.substr(0, 64), version == 1 ? LayoutSha256V1(l) : LayoutSha256(l)) << "version " << version;
  }
  // A v1 hash never matches a v2 layout, even without limits.
  const Layout plain = test::ParseFixture(test::kPaper);
  EXPECT_NE(LayoutSha256V1(plain), LayoutSha256(plain));
}

}  // namespace
}  // namespace thrustlut

namespace thrustlut {
namespace {

// Found by the layout fuzzer (tests/fuzz/corpus/layout/regression-complex-key*): a complex key made
// yaml-cpp's string conversion throw past the parser (std::terminate in the fuzzer, exit 1 with an
// unrelated message in the CLI). It is an InputError naming the place now.
TEST(GenLayout, ComplexKeysAreRefusedWithAMessage) {
  const std::string texts[] = {std::string("? An exabowe \x05s:"), "? [a, b]\n: 1\n", "name: x\n? {a: 1}\n: 2\n",
                               "name: x\nthrusters:\n  - ? [x]\n    : 1\n"};
  for (const std::string& text : texts) {
    try {
      ParseLayout(text, "bad.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("bad.yaml", 0), 0u) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what() << " for " << text;
    }
  }
}

// Found by the layout fuzzer (tests/fuzz/corpus/layout/regression-axis-end-snapped): the "tau = 0
// exactly on the grid" rounding snapped an axis end to 0 when it was tiny against the span (max 1 on
// an axis from -1.3e14), so the axis no longer ended at max and no longer held 0 strictly inside.
// The ends are min and max exactly now, and the nodes strictly increasing.
TEST(GenLayout, AxisEndsAreExactWhateverTheSpan) {
  for (const double min : {-133333333333333.0, -1e300, -1.0}) {
    for (const double max : {1.0, 1e-300, 5e-15}) {
      GridAxis axis;
      axis.min = min;
      axis.max = max;
      axis.points = 33;
      const std::vector<double> v = axis.Values();
      ASSERT_EQ(v.size(), 33u);
      EXPECT_EQ(v.front(), min);
      EXPECT_EQ(v.back(), max) << min << " .. " << max;
      for (size_t i = 1; i < v.size(); ++i) EXPECT_GT(v[i], v[i - 1]) << min << " .. " << max << " at " << i;
    }
  }
}

}  // namespace
}  // namespace thrustlut
