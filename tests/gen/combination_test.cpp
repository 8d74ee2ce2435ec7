// Non-convex allowed sets (issue 20, docs/allocation.md#combinations): pieces that cover exactly the
// allowed arcs, the layout keys' errors, the combination set's file (round trip, same bytes,
// tampering refused), the runtime's choice and hysteresis, and the refit MSS OSV's acceptance:
// force exact where ok, never inside a zone, tunnels' T~y exactly 0, limits held, sub-optimality
// against the enumerated exact optimum, in kN and scaled by 1e-3 and 1e5.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "thrustlut/codegen.hpp"
#include "mss_osv_refit.hpp"
#include "mss_osv_refit.h"  // the same set as a C99 header, for the C API
#include "thrustlut/accuracy.hpp"
#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/pieces.hpp"
#include "thrustlut/saturation.hpp"
#include "thrustlut/set_check.hpp"
#include "thrustlut/table_io.hpp"
#include "thrustlut/table_set_builder.hpp"

namespace thrustlut {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kSeed = 20261218;
/// Directions may leave the allowed arcs by round-off only (the runtime clamps into the piece).
constexpr double kAngleTolerance = 1e-9;
/// Force exact where ok: per-axis relative to the grid box, an 8-corner blend's round-off.
constexpr double kForceTolerance = 1e-12;
/// Thrust limits hold to round-off (the blend of feasible nodes is feasible).
constexpr double kLimitTolerance = 1e-12;

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseLayout(yaml, "z.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string TempPath(const std::string& name) {
  return testing::TempDir() + "/combination_" + name + "_" + std::to_string(::getpid()) + ".h5";
}

// A three-unit layout with a wide sector and a zone, small enough to build in a second.
const char* const kSmall = R"(name: small
thrusters:
  - {name: aft-stbd, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 135, thrust_coefficient: 1, max_thrust: 2}
  - {name: aft-port, x: -1, y: -0.5, mount_angle_deg: 0, max_swing_deg: 75, thrust_coefficient: 1, max_thrust: 2}
  - {name: bow, type: azimuth-360, x: 1, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, max_thrust: 1.5,
     forbidden_zones: [{from_deg: 160, to_deg: -160}]}
grid:
  X: {points: 7}
  Y: {points: 7}
  N: {points: 7}
)";

BuildOptions Quiet() {
  BuildOptions o;
  o.jobs = 1;
  return o;
}

TEST(Combinations, PiecesCoverExactlyTheAllowedArcs) {
  struct Case {
    const char* what;
    Thruster t;
  };
  std::vector<Case> cases;
  Thruster a;
  a.type = ThrusterType::kAzimuth360;
  a.max_swing = kPi;
  a.forbidden_zones = {{DegToRad(72.5), DegToRad(107.5)}};
  cases.push_back({"360 with one zone", a});
  Thruster b;
  b.mount_angle = DegToRad(90);
  b.max_swing = DegToRad(120);
  b.forbidden_zones = {{DegToRad(170), DegToRad(-170)}};
  cases.push_back({"120-deg swing with a zone astern", b});
  Thruster c;
  c.max_swing = DegToRad(180);
  cases.push_back({"swing 180, no zone", c});
  Thruster d;
  d.type = ThrusterType::kAzimuth360;
  d.max_swing = kPi;
  d.forbidden_zones = {{DegToRad(60), DegToRad(120)}, {DegToRad(-120), DegToRad(-60)}};
  cases.push_back({"SIMosv's two opposite 120-deg sectors", d});
  for (const Case& k : cases) {
    const std::vector<Piece> pieces = Pieces(k.t);
    ASSERT_FALSE(pieces.empty()) << k.what;
    for (const Piece& p : pieces) {
      EXPECT_TRUE(p.half_width <= kPi / 2 || p.half_width == kPi) << k.what;
    }
    for (int q = 0; q < 36000; ++q) {
      const double angle = -kPi + 2 * kPi * (q + 0.5) / 36000;
      bool in_piece = false;
      for (const Piece& p : pieces) {
        in_piece = in_piece || std::fabs(WrapAngle(angle - p.centre)) <= p.half_width + 1e-12;
      }
      // Covered: every allowed direction is in a piece; exact: every piece direction is allowed.
      EXPECT_EQ(in_piece, DirectionAllowed(k.t, angle, 1e-12)) << k.what << " at " << RadToDeg(angle) << " deg";
      if (in_piece != DirectionAllowed(k.t, angle, 1e-12)) break;
    }
  }
  EXPECT_EQ(Pieces(a).size(), 2u);  // a 325-deg arc: two half-planes
  EXPECT_EQ(Pieces(d).size(), 2u);  // two 120-deg arcs
  EXPECT_EQ(Pieces(c).size(), 1u);  // the whole plane
  EXPECT_EQ(Pieces(c)[0].half_width, kPi);
}

TEST(Combinations, LayoutKeysAreValidated) {
  const std::string head = "name: z\nthrusters:\n";
  const std::string rest =
      "  - {name: b, x: 1, y: 0, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}\n"
      "  - {name: c, x: -1, y: 0.5, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}\n";
  auto with = [&](const std::string& unit) { return head + "  - " + unit + "\n" + rest; };
  const struct {
    std::string yaml;
    std::string expected;
  } bad[] = {
      {with("{name: a, type: azimuth-360, x: 0, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, forbidden_zones: "
            "[{from_deg: 10, to_deg: 40}, {from_deg: 30, to_deg: 50}]}"),
       "z.yaml:3: thrusters[0] (\"a\").forbidden_zones[1] = {from_deg: 30, to_deg: 50}: overlaps forbidden_zones[0]"},
      {with("{name: a, x: 0, y: 0, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 1, forbidden_zones: "
            "[{from_deg: -40, to_deg: 40}]}"),
       "forbidden_zones = 1 zones: leave no direction to thrust along"},
      {with("{name: a, type: tunnel, x: 0, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 1, "
            "forbidden_zones: [{from_deg: 10, to_deg: 20}]}"),
       "forbidden_zones: applies to types azimuth and azimuth-360 only"},
      {with("{name: a, type: azimuth-360, x: 0, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, forbidden_zones: "
            "[{from_deg: 10, to_deg: 10}]}"),
       "forbidden_zones[0] = {from_deg: 10, to_deg: 10}: from_deg and to_deg must be different directions"},
      {with("{name: a, type: azimuth-360, x: 0, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, forbidden_zones: "
            "[{from_deg: 10}]}"),
       "forbidden_zones[0].to_deg: missing required key"},
      {with("{name: a, type: azimuth-360, x: 0, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, forbidden_zones: "
            "[{from_deg: 10, to_deg: 20}, {from_deg: 20.05, to_deg: 9.9}]}"),
       "leave an allowed arc of 0.100 deg from 9.900 deg, below 0.2 (a sliver the exact solver cannot certify"},
      {with("{name: a, x: 0, y: 0, mount_angle_deg: 0, max_swing_deg: 181, thrust_coefficient: 1}"),
       "max_swing_deg = 181: must be in (0, 180]"},
      {with("{name: a, x: 0, y: 0, mount_angle_deg: 0, max_swing_deg: 120, thrust_coefficient: 1, swing_weight: 2}"),
       "swing_weight = 2: must be 1 on a unit with a non-convex allowed set"},
      {head + "  - {name: a, x: 0, y: 0, mount_angle_deg: 0, max_swing_deg: 120, thrust_coefficient: 1}\n" + rest +
           "objective: power\n",
       "objective power is not supported with a non-convex allowed set"},
  };
  for (const auto& b : bad) {
    const std::string what = ErrorOf(b.yaml);
    EXPECT_NE(what.find(b.expected), std::string::npos) << "got: " << what << "\nexpected: " << b.expected;
  }
  // Seven units of two pieces each: 128 combinations, above the 64 a layout may have.
  std::string many = "name: z\nthrusters:\n";
  for (int i = 0; i < 7; ++i) {
    many += "  - {name: u" + std::to_string(i) + ", x: " + std::to_string(i) +
            ", y: 1, mount_angle_deg: 0, max_swing_deg: 120, thrust_coefficient: 1}\n";
  }
  EXPECT_NE(ErrorOf(many).find("128 combinations of convex pieces: must be at most 64"), std::string::npos)
      << ErrorOf(many);
  // Accepted: a zone wrapping through 180, a swing of exactly 180, the committed refit.
  EXPECT_EQ(ErrorOf(with("{name: a, x: 0, y: 0, mount_angle_deg: 0, max_swing_deg: 180, thrust_coefficient: 1, "
                         "forbidden_zones: [{from_deg: 170, to_deg: -170}]}")),
            "");
  const Layout refit = LoadLayout(std::string(THRUSTLUT_LAYOUTS) + "/mss-osv-refit.yaml");
  EXPECT_TRUE(refit.pieced());
  EXPECT_EQ(CombinationCount(refit), 4);
}

TEST(Combinations, TodaysLayoutsAreUntouched) {
  // Every committed layout but the refit and mss-osv-simosv is convex: one combination, the layout itself.
  for (const char* name : {"kajiwara2009", "quad-azimuth", "hexa-drillship-limited", "mss-osv", "mss-osv-360",
                           "kajiwara2009-limited-capacity", "construction-vessel-10-kn"}) {
    const Layout l = LoadLayout(std::string(THRUSTLUT_LAYOUTS) + "/" + name + ".yaml");
    EXPECT_FALSE(l.pieced()) << name;
    ASSERT_EQ(EnumerateCombinations(l).size(), 1u) << name;
    EXPECT_EQ(LayoutSha256(CombinationLayout(l, EnumerateCombinations(l)[0])), LayoutSha256(l)) << name;
  }
}

// The refit OSV: seeded demands inside and beyond capacity, through the generated header's set.
void ExpectAcceptance(const TableSet& set, const TableSetData& data, long samples, const std::string& what) {
  CombinationAllocator alloc(data);
  ASSERT_TRUE(alloc.ready()) << what;
  const TableView& v0 = alloc.table_allocator(0).view();
  const Table& t0 = set.tables.front();
  Random rng(kSeed);
  long ok = 0, saturated = 0;
  ThrusterCommand cmd[kMaxThrusters];
  for (long q = 0; q < samples; ++q) {
    const double m = rng.Uniform(0.0, 2.0);  // up to twice the attainable box
    const double tau[3] = {m * rng.Uniform(t0.axis_x.front(), t0.axis_x.back()),
                           m * rng.Uniform(t0.axis_y.front(), t0.axis_y.back()),
                           m * rng.Uniform(t0.axis_n.front(), t0.axis_n.back())};
    double produced[3];
    const AllocStatus st = alloc.Allocate(tau, cmd, produced);
    ASSERT_TRUE(st == AllocStatus::kOk || st == AllocStatus::kSaturated) << what << ": " << ToString(st);
    if (st == AllocStatus::kOk) {
      ++ok;
      for (int a = 0; a < 3; ++a) {
        ASSERT_LE(std::fabs(produced[a] - tau[a]) * v0.inv_scale(a), kForceTolerance) << what << " axis " << a;
      }
    } else {
      ++saturated;
    }
    for (int i = 0; i < set.thrusters(); ++i) {
      const Thruster& own = set.layout.thrusters[static_cast<size_t>(i)];
      if (own.fixed_axis()) {
        ASSERT_EQ(cmd[i].ty, 0.0) << what;
        const double limit = cmd[i].thrust < 0.0 ? own.max_reverse_thrust : own.max_thrust;
        ASSERT_LE(std::fabs(cmd[i].thrust), limit * (1.0 + kLimitTolerance)) << what;
        continue;
      }
      ASSERT_LE(cmd[i].thrust, own.max_thrust * (1.0 + kLimitTolerance)) << what << " " << own.name;
      if (cmd[i].thrust > 0.0 && !cmd[i].held) {
        const double direction = own.mount_angle + std::atan2(cmd[i].ty, cmd[i].tx);
        ASSERT_TRUE(DirectionAllowed(own, direction, kAngleTolerance))
            << what << ": " << own.name << " thrusts along " << RadToDeg(direction) << " deg, inside its zone";
        ASSERT_NEAR(WrapAngle(own.mount_angle + cmd[i].theta - cmd[i].azimuth), 0.0, 1e-12) << what;
      }
    }
  }
  // Both sides of capacity were sampled.
  EXPECT_GT(ok, samples / 20) << what;
  EXPECT_GT(saturated, samples / 20) << what;
}

TEST(Combinations, RefitOsvAcceptance) {
  const TableSet set = LoadTableSet(MSS_OSV_REFIT_H5);
  EXPECT_EQ(set.tables.size(), 4u);
  EXPECT_EQ(set.enumerated, 4);
  ExpectAcceptance(set, tables::mss_osv_refit::kSet, 10000, "header");
  const std::unique_ptr<TableSetRuntime> runtime = set.Runtime();
  ExpectAcceptance(set, runtime->data, 2000, "HDF5");
  // The header and the file give the same commands, bit for bit.
  CombinationAllocator from_header(tables::mss_osv_refit::kSet), from_file(runtime->data);
  Random rng(kSeed + 1);
  for (int q = 0; q < 2000; ++q) {
    const double tau[3] = {rng.Uniform(-1500, 1500), rng.Uniform(-2000, 2000), rng.Uniform(-8e4, 8e4)};
    ThrusterCommand a[kMaxThrusters], b[kMaxThrusters];
    ASSERT_EQ(from_header.Allocate(tau, a), from_file.Allocate(tau, b));
    ASSERT_EQ(from_header.combination(), from_file.combination());
    for (int i = 0; i < 4; ++i) {
      ASSERT_EQ(a[i].tx, b[i].tx);
      ASSERT_EQ(a[i].theta, b[i].theta);
    }
  }
  // Every certificate of every table, and the set's items, hold.
  SetCheckOptions o;
  o.samples = 5000;
  o.table_samples = 50;
  SetCheckReport r = CheckTableSet(set, o);
  MeasureSetOptimality(set, {0.3, 0.1, 0.01}, 300, kSeed, 0.05, &r);
  EXPECT_TRUE(r.pass()) << r.ToText();
  for (const SetMagnitudeRow& row : r.by_magnitude) {
    // Stateless: the per-table interpolation error only (measured 1.4e-5 mean, 5e-4 worst).
    EXPECT_LT(row.mean, 1e-3) << row.magnitude;
    EXPECT_LT(row.max, 1e-2) << row.magnitude;
    // With hysteresis h the objective is at most 1/(1-h) of the stateless choice's.
    EXPECT_LE(row.bound_excess, 1e-12) << row.magnitude;
    EXPECT_LE(row.hysteresis_max, (1.0 + row.max) / (1.0 - 0.05) - 1.0 + 1e-9) << row.magnitude;
    EXPECT_GT(row.samples, 250) << row.magnitude;
  }
}

// The C API (thrustlut_combination_allocator_*) over the generated C header's set gives the C++
// allocator's commands and choices, bit for bit; the C header is the loaded set's, byte for byte.
TEST(Combinations, CApiOverTheCHeaderMatchesTheCppAllocator) {
  TableSet set = LoadTableSet(MSS_OSV_REFIT_H5);
  set.layout.source = "mss-osv-refit.yaml";  // the banner names the layout file the build used
  const std::string h5 = MSS_OSV_REFIT_H5;
  EXPECT_TRUE(GenerateCSetHeader(set) == test::ReadFile(h5.substr(0, h5.size() - 3) + ".h")) << "C header differs";
  thrustlut_table tables[THRUSTLUT_TABLE_SET_MSS_OSV_REFIT_COMBINATIONS];
  const thrustlut_table_set cset = thrustlut_mss_osv_refit_table_set(tables);
  thrustlut_combination_allocator c;
  const char* why = nullptr;
  ASSERT_EQ(thrustlut_combination_allocator_init(&c, &cset, -1.0, -1.0, &why), 0) << why;
  EXPECT_EQ(thrustlut_combination(&c), -1);
  CombinationAllocator cpp(tables::mss_osv_refit::kSet);
  Random rng(kSeed + 7);
  ThrusterCommand want[kMaxThrusters];
  thrustlut_command got[THRUSTLUT_MAX_THRUSTERS];
  for (int q = 0; q < 2000; ++q) {
    const double tau[3] = {rng.Uniform(-1500, 1500), rng.Uniform(-2000, 2000), rng.Uniform(-8e4, 8e4)};
    double pc[3], pcpp[3];
    ASSERT_EQ(static_cast<int>(thrustlut_allocate_combination(&c, tau, got, pc)),
              static_cast<int>(cpp.Allocate(tau, want, pcpp)));
    ASSERT_EQ(thrustlut_combination(&c), cpp.combination());
    for (int i = 0; i < 4; ++i) {
      ASSERT_EQ(got[i].tx, want[i].tx);
      ASSERT_EQ(got[i].ty, want[i].ty);
      ASSERT_EQ(got[i].azimuth, want[i].azimuth);
    }
    for (int a = 0; a < 3; ++a) ASSERT_EQ(pc[a], pcpp[a]);
  }
  EXPECT_EQ(thrustlut_combination_switches(&c), cpp.switches());
  EXPECT_GT(cpp.switches(), 0);
  // Bad input is refused with a reason: a hysteresis beyond 0.5, an empty set.
  EXPECT_NE(thrustlut_combination_allocator_init(&c, &cset, -1.0, 0.7, &why), 0);
  EXPECT_STREQ(why, "hysteresis must be in [0, 0.5]");
  EXPECT_EQ(thrustlut_combination(&c), -1);
  thrustlut_table_set empty = cset;
  empty.count = 0;
  EXPECT_NE(thrustlut_combination_allocator_init(&c, &empty, -1.0, -1.0, &why), 0);
  EXPECT_STREQ(why, ToString(SetError::kCount));
  thrustlut_table_set swapped = cset;
  const signed char bad_pieces[16] = {-1};
  swapped.combination = bad_pieces;
  EXPECT_NE(thrustlut_combination_allocator_init(&c, &swapped, -1.0, -1.0, &why), 0);
}

// thrustlut attainable on the refit's set: every boundary point (the attainability LP over the
// layout's pieces) is on the boundary of the union of its combinations' convex sets, by the
// generator's exact test of each: 0.1 % inside some combination attains it, 0.1 % beyond none does.
// (The refit keeps all 4 of its 4 combinations, so the union is the layout's attainable set.)
TEST(Combinations, AttainableSlicesOfTheSetLieOnTheUnionsBoundary) {
  test::TempDir dir;
  const test::CommandResult r = test::Run(test::Q(test::Exe()) + " attainable " + test::Q(MSS_OSV_REFIT_H5) +
                                          " --directions 24 -o " + test::Q(dir / "a.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const TableSet set = LoadTableSet(MSS_OSV_REFIT_H5);
  ASSERT_EQ(static_cast<long>(set.tables.size()), set.enumerated);
  std::vector<AllocationModel> models;
  for (const Table& t : set.tables) models.emplace_back(t.layout);
  auto attained = [&](const Eigen::Vector3d& tau) {
    for (const AllocationModel& m : models) {
      if (Saturate(m, tau, SaturationPolicy::kDirection).attainable) return true;
    }
    return false;
  };
  const auto rows = test::CsvRows(test::ReadFile(dir / "a.csv"));
  int points = 0;
  for (size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), 6u) << k;
    if (rows[k][0] == "box") continue;
    const Eigen::Vector3d p(std::stod(rows[k][3]), std::stod(rows[k][4]), std::stod(rows[k][5]));
    if (p.norm() == 0.0) continue;
    EXPECT_TRUE(attained(0.999 * p)) << p.transpose();
    EXPECT_FALSE(attained(1.001 * p)) << p.transpose();
    ++points;
  }
  EXPECT_GT(points, 2 * 24);
}

// The same vessel in other units: forces x s, moments x s (positions unchanged), k x s.
Layout ScaledRefit(double s) {
  Layout l = LoadLayout(std::string(THRUSTLUT_LAYOUTS) + "/mss-osv-refit.yaml");
  for (Thruster& t : l.thrusters) {
    t.max_thrust *= s;
    if (t.fixed_axis()) t.max_reverse_thrust *= s;
    t.thrust_coefficient *= s;
  }
  return l;
}

TEST(Combinations, ScaledUnitsGiveTheSameGuarantees) {
  for (double s : {1e-3, 1e5}) {
    const TableSet set = BuildTableSet(ScaledRefit(s), Quiet(), nullptr);
    EXPECT_EQ(set.tables.size(), 4u) << s;
    const std::unique_ptr<TableSetRuntime> runtime = set.Runtime();
    ExpectAcceptance(set, runtime->data, 3000, "scaled by " + std::to_string(s));
    SetCheckOptions o;
    o.samples = 3000;
    o.table_samples = 20;
    const SetCheckReport r = CheckTableSet(set, o);
    EXPECT_TRUE(r.pass()) << s << "\n" << r.ToText();
  }
}

// SIMosv.m's reversible +-60 deg stern azimuths (tables/layouts/mss-osv-simosv.yaml): two opposite
// 120-deg sectors per unit, 4 combinations. The layout's grid is a 25^3 box (shells do not apply:
// with both units ahead the set cannot push astern); here a 9^3 box, for time. Every certificate of
// every table, the acceptance (force exact where ok, no command in a gap, limits held), and astern
// thrust, which the published forward-only layout cannot give.
TEST(Combinations, SimOsvReversibleSectorsAsPublished) {
  Layout l = LoadLayout(std::string(THRUSTLUT_LAYOUTS) + "/mss-osv-simosv.yaml");
  ASSERT_TRUE(l.pieced());
  ASSERT_EQ(CombinationCount(l), 4);
  for (GridAxis* a : {&l.grid.X, &l.grid.Y, &l.grid.N}) a->points = 9;
  const TableSet set = BuildTableSet(l, Quiet(), nullptr);
  ASSERT_EQ(set.tables.size(), 4u);
  const std::unique_ptr<TableSetRuntime> runtime = set.Runtime();
  ExpectAcceptance(set, runtime->data, 3000, "SIMosv reversible");
  SetCheckOptions o;
  o.samples = 3000;
  o.table_samples = 20;
  const SetCheckReport r = CheckTableSet(set, o);
  EXPECT_TRUE(r.pass()) << r.ToText();
  // Astern: -400 kN surge is attainable (both stern units reversed), exactly, and each stern unit
  // thrusts within its reversed sector [120, 240] deg.
  CombinationAllocator alloc(runtime->data);
  const double tau[3] = {-400.0, 0.0, 0.0};
  ThrusterCommand cmd[kMaxThrusters];
  double produced[3];
  ASSERT_EQ(alloc.Allocate(tau, cmd, produced), AllocStatus::kOk);
  EXPECT_NEAR(produced[0], -400.0, 1e-9 * 400.0);
  for (int i = 2; i < 4; ++i) {
    const double direction = std::atan2(cmd[i].ty, cmd[i].tx);  // mount angle 0
    EXPECT_GT(std::fabs(direction), 2.0 * kPi / 3.0 - 1e-9) << set.layout.thrusters[static_cast<size_t>(i)].name;
  }
}

// Finds, by a seeded random walk of small steps inside capacity, two nearby demands whose stateless
// best combinations differ (where noise would make the choice flip).
bool FindSwitch(const TableSetData& data, double lo[3], double hi[3]) {
  CombinationOptions o;
  o.hysteresis = 0.0;
  CombinationAllocator alloc(data, o);
  const TableData& d = data.tables[0];
  const double box[3] = {d.axis_x[1] - d.axis_x[0], d.axis_y[1] - d.axis_y[0], d.axis_n[1] - d.axis_n[0]};
  Random rng(kSeed + 3);
  ThrusterCommand cmd[kMaxThrusters];
  double tau[3] = {0.1 * box[0], 0.1 * box[1], 0.05 * box[2]};
  if (alloc.Allocate(tau, cmd) != AllocStatus::kOk) return false;
  int last = alloc.combination();
  for (int q = 0; q < 200000; ++q) {
    double next[3];
    for (int a = 0; a < 3; ++a) next[a] = tau[a] + 0.002 * box[a] * rng.Uniform(-1.0, 1.0);
    if (alloc.Allocate(next, cmd) != AllocStatus::kOk) continue;  // stay inside capacity
    if (alloc.combination() != last) {
      for (int a = 0; a < 3; ++a) lo[a] = tau[a], hi[a] = next[a];
      return true;
    }
    for (int a = 0; a < 3; ++a) tau[a] = next[a];
    last = alloc.combination();
  }
  return false;
}

TEST(Combinations, HysteresisStopsChatterAcrossAZone) {
  const TableSetData& data = tables::mss_osv_refit::kSet;
  double lo[3], hi[3];
  ASSERT_TRUE(FindSwitch(data, lo, hi));
  // Noise around the switching point: the stateless best flips, the hysteresis holds.
  long switches[2] = {0, 0};
  for (int h = 0; h < 2; ++h) {
    CombinationOptions o;
    o.hysteresis = h == 0 ? 0.0 : 0.05;
    CombinationAllocator alloc(data, o);
    Random rng(kSeed);
    ThrusterCommand cmd[kMaxThrusters];
    long counted = 0;
    for (int q = 0; q < 1000; ++q) {
      const double f = rng.Uniform(0.0, 1.0);
      const double tau[3] = {lo[0] + f * (hi[0] - lo[0]), lo[1] + f * (hi[1] - lo[1]), lo[2] + f * (hi[2] - lo[2])};
      const long before = alloc.switches();
      ASSERT_EQ(alloc.Allocate(tau, cmd), AllocStatus::kOk);
      counted += alloc.switched() ? 1 : 0;
      ASSERT_EQ(alloc.switches() - before, alloc.switched() ? 1 : 0);
      ASSERT_GE(alloc.combination(), 0);
      ASSERT_LT(alloc.combination(), alloc.combinations());
    }
    EXPECT_EQ(counted, alloc.switches());
    switches[h] = alloc.switches();
  }
  EXPECT_GE(switches[0], 100) << "the stateless best should flip with the noise";
  EXPECT_LE(switches[1], 1) << "the hysteresis should hold one combination";
}

TEST(Combinations, NoHysteresisIsStateless) {
  const TableSetData& data = tables::mss_osv_refit::kSet;
  CombinationOptions o;
  o.hysteresis = 0.0;
  CombinationAllocator series(data, o);
  Random rng(kSeed + 2);
  for (int q = 0; q < 2000; ++q) {
    const double tau[3] = {rng.Uniform(-1200, 1200), rng.Uniform(-1800, 1800), rng.Uniform(-7e4, 7e4)};
    CombinationAllocator fresh(data, o);
    ThrusterCommand a[kMaxThrusters], b[kMaxThrusters];
    ASSERT_EQ(series.Allocate(tau, a), fresh.Allocate(tau, b));
    ASSERT_EQ(series.combination(), fresh.combination());
    for (int i = 0; i < 4; ++i) ASSERT_EQ(a[i].tx, b[i].tx);
  }
}

TEST(Combinations, SetFileRoundTripSameBytesAndTampering) {
  const Layout small = ParseLayout(kSmall, "small.yaml");
  ASSERT_TRUE(small.pieced());
  SetBuildStats st;
  const TableSet set = BuildTableSet(small, Quiet(), &st);
  EXPECT_EQ(st.enumerated, 4);  // aft-stbd: a 270-deg sector, 2 pieces; bow: a 320-deg arc, 2 pieces
  EXPECT_GE(st.retained, 1);
  EXPECT_EQ(st.retained, static_cast<long>(set.tables.size()));
  long used = 0;
  for (long c : st.piece_nodes[0]) used += c;
  EXPECT_EQ(used, st.compared_nodes);  // every compared node's best answer uses one piece of each unit
  const std::string a = TempPath("a"), b = TempPath("b");
  WriteTableSet(set, a);
  WriteTableSet(set, b);
  EXPECT_EQ(ReadBytes(a), ReadBytes(b)) << "same set, same bytes";
  const TableSet back = LoadTableSet(a);
  ASSERT_EQ(back.tables.size(), set.tables.size());
  EXPECT_EQ(back.layout_sha256, set.layout_sha256);
  EXPECT_EQ(back.combinations, set.combinations);
  for (size_t k = 0; k < set.tables.size(); ++k) EXPECT_EQ(back.tables[k].T, set.tables[k].T);
  EXPECT_EQ(back.layout.thrusters[2].forbidden_zones.size(), 1u);
  // A table reader refuses a set, and a set reader a table, each saying what the file is.
  try {
    LoadTable(a);
    ADD_FAILURE() << "LoadTable read a set";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("combination set"), std::string::npos) << e.what();
  }
  EXPECT_EQ(TableFileVersion(a), kTableSetFormatVersion);
  // A table made for one combination, relabelled as another, is refused.
  int pieced_thruster = 0;
  while (!set.layout.thrusters[static_cast<size_t>(pieced_thruster)].pieced()) ++pieced_thruster;
  {
    const hid_t f = H5Fopen(b.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t ds = H5Dopen2(f, "/set/combination", H5P_DEFAULT);
    std::vector<std::int8_t> c(set.tables.size() * 3);
    H5Dread(ds, H5T_NATIVE_INT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.data());
    c[static_cast<size_t>(pieced_thruster)] = static_cast<std::int8_t>(1 - c[static_cast<size_t>(pieced_thruster)]);
    H5Dwrite(ds, H5T_NATIVE_INT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.data());
    H5Dclose(ds);
    H5Fclose(f);
  }
  try {
    LoadTableSet(b);
    ADD_FAILURE() << "a relabelled table was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tables/0: its layout is not the combination"), std::string::npos) << e.what();
  }
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(Combinations, RuntimeRefusesBadSets) {
  TableSetData d = tables::mss_osv_refit::kSet;
  TableSetCheck check;
  d.count = 0;
  EXPECT_FALSE(CombinationAllocator(d, {}, &check).ready());
  EXPECT_EQ(check.error, SetError::kCount);
  d = tables::mss_osv_refit::kSet;
  d.combination_length -= 1;
  EXPECT_FALSE(CombinationAllocator(d, {}, &check).ready());
  EXPECT_EQ(check.error, SetError::kBufferSize);
  d = tables::mss_osv_refit::kSet;
  TableData broken[4] = {d.tables[0], d.tables[1], d.tables[2], d.tables[3]};
  broken[2].T_length -= 1;
  d.tables = broken;
  EXPECT_FALSE(CombinationAllocator(d, {}, &check).ready());
  EXPECT_EQ(check.error, SetError::kTable);
  EXPECT_EQ(check.table, 2);
  EXPECT_EQ(check.table_check.error, TableError::kBufferSize);
  // Not ready: invalid, zero thrust.
  CombinationAllocator none;
  ThrusterCommand cmd[kMaxThrusters];
  const double tau[3] = {1.0, 0.0, 0.0};
  EXPECT_EQ(none.Allocate(tau, cmd), AllocStatus::kInvalid);
  // Options: a hysteresis beyond 0.5 is refused.
  CombinationOptions o;
  o.hysteresis = 0.6;
  EXPECT_FALSE(o.IsValid());
  CombinationAllocator ok(tables::mss_osv_refit::kSet);
  EXPECT_FALSE(ok.SetOptions(o));
  const double nan_tau[3] = {std::nan(""), 0.0, 0.0};
  EXPECT_EQ(ok.Allocate(nan_tau, cmd), AllocStatus::kInvalid);
  EXPECT_EQ(cmd[2].thrust, 0.0);
}

}  // namespace
}  // namespace thrustlut
