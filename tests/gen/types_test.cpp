// Thruster types of issue 20's convex stage (docs/allocation.md#thruster-types): the layout keys and
// their errors, the model's exact tunnel rows, and the MSS OSV tables through the runtime (C++ and
// C API): force exact where the status is ok, a tunnel's T~y exactly 0, every limit held.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "mss_osv_360.h"
#include "mss_osv.hpp"
#include "mss_osv_360.hpp"
#include "thrustlut/accuracy.hpp"
#include "thrustlut/allocation_model.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/runtime.h"
#include "thrustlut/table.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

constexpr std::uint64_t kSeed = 20261218;
/// Interpolated forces reproduce tau up to the round-off of an 8-corner blend and a 3 x 2n product,
/// relative to the box's extent per axis (docs/allocation.md#scales).
constexpr double kForceTolerance = 1e-12;
/// Limits and sectors hold to round-off: the blend of feasible nodes is feasible (convexity).
constexpr double kLimitTolerance = 1e-12;
constexpr long kSamples = 10000;
constexpr double kPi = 3.14159265358979323846;

const char* const kTunnelPair = R"(name: t
thrusters:
  - {name: bow, type: tunnel, x: 1, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 2)";
const char* const kRest = R"(}
  - {name: a, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1, max_thrust: 3}
  - {name: b, x: -1, y: -0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1, max_thrust: 3}
)";

std::string Tunnel(const std::string& extra) { return std::string(kTunnelPair) + extra + kRest; }

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseLayout(yaml, "t.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GenTypes, TunnelDefaults) {
  const Layout l = ParseLayout(Tunnel(""), "t.yaml");
  const Thruster& t = l.thrusters[0];
  EXPECT_EQ(t.type, ThrusterType::kTunnel);
  EXPECT_EQ(t.max_swing, 0.0);
  EXPECT_EQ(t.max_reverse_thrust, 2.0);
  EXPECT_EQ(t.reverse_efficiency, 1.0);
  EXPECT_EQ(l.null_dim(), 2 * 3 - 3 - 1);
  const Layout r = ParseLayout(Tunnel(", max_reverse_thrust: 1.5, reverse_efficiency: 0.6"), "t.yaml");
  EXPECT_EQ(r.thrusters[0].max_reverse_thrust, 1.5);
  EXPECT_EQ(r.thrusters[0].reverse_efficiency, 0.6);
  EXPECT_NE(LayoutSha256(l), LayoutSha256(r));  // the reverse values are hashed
}

TEST(GenTypes, Azimuth360IsAFullTurn) {
  const Layout l = ParseLayout(R"(name: t
thrusters:
  - {name: a, type: azimuth-360, x: 1, y: 0, mount_angle_deg: 0, thrust_coefficient: 1}
  - {name: b, type: azimuth, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
)", "t.yaml");
  EXPECT_EQ(l.thrusters[0].max_swing, kPi);
  EXPECT_EQ(l.thrusters[1].type, ThrusterType::kAzimuth);
  EXPECT_TRUE(l.typed());
}

TEST(GenTypes, AnAzimuthLayoutKeepsItsHash) {
  // Writing type: azimuth changes nothing: the same layout, the same hash.
  const char* plain = R"(name: t
thrusters:
  - {name: a, x: 1, y: 0, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
  - {name: b, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
)";
  const char* typed = R"(name: t
thrusters:
  - {name: a, type: azimuth, x: 1, y: 0, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
  - {name: b, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
)";
  EXPECT_FALSE(ParseLayout(typed, "t.yaml").typed());
  EXPECT_EQ(LayoutSha256(ParseLayout(plain, "t.yaml")), LayoutSha256(ParseLayout(typed, "t.yaml")));
}

TEST(GenTypes, BadKeysAreRefusedWithFileLineFieldValueRule) {
  struct Case {
    std::string yaml, expect;
  };
  const Case cases[] = {
      {std::string(kTunnelPair).replace(std::string(kTunnelPair).find("tunnel"), 6, "thruster") + kRest,
       "t.yaml:3: thrusters[0].type = 'thruster': must be one of azimuth, tunnel, azimuth-360"},
      {Tunnel(", max_swing_deg: 30"),
       "t.yaml:3: thrusters[0].max_swing_deg = 30: a tunnel does not swing (leave max_swing_deg out: its axis is the mount)"},
      {Tunnel(", max_reverse_thrust: 0"),
       "t.yaml:3: thrusters[0] (\"bow\").max_reverse_thrust = 0: must be finite and > 0"},
      {Tunnel(", max_reverse_thrust: -1"), "max_reverse_thrust = -1: must be finite and > 0"},
      {Tunnel(", reverse_efficiency: 0"), "reverse_efficiency = 0: must be finite and > 0"},
      {Tunnel(", swing_weight: 2"), "swing_weight = 2: a tunnel has no thrust across its mount"},
      {Tunnel(", forbidden_zones: [{from_deg: 10, to_deg: 20}]"),
       "thrusters[0].forbidden_zones: applies to types azimuth and azimuth-360 only"},
      {R"(name: t
thrusters:
  - {name: bow, type: tunnel, x: 1, y: 0, mount_angle_deg: 90, thrust_coefficient: 1}
  - {name: a, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
)",
       "thrusters[0] (\"bow\").max_thrust = (absent): type tunnel needs max_thrust"},
      {R"(name: t
thrusters:
  - {name: a, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 190, thrust_coefficient: 1}
  - {name: b, x: 1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
)",
       "t.yaml:3: thrusters[0] (\"a\").max_swing_deg = 190: must be in (0, 180] (beyond 90 the sector is not convex"},
      {R"(name: t
thrusters:
  - {name: a, type: azimuth-360, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 90, thrust_coefficient: 1}
  - {name: b, x: 1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
)",
       "thrusters[0].max_swing_deg = 90: an azimuth-360 turns freely"},
      {R"(name: t
thrusters:
  - {name: a, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1, reverse_efficiency: 0.5}
  - {name: b, x: 1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
)",
       "thrusters[0].reverse_efficiency = 0.5: applies to type tunnel only (this thruster is azimuth)"},
      {Tunnel("") + "objective: power\n", "thrusters[0] (\"bow\").type = tunnel: objective power supports type azimuth only"},
  };
  for (const Case& c : cases) {
    const std::string what = ErrorOf(c.yaml);
    EXPECT_FALSE(what.empty()) << c.yaml;
    EXPECT_NE(what.find(c.expect), std::string::npos) << what << "\nexpected: " << c.expect;
  }
}

TEST(GenTypes, TunnelRowsOfPAndV2AreExactlyZero) {
  const Layout l = LoadLayout(THRUSTLUT_LAYOUTS "/mss-osv.yaml");
  const AllocationModel model(l);
  EXPECT_EQ(model.null_dim(), 8 - 3 - 2);
  for (int i : {0, 1}) {
    EXPECT_TRUE(model.P().row(2 * i + 1).isZero(0.0));
    EXPECT_TRUE(model.V2().row(2 * i + 1).isZero(0.0));
  }
  // A~ V2 = 0, V2^T V2 = I, A~ P = I (the reduced SVD keeps the null space's properties).
  EXPECT_LT((model.A() * model.V2()).cwiseAbs().maxCoeff(), 1e-12 * model.A().cwiseAbs().maxCoeff());
  EXPECT_LT((model.V2().transpose() * model.V2() - Eigen::MatrixXd::Identity(3, 3)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((model.A() * model.P() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // The segment: rows 2i, 2i+1 are T~x <= 300 and -T~x <= 300.
  EXPECT_EQ(model.h()(0), 300.0);
  EXPECT_EQ(model.h()(1), 300.0);
}

struct Fixture {
  const char* name;
  const char* h5;
  const TableData* header;
};

const Fixture kFixtures[] = {
    {"mss-osv", MSS_OSV_H5, &tables::mss_osv::kTable},
    {"mss-osv-360", MSS_OSV_360_H5, &tables::mss_osv_360::kTable},
};

class Types : public ::testing::TestWithParam<Fixture> {
 protected:
  void SetUp() override {
    table_ = LoadTable(GetParam().h5);
    TableCheck check;
    view_ = TableView::Create(*GetParam().header, &check);
    ASSERT_TRUE(check.ok()) << check.field << ": " << ToString(check.error);
    ASSERT_TRUE(view_.has_tunnel());
  }
  Table table_;
  TableView view_;
};

TEST_P(Types, HeaderEqualsTheHdf5File) {
  const TableData& h = *GetParam().header;
  ASSERT_EQ(h.T_length, table_.T.size());
  for (size_t k = 0; k < h.T_length; ++k) ASSERT_EQ(h.T[k], table_.T[k]) << k;
  for (int i = 0; i < h.thrusters; ++i) {
    EXPECT_EQ(h.type[i], table_.type[static_cast<size_t>(i)]);
    EXPECT_EQ(h.max_reverse_thrust[i], table_.max_reverse_thrust[static_cast<size_t>(i)]);
    EXPECT_EQ(h.reverse_efficiency[i], table_.reverse_efficiency[static_cast<size_t>(i)]);
  }
}

TEST_P(Types, CheckPasses) {
  const CheckReport rep = CheckTable(table_, 200, kSeed);
  EXPECT_TRUE(rep.pass()) << rep.ToText();
  bool tunnel_item = false;
  for (const CheckItem& it : rep.items) tunnel_item = tunnel_item || it.name.find("tunnels: T~y exactly 0") == 0;
  EXPECT_TRUE(tunnel_item);
}

TEST_P(Types, TenThousandTauInsideAndBeyondCapacity) {
  std::cout << "seed " << kSeed << "\n";
  Allocator allocator(view_);
  Random rng(kSeed);
  const int n = view_.thrusters();
  const TableData& d = view_.data();
  long ok = 0, saturated = 0;
  double worst_force = 0.0, worst_excess = -1.0, worst_sector = -1.0;
  ThrusterCommand cmd[kMaxThrusters];
  for (long s = 0; s < kSamples; ++s) {
    // A direction in the box (the attainable set's bounding box) at a magnitude up to 1, or, for one
    // sample in four, up to 5x beyond.
    const double m = s % 4 == 0 ? 5.0 * rng.Uniform() : rng.Uniform();
    const double tau[3] = {m * rng.Uniform(view_.lower(0), view_.upper(0)),
                           m * rng.Uniform(view_.lower(1), view_.upper(1)),
                           m * rng.Uniform(view_.lower(2), view_.upper(2))};
    double produced[3];
    const AllocStatus st = allocator.Allocate(tau, cmd, produced);
    ASSERT_TRUE(st == AllocStatus::kOk || st == AllocStatus::kSaturated) << "seed " << kSeed << " sample " << s;
    double made[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) made[a] += d.A[a * 2 * n + 2 * i] * cmd[i].tx + d.A[a * 2 * n + 2 * i + 1] * cmd[i].ty;
    }
    if (st == AllocStatus::kOk) {
      ++ok;
      for (int a = 0; a < 3; ++a) {
        worst_force = std::fmax(worst_force, std::fabs(made[a] - tau[a]) * view_.inv_scale(a));
      }
    } else {
      ++saturated;
    }
    for (int i = 0; i < n; ++i) {
      const ThrusterCommand& c = cmd[i];
      if (view_.tunnel(i)) {
        ASSERT_EQ(c.ty, 0.0) << "seed " << kSeed << " sample " << s << " thruster " << i;
        ASSERT_FALSE(std::signbit(c.ty));
        ASSERT_EQ(c.theta, 0.0);
        ASSERT_EQ(c.azimuth, d.mount_angle[i]);
        ASSERT_EQ(c.thrust, c.tx);
        const double limit = c.tx < 0.0 ? d.max_reverse_thrust[i] : d.max_thrust[i];
        worst_excess = std::fmax(worst_excess, (std::fabs(c.tx) - limit) / limit);
        // n has the thrust's sign, and k e n|n| (e in reverse) gives the thrust back.
        const double k = c.tx < 0.0 ? d.thrust_coefficient[i] * d.reverse_efficiency[i] : d.thrust_coefficient[i];
        ASSERT_TRUE(c.speed == 0.0 || std::signbit(c.speed) == std::signbit(c.tx));
        ASSERT_NEAR(k * c.speed * std::fabs(c.speed), c.tx, kLimitTolerance * d.max_thrust[i]);
      } else {
        worst_excess = std::fmax(worst_excess, (c.thrust - d.max_thrust[i]) / d.max_thrust[i]);
        // The sector as its half-planes (atan2 of a round-off-sized force could be anything):
        // -sin(bar) tx + cos(bar) |ty| <= 0, relative to the unit's rating.
        if (d.max_swing[i] < kPi) {
          const double bar = d.max_swing[i];
          worst_sector = std::fmax(worst_sector, (-std::sin(bar) * c.tx + std::cos(bar) * std::fabs(c.ty)) / d.max_thrust[i]);
        }
      }
    }
  }
  std::cout << GetParam().name << ": " << ok << " ok, " << saturated << " saturated; worst force error " << worst_force
            << " of the box, worst limit excess " << worst_excess << ", worst sector excess " << worst_sector << " of T_max\n";
  EXPECT_GT(ok, kSamples / 4);
  EXPECT_GT(saturated, kSamples / 10);
  EXPECT_LE(worst_force, kForceTolerance);
  EXPECT_LE(worst_excess, kLimitTolerance);
  EXPECT_LE(worst_sector, kLimitTolerance);
}

INSTANTIATE_TEST_SUITE_P(Osv, Types, ::testing::ValuesIn(kFixtures),
                         [](const ::testing::TestParamInfo<Fixture>& param_info) {
                           std::string s = param_info.param.name;
                           for (char& ch : s) ch = ch == '-' ? '_' : ch;
                           return s;
                         });

TEST(RuntimeTypesC, TunnelCommandsThroughTheCApi) {
  const thrustlut_table t = thrustlut_mss_osv_360_table();
  const char* why = "";
  thrustlut_allocator alloc;
  ASSERT_EQ(thrustlut_allocator_init(&alloc, &t, -1.0, &why), 0) << why;
  thrustlut_command cmd[4];
  double produced[3];
  // A sway to port with a bow-to-port moment: the tunnels push to port (negative along their +y
  // mount), reversing.
  const double tau[3] = {0.0, -200.0, -4000.0};
  ASSERT_EQ(thrustlut_allocate(&alloc, tau, cmd, produced), THRUSTLUT_OK);
  for (int i : {0, 1}) {
    EXPECT_EQ(cmd[i].ty, 0.0);
    EXPECT_EQ(cmd[i].theta, 0.0);
    EXPECT_LT(cmd[i].thrust, 0.0);
    EXPECT_LT(cmd[i].speed, 0.0);
    EXPECT_EQ(cmd[i].thrust, cmd[i].tx);
    EXPECT_EQ(cmd[i].azimuth, t.mount_angle[i]);
  }
  EXPECT_NEAR(produced[1], -200.0, kForceTolerance * 1000.0);
  // The pseudoinverse: a tunnel's T~y is exactly 0 there too (P's row is zero).
  ASSERT_EQ(thrustlut_allocate_pinv(&alloc, tau, cmd), THRUSTLUT_OK);
  EXPECT_EQ(cmd[0].ty, 0.0);
  EXPECT_EQ(cmd[1].ty, 0.0);
  // A bad type code, a tunnel without its reverse arrays: refused by validation.
  thrustlut_table bad = t;
  signed char types[4] = {1, 1, 2, 7};
  bad.type = types;
  const char* field = "";
  const char* rule = "";
  EXPECT_NE(thrustlut_table_validate(&bad, &field, &rule, nullptr), 0);
  EXPECT_STREQ(field, "layout/type");
  bad = t;
  bad.max_reverse_thrust = nullptr;
  bad.max_reverse_thrust_length = 0;
  EXPECT_NE(thrustlut_table_validate(&bad, &field, &rule, nullptr), 0);
  EXPECT_STREQ(field, "layout/max_reverse_thrust");
  // Without the type array the tunnel's max_swing of 0 is refused (an old reader's view).
  bad = t;
  bad.type = nullptr;
  bad.type_length = 0;
  bad.max_reverse_thrust = nullptr;
  bad.max_reverse_thrust_length = 0;
  bad.reverse_efficiency = nullptr;
  bad.reverse_efficiency_length = 0;
  EXPECT_NE(thrustlut_table_validate(&bad, &field, &rule, nullptr), 0);
  EXPECT_STREQ(field, "layout/max_swing");
}

}  // namespace
}  // namespace thrustlut
