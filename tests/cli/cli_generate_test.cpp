// The command line of the generator (issue 2 §5, issue 3 §3): `thrustlut generate`, `check`,
// `allocate`, `--help`, `--version`, run as a user runs them, in a TempDir.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "test_util.hpp"
#include "thrustlut/allocator.hpp"
#include "thrustlut/codegen.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut {
namespace {

using test::CommandResult;
using test::Q;
using test::ReadFile;
using test::TempDir;
using test::WriteFile;

// The issue's agreement of continuation and --no-continuation (issue 2 §3), relative to max(1, |tau|).
constexpr double kAgreement = 1e-12;
// `allocate --method qp` (Ipopt + polish) against the exact answer: issue 3 asks for 1e-9.
constexpr double kQpAgreement = 1e-9;
constexpr std::uint64_t kSeed = 20240614;

std::string Exe() { return Q(test::Exe()); }

using test::ListDir;

CommandResult InDir(const TempDir& dir, const std::string& args, const std::string& input = "") {
  return test::Run("cd " + Q(dir.path()) + " && " + Exe() + " " + args, input);
}

const char* kOldTable = "an older table that must survive\n";
const char* kOldHeader = "// an older header that must survive\n";

/// Writes the pre-existing outputs a failed run must leave alone.
void PlantOutputs(const TempDir& dir) {
  WriteFile(dir / "out.h5", kOldTable);
  WriteFile(dir / "out.hpp", kOldHeader);
}

void ExpectOutputsUntouched(const TempDir& dir, const std::vector<std::string>& inputs) {
  EXPECT_EQ(ReadFile(dir / "out.h5"), kOldTable);
  EXPECT_EQ(ReadFile(dir / "out.hpp"), kOldHeader);
  std::vector<std::string> expected = inputs;
  expected.push_back("out.h5");
  expected.push_back("out.hpp");
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(ListDir(dir.path()), expected) << "nothing else written (no temporary files left)";
}

// ------------------------------------------------------------------------- invalid layouts

class GenCliInvalidLayout : public ::testing::TestWithParam<test::BadLayout> {};

TEST_P(GenCliInvalidLayout, ExitsTwoWithTheMessageAndLeavesOutputsAlone) {
  TempDir dir;
  WriteFile(dir / "bad.yaml", test::BadLayoutText(GetParam()));
  PlantOutputs(dir);
  const CommandResult r = InDir(dir, "generate bad.yaml -o out.h5 --cpp out.hpp");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  for (const std::string& s : GetParam().expect)
    EXPECT_NE(r.err.find(s), std::string::npos) << "want '" << s << "' in: " << r.err;
  ExpectOutputsUntouched(dir, {"bad.yaml"});
}

INSTANTIATE_TEST_SUITE_P(Rules, GenCliInvalidLayout, ::testing::ValuesIn(test::BadLayouts()),
                         [](const auto& p) { return std::string(p.param.name); });

TEST(GenCliInvalid, RankBelowThreeExitsTwoNamingTheConditionAndSingularValues) {
  TempDir dir;
  WriteFile(dir / "bad.yaml", test::kOnePointYaml);
  PlantOutputs(dir);
  const CommandResult r = InDir(dir, "generate bad.yaml -o out.h5 --cpp out.hpp");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("bad.yaml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rank < 3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("singular values"), std::string::npos) << r.err;
  ExpectOutputsUntouched(dir, {"bad.yaml"});
}

TEST(GenCliInvalid, BadCommandLineValuesExitTwoAndLeaveOutputsAlone) {
  TempDir dir;
  WriteFile(dir / "ok.yaml", test::kQuadYaml);
  PlantOutputs(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"generate ok.yaml -o out.h5 --cpp out.hpp --grid-points 1", "--grid-points"},
      {"generate ok.yaml -o out.h5 --cpp out.hpp --solver cplex", "--solver"},
      {"generate ok.yaml -o out.h5 --cpp out.hpp --jobs 0", "--jobs"},
      {"generate ok.yaml -o out.h5 --cpp out.hpp --no-such-option", "--no-such-option"},
      {"generate missing.yaml -o out.h5 --cpp out.hpp", "missing.yaml"},
      {"generate ok.yaml -o no/such/folder/t.h5 --cpp out.hpp", "no/such/folder"},
      {"generate ok.yaml -o out.h5 --cpp no/such/folder/t.hpp", "no/such/folder"},
      {"generate", "layout"},
      {"generate ok.yaml -o out.h5 --cpp out.hpp --failure-tables --no-failure-tables", "--no-failure-tables"},
  };
  for (const auto& [args, what] : cases) {
    const CommandResult r = InDir(dir, args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << ": " << r.err;
  }
  ExpectOutputsUntouched(dir, {"ok.yaml"});
}

TEST(GenCliInvalid, InterruptedRunLeavesTheOldOutputAndNoTemporaryFile) {
  TempDir dir;
  WriteFile(dir / "paper.yaml", test::kPaperYaml);
  PlantOutputs(dir);
  // Every node through Ipopt on 33^3 takes about a minute: interrupt it after a second.
  const std::string cmd = "cd " + Q(dir.path()) + " && { " + Exe() +
                          " generate paper.yaml -o out.h5 --cpp out.hpp --grid-points 33 --no-continuation --jobs 2"
                          " --quiet & pid=$!; sleep 1; kill -TERM $pid; wait $pid; echo \"status $?\"; }";
  const CommandResult r = test::Run(cmd);
  EXPECT_NE(r.out.find("status 143"), std::string::npos) << "killed by SIGTERM: " << r.out << r.err;
  ExpectOutputsUntouched(dir, {"paper.yaml"});
}

// ------------------------------------------------------------------------- bounded resources

TEST(GenCliResources, MaxMemoryRefusesAGridThatDoesNotFitAndWritesNothing) {
  TempDir dir;
  WriteFile(dir / "paper.yaml", test::kPaperYaml);
  PlantOutputs(dir);
  const CommandResult r = InDir(dir, "generate paper.yaml -o out.h5 --cpp out.hpp --grid-points 33 --max-memory 1M");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  for (const char* s : {"the table of 35937 nodes needs about", "but 1.0 MiB is allowed (--max-memory)",
                        "kept for --cpp/--c-header", "--grid-points N", "leave out --cpp/--c-header",
                        "raise --max-memory"}) {
    EXPECT_NE(r.err.find(s), std::string::npos) << "want '" << s << "' in: " << r.err;
  }
  ExpectOutputsUntouched(dir, {"paper.yaml"});
  // Streamed (-o alone) it needs the slices in flight, not the table; 1M is still too little.
  const CommandResult s = InDir(dir, "generate paper.yaml -o out.h5 --grid-points 33 --max-memory 1M");
  EXPECT_EQ(s.exit_code, 2) << s.out << s.err;
  EXPECT_NE(s.err.find("2 x 2 X-slices in flight of 1089 nodes each"), std::string::npos) << s.err;
  EXPECT_EQ(s.err.find("for the whole table"), std::string::npos) << s.err;
  ExpectOutputsUntouched(dir, {"paper.yaml"});
  const CommandResult bad = InDir(dir, "generate paper.yaml -o out.h5 --max-memory 12X");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--max-memory = '12X'"), std::string::npos) << bad.err;
  ExpectOutputsUntouched(dir, {"paper.yaml"});
}

TEST(GenCliResources, EstimateIsPrintedBeforeSolvingAndInTheProgressLine) {
  TempDir dir;
  WriteFile(dir / "paper.yaml", test::kPaperYaml);
  const CommandResult r = InDir(dir, "generate paper.yaml -o out.h5 --grid-points 9 --max-memory 2G");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::regex before(R"(generate: 729 nodes in 9 slices on \d+ jobs?; estimated memory [0-9.]+ MiB \(2\.0 GiB allowed by --max-memory\), time about [0-9.]+ s \(continuation\))");
  EXPECT_TRUE(std::regex_search(r.err, before)) << r.err;
  EXPECT_NE(r.err.find("(estimated before start: "), std::string::npos) << r.err;
}

// The disk estimate (issue 19) against the files written, for box and shell grids of 3, 4 and 6
// units, limited and not: never below the real size, at most 2x above it.
constexpr double kDiskEstimateBelow = 1.0;
constexpr double kDiskEstimateAbove = 2.0;

TEST(GenCliResources, DiskEstimateIsWithinTwoXOfTheFilesWritten) {
  TempDir dir;
  const std::string layouts = std::string(THRUSTLUT_SOURCE_DIR) + "/tables/layouts/";
  const struct {
    const char* layout;
    const char* args;
  } cases[] = {
      {"kajiwara2009", "--grid-points 5"},          {"kajiwara2009", "--grid-points 17"},
      {"kajiwara2009", "--grid-points 33"},         {"hexa-drillship", "--grid-points 9"},
      {"hexa-drillship", "--grid-points 33"},       {"quad-azimuth-limited", "--grid-points 17"},
      {"kajiwara2009", "--grid-kind shells --face-points 9"},
      {"hexa-drillship", "--grid-kind shells --face-points 17"},
      {"quad-azimuth-limited-shells", "--face-points 9"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.layout) + " " + c.args);
    const CommandResult r = InDir(dir, "generate " + Q(layouts + c.layout + ".yaml") + " -o t.h5 --cpp t.hpp --c-header t.h " +
                                           c.args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(", files about "), std::string::npos) << r.err;
    const Table t = LoadTable(dir / "t.h5");
    const double h5 = static_cast<double>(ReadFile(dir / "t.h5").size());
    const double cpp = static_cast<double>(ReadFile(dir / "t.hpp").size());
    const double ch = static_cast<double>(ReadFile(dir / "t.h").size());
    const double est_h5 = static_cast<double>(EstimateTableFileBytes(t));
    const double est_text = static_cast<double>(EstimateHeaderBytes(t));
    EXPECT_GE(est_h5, kDiskEstimateBelow * h5);
    EXPECT_LE(est_h5, kDiskEstimateAbove * h5);
    EXPECT_GE(est_text, cpp);
    EXPECT_LE(est_text, kDiskEstimateAbove * cpp);
    EXPECT_GE(est_text, ch);
    EXPECT_LE(est_text, kDiskEstimateAbove * ch);
    std::printf("disk estimate %s %s: h5 %.0f / %.0f = %.3f, hpp %.0f / %.0f = %.3f, h %.3f\n", c.layout, c.args, est_h5,
                h5, est_h5 / h5, est_text, cpp, est_text / cpp, est_text / ch);
  }
}

// A filesystem too small for the table: refused before solving, exit 2, with the numbers, nothing
// written. Needs root to mount a 1 MiB tmpfs; skipped (with the reason) where mounting is refused.
TEST(GenCliResources, DiskTooSmallIsRefusedUpFront) {
  TempDir dir;
  const std::string mnt = dir / "small";
  ASSERT_EQ(test::Run("mkdir " + Q(mnt)).exit_code, 0);
  const CommandResult m = test::Run("mount -t tmpfs -o size=1M tmpfs " + Q(mnt) + " 2>&1");
  if (m.exit_code != 0) GTEST_SKIP() << "cannot mount a 1 MiB tmpfs here (needs root): " << m.out << m.err;
  WriteFile(dir / "paper.yaml", test::kPaperYaml);
  WriteFile(mnt + "/out.h5", kOldTable);
  // 33^3: about 4 MB of HDF5 file, more than the 1 MiB filesystem holds.
  const CommandResult r = InDir(dir, "generate paper.yaml -o small/out.h5 --grid-points 33");
  // 9^3 (110 KB) fits: the check does not refuse what fits.
  const CommandResult fits = InDir(dir, "generate paper.yaml -o small/fits.h5 --grid-points 9 -q");
  const std::string old = ReadFile(mnt + "/out.h5");
  const std::vector<std::string> files = ListDir(mnt);
  test::Run("umount " + Q(mnt));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  for (const char* want : {"small/out.h5: the table of 35937 nodes needs about ", " bytes (",
                           ") on the filesystem of 'small' but ", ") are free there (statvfs)"}) {
    EXPECT_NE(r.err.find(want), std::string::npos) << "want '" << want << "' in: " << r.err;
  }
  EXPECT_EQ(r.err.find("nodes/s"), std::string::npos) << "refused before solving: " << r.err;
  EXPECT_EQ(old, kOldTable);
  EXPECT_EQ(fits.exit_code, 0) << fits.err;
  EXPECT_EQ(files, (std::vector<std::string>{"fits.h5", "out.h5"})) << "no temporary left";
}

// -o alone streams X-slices into the file; --cpp keeps the whole table: the same bytes either way,
// for box and shell grids and for job counts that do and do not divide the slices.
TEST(GenCliResources, StreamedTableHasTheBytesOfTheCollectedOne) {
  TempDir dir;
  WriteFile(dir / "paper.yaml", test::kPaperYaml);
  for (const char* grid : {"--grid-points 11", "--grid-kind shells --face-points 5"}) {
    const std::string common = std::string("generate paper.yaml --quiet ") + grid;
    ASSERT_EQ(InDir(dir, common + " --jobs 2 -o collected.h5 --cpp collected.hpp").exit_code, 0);
    const std::string want = ReadFile(dir / "collected.h5");
    ASSERT_GT(want.size(), 1000u);
    for (const char* jobs : {"--jobs 1", "--jobs 2", "--jobs 3"}) {
      ASSERT_EQ(InDir(dir, common + " " + jobs + " -o streamed.h5").exit_code, 0);
      EXPECT_TRUE(ReadFile(dir / "streamed.h5") == want) << grid << " " << jobs << ": streamed bytes differ";
    }
    // And the same as a Table written in one go (LoadTable + WriteTable).
    WriteTable(LoadTable(dir / "streamed.h5"), dir / "rewritten.h5");
    EXPECT_TRUE(ReadFile(dir / "rewritten.h5") == want) << grid << ": rewritten bytes differ";
  }
}

// ------------------------------------------------------------------------- infeasible layouts

std::vector<Eigen::Vector3d> GridNodes(const Layout& l) {
  std::vector<Eigen::Vector3d> nodes;
  for (double x : l.grid.X.Values()) {
    for (double y : l.grid.Y.Values()) {
      for (double n : l.grid.N.Values()) nodes.emplace_back(x, y, n);
    }
  }
  return nodes;
}

TEST(GenCliInfeasible, FailsWithTheCountAndAnExampleAndWritesNothing) {
  TempDir dir;
  WriteFile(dir / "fwd.yaml", test::kInfeasibleYaml);
  PlantOutputs(dir);
  const Layout layout = ParseLayout(test::kInfeasibleYaml, "fwd.yaml");
  long expected = 0;
  for (const Eigen::Vector3d& tau : GridNodes(layout)) expected += test::ReachableByRays(layout, tau) ? 0 : 1;
  ASSERT_GT(expected, 0);
  const CommandResult r = InDir(dir, "generate fwd.yaml -o out.h5 --cpp out.hpp");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(std::to_string(expected) + " of 125 grid nodes are infeasible"), std::string::npos)
      << "independent count " << expected << ": " << r.err;
  EXPECT_NE(r.err.find("--allow-infeasible"), std::string::npos) << r.err;
  const std::regex example(R"(\(X, Y, N\) = \(([^,]+), ([^,]+), ([^)]+)\))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, example)) << r.err;
  const Eigen::Vector3d tau(std::strtod(m[1].str().c_str(), nullptr), std::strtod(m[2].str().c_str(), nullptr),
                            std::strtod(m[3].str().c_str(), nullptr));
  EXPECT_FALSE(test::ReachableByRays(layout, tau)) << "the example must be infeasible: " << m[0];
  ExpectOutputsUntouched(dir, {"fwd.yaml"});
  // Nor in a folder without earlier outputs.
  TempDir fresh;
  WriteFile(fresh / "fwd.yaml", test::kInfeasibleYaml);
  EXPECT_EQ(InDir(fresh, "generate fwd.yaml -o out.h5 --cpp out.hpp").exit_code, 2);
  EXPECT_EQ(ListDir(fresh.path()), std::vector<std::string>{"fwd.yaml"});
}

// ------------------------------------------------------------------------- failure sets as the layout says

// The quad layout on a 5^3 box with the bow pair on one switchboard; `swing` its sectors' half
// width: at 40 deg the aft pair alone points astern only, and most nodes of that failure are
// infeasible.
std::string QuadGroups(int swing) {
  std::string s = "name: quad-groups\nthrusters:\n";
  const char* units[4] = {"{name: aft-port, x: -1.0, y: -0.5, mount_angle_deg: -135, thrust_coefficient: 8",
                          "{name: aft-starboard, x: -1.0, y: 0.5, mount_angle_deg: 135, thrust_coefficient: 8",
                          "{name: bow-port, x: 1.0, y: -0.4, mount_angle_deg: -45, thrust_coefficient: 5",
                          "{name: bow-starboard, x: 1.0, y: 0.4, mount_angle_deg: 45, thrust_coefficient: 5"};
  for (const char* u : units) s += std::string("  - ") + u + ", max_swing_deg: " + std::to_string(swing) + "}\n";
  s += "redundancy_groups:\n  - {name: bow, thrusters: [bow-port, bow-starboard]}\n";
  s += "grid:\n";
  for (const char* a : {"X", "Y", "N"}) s += std::string("  ") + a + ": {min: -1.0, max: 1.0, points: 5}\n";
  return s;
}

// A layout that names redundancy_groups: plain generate writes its failure set (the groups, then
// each thruster in none), its estimate printed first counts every configuration and each progress
// line names the configuration; --no-failure-tables writes the intact table alone, the set's own.
// A layout without groups gives a table, and --failure-tables each thruster its own group.
TEST(GenCliFailureSets, RedundancyGroupsGiveAFailureSetUnlessOptedOut) {
  TempDir dir;
  WriteFile(dir / "groups.yaml", QuadGroups(75));
  const CommandResult r = InDir(dir, "generate groups.yaml -o set.h5 --cpp set.hpp");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(TableFileVersion(dir / "set.h5"), kFailureSetFormatVersion);
  const FailureSet set = LoadFailureSet(dir / "set.h5");
  std::vector<std::string> names;
  for (const FailureConfiguration& c : set.configurations) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"intact", "bow", "aft-port", "aft-starboard"}));
  EXPECT_NE(ReadFile(dir / "set.hpp").find("kFailureSet"), std::string::npos);
  EXPECT_NE(r.out.find("failure set, 4 configurations (the layout names redundancy_groups; --no-failure-tables"),
            std::string::npos)
      << r.out;
  const std::regex first(R"(^generate: failure set of 4 configurations \(4 with authority\), 4 tables, 500 nodes; )"
                         R"(estimated memory [0-9.]+ [KMG]iB, time about ([0-9.e-]+) s in total)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, first)) << "the set's estimate comes first:\n" << r.err;
  EXPECT_GT(std::stod(m[1].str()), 0.0) << "an estimate, not a flat 0";
  EXPECT_NE(r.err.find("generate: configuration 'bow' (bow-port, bow-starboard failed): 125/125 nodes"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("generate: configuration 'aft-starboard' (aft-starboard failed): 125/125 nodes"), std::string::npos)
      << r.err;

  const CommandResult one = InDir(dir, "generate groups.yaml --no-failure-tables -o one.h5 --quiet");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_THROW(LoadFailureSet(dir / "one.h5"), InputError);
  EXPECT_EQ(LoadTable(dir / "one.h5").T, set.configurations[0].table.T) << "the set's intact table, bit for bit";

  WriteFile(dir / "plain.yaml", test::kQuadYaml);
  ASSERT_EQ(InDir(dir, "generate plain.yaml -o plain.h5 --grid-points 5 --quiet").exit_code, 0);
  EXPECT_THROW(LoadFailureSet(dir / "plain.h5"), InputError) << "no groups named: a table";
  ASSERT_EQ(InDir(dir, "generate plain.yaml -o each.h5 --grid-points 5 --failure-tables --quiet").exit_code, 0);
  EXPECT_EQ(LoadFailureSet(dir / "each.h5").configurations.size(), 5u) << "intact and each thruster";
}

// A failure configuration whose nodes are infeasible: the error names the configuration and its
// failed thrusters, exit 2, and no output is replaced.
TEST(GenCliFailureSets, InfeasibleConfigurationIsNamedAndNothingIsWritten) {
  TempDir dir;
  WriteFile(dir / "narrow.yaml", QuadGroups(40));
  PlantOutputs(dir);
  const CommandResult r = InDir(dir, "generate narrow.yaml -o out.h5 --cpp out.hpp");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("narrow.yaml: configuration 'bow' (bow-port, bow-starboard failed): "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" of 125 grid nodes are infeasible"), std::string::npos) << r.err;
  ExpectOutputsUntouched(dir, {"narrow.yaml"});
}

TEST(GenCliInfeasible, AllowInfeasibleStoresStatusOneAndCheckPasses) {
  TempDir dir;
  WriteFile(dir / "fwd.yaml", test::kInfeasibleYaml);
  const Layout layout = ParseLayout(test::kInfeasibleYaml, "fwd.yaml");
  for (const char* solver : {"ipopt", "nlopt"}) {
    const CommandResult r =
        InDir(dir, std::string("generate fwd.yaml -o out.h5 --cpp out.hpp --allow-infeasible --solver ") + solver);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const Table t = LoadTable(dir / "out.h5");
    const std::vector<Eigen::Vector3d> nodes = GridNodes(layout);
    ASSERT_EQ(t.status.size(), nodes.size());
    long infeasible = 0;
    for (size_t k = 0; k < nodes.size(); ++k) {
      const bool reachable = test::ReachableByRays(layout, nodes[k]);
      EXPECT_EQ(t.status[k], reachable ? 0 : 1) << "node " << k << " tau " << nodes[k].transpose();
      infeasible += reachable ? 0 : 1;
    }
    EXPECT_NE(r.out.find("infeasible        " + std::to_string(infeasible)), std::string::npos) << r.out;
    const CommandResult c = InDir(dir, "check out.h5");
    EXPECT_EQ(c.exit_code, 0) << c.out << c.err;
    EXPECT_NE(c.out.find("table OK"), std::string::npos) << c.out;
  }
}

// ---------------------------------------------------------- reproducibility and agreement

struct GenCase {
  test::LayoutFixture layout;
  const char* options;  ///< extra generate options
};

std::string Name(const GenCase& c) {
  std::string s = std::string(c.layout.name) + "_";
  for (const char* p = c.options; *p != '\0'; ++p) s += std::isalnum(static_cast<unsigned char>(*p)) ? *p : '_';
  return s;
}

void PrintTo(const GenCase& c, std::ostream* os) { *os << Name(c); }

class GenCliJobs : public ::testing::TestWithParam<GenCase> {};

TEST_P(GenCliJobs, OneAndTwoJobsGiveIdenticalBytes) {
  TempDir dir;
  WriteFile(dir / "l.yaml", GetParam().layout.yaml);
  const std::string common = std::string("generate l.yaml --grid-points 7 --quiet ") + GetParam().options;
  ASSERT_EQ(InDir(dir, common + " --jobs 1 -o j1.h5 --cpp j1.hpp --c-header j1.h").exit_code, 0);
  ASSERT_EQ(InDir(dir, common + " --jobs 2 -o j2.h5 --cpp j2.hpp --c-header j2.h").exit_code, 0);
  const std::string h5 = ReadFile(dir / "j1.h5");
  ASSERT_GT(h5.size(), 1000u);
  EXPECT_TRUE(h5 == ReadFile(dir / "j2.h5")) << ".h5 differs between --jobs 1 and --jobs 2";
  EXPECT_TRUE(ReadFile(dir / "j1.hpp") == ReadFile(dir / "j2.hpp")) << ".hpp differs";
  EXPECT_TRUE(ReadFile(dir / "j1.h") == ReadFile(dir / "j2.h")) << ".h differs";
  if (std::string(GetParam().options).empty()) {
    // Continuation is cheap: also a job count that does not divide the 7 X-slices.
    ASSERT_EQ(InDir(dir, common + " --jobs 3 -o j3.h5 --cpp j3.hpp").exit_code, 0);
    EXPECT_TRUE(h5 == ReadFile(dir / "j3.h5")) << ".h5 differs between --jobs 1 and --jobs 3";
    EXPECT_TRUE(ReadFile(dir / "j1.hpp") == ReadFile(dir / "j3.hpp")) << ".hpp differs";
  }
}

INSTANTIATE_TEST_SUITE_P(Runs, GenCliJobs,
                         ::testing::Values(GenCase{test::kPaper, ""}, GenCase{test::kQuad, ""},
                                           GenCase{test::kPaper, "--no-continuation"},
                                           GenCase{test::kQuad, "--no-continuation"},
                                           GenCase{test::kQuad, "--no-continuation --solver nlopt"}),
                         [](const auto& p) { return Name(p.param); });

TEST(GenCli, RegeneratingGivesIdenticalBytes) {
  TempDir dir;
  WriteFile(dir / "quad.yaml", test::kQuadYaml);
  ASSERT_EQ(InDir(dir, "generate quad.yaml -o a.h5 --cpp a.hpp --c-header a.h --quiet").exit_code, 0);
  const std::string h5 = ReadFile(dir / "a.h5");
  const std::string hpp = ReadFile(dir / "a.hpp");
  const std::string h = ReadFile(dir / "a.h");
  // Regenerating over the existing outputs: the same bytes.
  ASSERT_EQ(InDir(dir, "generate quad.yaml -o a.h5 --cpp a.hpp --c-header a.h --quiet").exit_code, 0);
  EXPECT_TRUE(ReadFile(dir / "a.hpp") == hpp);
  EXPECT_TRUE(ReadFile(dir / "a.h") == h);
  EXPECT_TRUE(ReadFile(dir / "a.h5") == h5);
  EXPECT_EQ(hpp.rfind("// Generated by thrustlut " THRUSTLUT_PROJECT_VERSION " from quad.yaml (sha256 " +
                          LoadTable(dir / "a.h5").layout_sha256 + "). Do not edit.\n",
                      0),
            0u)
      << hpp.substr(0, 200);
  EXPECT_EQ(ListDir(dir.path()), (std::vector<std::string>{"a.h", "a.h5", "a.hpp", "quad.yaml"}));
}

class GenCliContinuation : public ::testing::TestWithParam<GenCase> {};

TEST_P(GenCliContinuation, AgreesWithEveryNodeThroughTheSolver) {
  TempDir dir;
  WriteFile(dir / "l.yaml", GetParam().layout.yaml);
  const std::string common = std::string("generate l.yaml --grid-points 7 --quiet --jobs 2 ") + GetParam().options;
  ASSERT_EQ(InDir(dir, common + " -o cont.h5").exit_code, 0);
  ASSERT_EQ(InDir(dir, common + " --no-continuation -o solver.h5").exit_code, 0);
  const Table a = LoadTable(dir / "cont.h5");
  const Table b = LoadTable(dir / "solver.h5");
  ASSERT_EQ(a.nodes(), 343);
  ASSERT_EQ(b.nodes(), 343);
  const int m = a.null_dim();
  long by_continuation = 0;
  double worst = 0.0;
  for (int ix = 0; ix < 7; ++ix) {
    for (int iy = 0; iy < 7; ++iy) {
      for (int in = 0; in < 7; ++in) {
        const long k = a.Index(ix, iy, in);
        const Eigen::Vector3d tau(a.axis_x[ix], a.axis_y[iy], a.axis_n[in]);
        ASSERT_EQ(a.status[k], b.status[k]);
        const Eigen::VectorXd ta =
            test::Matrix(a.P) * tau + test::Matrix(a.V2) * Eigen::Map<const Eigen::VectorXd>(&a.c[k * m], m);
        const Eigen::VectorXd tb =
            test::Matrix(b.P) * tau + test::Matrix(b.V2) * Eigen::Map<const Eigen::VectorXd>(&b.c[k * m], m);
        const double d = (ta - tb).lpNorm<Eigen::Infinity>() / std::fmax(1.0, tau.norm());
        worst = std::fmax(worst, d);
        EXPECT_LE(d, kAgreement) << "node " << k << " tau " << tau.transpose();
        EXPECT_NE(b.path[k], 0) << "--no-continuation stored a continuation node";
        by_continuation += a.path[k] == 0 ? 1 : 0;
      }
    }
  }
  std::cout << by_continuation << " of 343 nodes by continuation; worst relative T~ difference " << worst << "\n";
  EXPECT_GT(by_continuation, 343 / 2) << "continuation should certify most nodes";
}

INSTANTIATE_TEST_SUITE_P(Solvers, GenCliContinuation,
                         ::testing::Values(GenCase{test::kPaper, "--solver ipopt"},
                                           GenCase{test::kQuad, "--solver ipopt"},
                                           GenCase{test::kPaper, "--solver nlopt"},
                                           GenCase{test::kQuad, "--solver nlopt"}),
                         [](const auto& p) { return Name(p.param); });

TEST(GenCli, DefaultOutputIsNameDotH5AndSummaryIsPrinted) {
  TempDir dir;
  WriteFile(dir / "quad.yaml", test::kQuadYaml);
  const CommandResult r = InDir(dir, "generate quad.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ListDir(dir.path()), (std::vector<std::string>{"quad.yaml", "test-quad.h5"}));
  for (const char* word :
       {"nodes             125", "infeasible        0", "worst violation", "worst KKT", "wall time"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word << " in:\n" << r.out;
  }
  // stderr is not a terminal here: plain progress lines, no bar.
  EXPECT_NE(r.err.find("generate: 125/125 nodes"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  const CommandResult q = InDir(dir, "generate quad.yaml --quiet -o q.h5");
  EXPECT_EQ(q.exit_code, 0);
  EXPECT_EQ(q.out, "");
  EXPECT_EQ(q.err, "");
}

std::string Hex(const std::string& bytes) {
  std::string out;
  char buf[4];
  for (const char ch : bytes) {
    std::snprintf(buf, sizeof buf, "%02x", static_cast<unsigned>(static_cast<unsigned char>(ch)));
    out += buf;
  }
  return out;
}

TEST(GenCliHeader, FreeTextThrusterNamesAreEscapedInTheGeneratedHeader) {
  // Thruster names are free text (only non-empty and unique): quotes, backslashes, control
  // characters (one followed by a digit) and UTF-8 must come out of the header as they went in.
  TempDir dir;
  WriteFile(dir / "names.yaml", R"(name: names
thrusters:
  - {name: 'aft "port"', x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 75, thrust_coefficient: 8}
  - {name: 'aft\starboard', x: -1.0, y: 0.5, mount_angle_deg: 135, max_swing_deg: 75, thrust_coefficient: 8}
  - {name: "bow\tport\x017", x: 1.0, y: -0.4, mount_angle_deg: -45, max_swing_deg: 75, thrust_coefficient: 5}
  - {name: "bow-stb \u00f8", x: 1.0, y: 0.4, mount_angle_deg: 45, max_swing_deg: 75, thrust_coefficient: 5}
grid:
  X: {min: -1.0, max: 1.0, points: 2}
  Y: {min: -1.0, max: 1.0, points: 2}
  N: {min: -1.0, max: 1.0, points: 2}
)");
  const std::vector<std::string> names = {"aft \"port\"", "aft\\starboard", std::string("bow\tport\x01") + "7",
                                          "bow-stb \xc3\xb8"};
  const CommandResult g = InDir(dir, "generate names.yaml -o names.h5 --cpp names.hpp --quiet");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  const Table t = LoadTable(dir / "names.h5");
  for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(Hex(t.layout.thrusters[i].name), Hex(names[i])) << i;
  WriteFile(dir / "main.cpp",
            "#include \"names.hpp\"\n#include <cstdio>\n"
            "int main() {\n"
            "  for (const char* n : thrustlut::tables::names::kThrusterNames) {\n"
            "    for (const char* p = n; *p != 0; ++p) std::printf(\"%02x\", "
            "static_cast<unsigned>(static_cast<unsigned char>(*p)));\n"
            "    std::printf(\"\\n\");\n"
            "  }\n"
            "}\n");
  const CommandResult c =
      test::Run("cd " + Q(dir.path()) + " && " + Q(THRUSTLUT_CXX_COMPILER) + " -std=c++17 -Wall -Wextra -Werror -I" +
                Q(THRUSTLUT_RUNTIME_INCLUDE) + " -I. main.cpp -o main && ./main");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  std::string want;
  for (const std::string& n : names) want += Hex(n) + "\n";
  EXPECT_EQ(c.out, want);
}

// ------------------------------------------------------------------------------------- check

TEST(GenCliCheck, PassesOnTheBuildTables) {
  for (const char* path : {KAJIWARA_H5, QUAD_H5}) {
    const CommandResult r = test::Run(Exe() + " check " + Q(path));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("table OK"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("FAIL"), std::string::npos) << r.out;
    const CommandResult j = test::Run(Exe() + " check --json " + Q(path));
    EXPECT_EQ(j.exit_code, 0);
    EXPECT_NE(j.out.find("\"pass\": true"), std::string::npos) << j.out;
  }
}

// check refuses what is not a table with exit 2 (docs/cli.md: bad input), naming the file.
TEST(GenCliCheck, NotATableExitsTwo) {
  TempDir dir;
  WriteFile(dir / "text.h5", "X,Y,N\n1,2,3\n");
  WriteFile(dir / "empty.h5", "");
  for (const char* name : {"text.h5", "empty.h5", "missing.h5"}) {
    const CommandResult r = InDir(dir, std::string("check ") + name);
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("table OK"), std::string::npos) << r.out;
  }
}

TEST(GenCliCheck, LayoutMatchAndMismatch) {
  TempDir dir;
  WriteFile(dir / "paper.yaml", test::kPaperYaml);
  const CommandResult same = test::Run(Exe() + " check " + Q(KAJIWARA_H5) + " --layout " + Q(dir / "paper.yaml"));
  EXPECT_EQ(same.exit_code, 0) << same.out << same.err;
  EXPECT_NE(same.out.find("belongs to"), std::string::npos) << same.out;
  // The paper fixture with one thruster 0.25 m further aft: another layout.
  std::string moved = test::kPaperYaml;
  const std::string from = "x: -0.8660254037844386, y: 0.5";
  ASSERT_NE(moved.find(from), std::string::npos);
  moved.replace(moved.find(from), from.size(), "x: -1.1160254037844386, y: 0.5");
  WriteFile(dir / "moved.yaml", moved);
  const CommandResult other = test::Run(Exe() + " check " + Q(KAJIWARA_H5) + " --layout " + Q(dir / "moved.yaml"));
  EXPECT_EQ(other.exit_code, 1) << other.out << other.err;
  EXPECT_NE(other.out.find("does not belong to"), std::string::npos) << other.out;
  EXPECT_NE(other.out.find("thrusters[0]"), std::string::npos) << "names the field: " << other.out;
  EXPECT_NE(other.out.find(".x: table"), std::string::npos) << other.out;
}

TEST(GenCliCheck, AccuracyGates) {
  const std::string base = Exe() + " check " + Q(KAJIWARA_H5) + " --accuracy --samples 2000";
  const CommandResult good = test::Run(base);
  EXPECT_EQ(good.exit_code, 0) << good.out << good.err;
  EXPECT_NE(good.out.find("accuracy OK"), std::string::npos) << good.out;
  // The paper box table's mean is about 8e-5 and its p99 1e-3: tighter gates must fail and say
  // which figure.
  const CommandResult tight = test::Run(base + " --max-suboptimality 1e-6");
  EXPECT_EQ(tight.exit_code, 1) << tight.out << tight.err;
  EXPECT_NE(tight.out.find("FAIL  sub-optimality mean = "), std::string::npos) << tight.out;
  EXPECT_NE(tight.out.find("exceeds --max-suboptimality 1e-06"), std::string::npos) << tight.out;
  EXPECT_NE(tight.out.find("accuracy FAILED"), std::string::npos) << tight.out;
  const CommandResult p99 = test::Run(base + " --max-suboptimality-p99 1e-5");
  EXPECT_EQ(p99.exit_code, 1) << p99.out;
  EXPECT_NE(p99.out.find("FAIL  sub-optimality p99 = "), std::string::npos) << p99.out;
  const CommandResult force = test::Run(base + " --max-force-error 0");
  EXPECT_EQ(force.exit_code, 1) << force.out;
  EXPECT_NE(force.out.find("exceeds --max-force-error 0"), std::string::npos) << force.out;
  const CommandResult json = test::Run(base + " --json --max-suboptimality 1e-6");
  EXPECT_EQ(json.exit_code, 1);
  EXPECT_NE(json.out.find("\"pass\": false"), std::string::npos) << json.out;
}

// A sector typed in radians (0.785 for 45 degrees) makes the thrusters fight: generate warns with
// the amplification; the paper layout does not warn, and check prints the figure.
// Unit slips (issue 19): the issue's two examples warn naming the unit and exit 0; --strict exits 2
// and writes nothing; check of a slipped table warns likewise and --strict exits 2 before checking.
constexpr const char* kNAmongKn = R"(name: slipped
thrusters:
  - {name: aft-port,      x: -30.0, y: -6.0, mount_angle_deg: -135, max_swing_deg: 75, thrust_coefficient: 0.9, max_thrust: 150}
  - {name: aft-starboard, x: -30.0, y:  6.0, mount_angle_deg:  135, max_swing_deg: 75, thrust_coefficient: 0.9, max_thrust: 150}
  - {name: bow-port,      x:  28.0, y: -4.0, mount_angle_deg:  -45, max_swing_deg: 75, thrust_coefficient: 0.5, max_thrust: 100000}
  - {name: bow-starboard, x:  28.0, y:  4.0, mount_angle_deg:   45, max_swing_deg: 75, thrust_coefficient: 0.5, max_thrust: 150}
grid:
  X: {points: 3}
  Y: {points: 3}
  N: {points: 3}
)";

TEST(GenCliUnitSlips, WarnNamingTheUnitAndStrictExitsTwoWritingNothing) {
  std::string radians = kNAmongKn;
  radians.replace(radians.find("max_thrust: 100000"), 18, "max_thrust: 150");
  radians.replace(radians.find("mount_angle_deg:  135, max_swing_deg: 75"), 40,
                  "mount_angle_deg: 2.3562, max_swing_deg: 1.309");
  const struct {
    const char* file;
    std::vector<std::string> expect;
  } cases[] = {
      {"newtons.yaml",
       {"thrustlut generate: warning: newtons.yaml:5: thrusters[2] (\"bow-port\").max_thrust = 100000: 667x the median "
        "150"}},
      {"radians.yaml",
       {"thrustlut generate: warning: radians.yaml:4: thrusters[1] (\"aft-starboard\").mount_angle_deg, max_swing_deg "
        "= 2.3562, 1.309: both read as a multiple of 15 deg in radians"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    TempDir dir;
    WriteFile(dir / "newtons.yaml", kNAmongKn);
    WriteFile(dir / "radians.yaml", radians);
    PlantOutputs(dir);
    const CommandResult strict = InDir(dir, std::string("generate ") + c.file + " -o out.h5 --cpp out.hpp --strict");
    EXPECT_EQ(strict.exit_code, 2) << strict.out << strict.err;
    EXPECT_NE(strict.err.find("thrustlut generate: error: "), std::string::npos) << strict.err;
    EXPECT_NE(strict.err.find("an error with --strict (nothing written)"), std::string::npos) << strict.err;
    ExpectOutputsUntouched(dir, {"newtons.yaml", "radians.yaml"});
    // Without an existing output --strict creates none.
    const CommandResult fresh = InDir(dir, std::string("generate ") + c.file + " -o fresh.h5 --strict");
    EXPECT_EQ(fresh.exit_code, 2) << fresh.err;
    const std::vector<std::string> files = ListDir(dir.path());
    EXPECT_EQ(std::count(files.begin(), files.end(), "fresh.h5"), 0);

    const CommandResult warn = InDir(dir, std::string("generate ") + c.file + " -o slipped.h5 -q");
    EXPECT_EQ(warn.exit_code, 0) << warn.out << warn.err;
    for (const std::string& s : c.expect) EXPECT_NE(warn.err.find(s), std::string::npos) << warn.err;
    const CommandResult check = InDir(dir, "check slipped.h5");
    EXPECT_NE(check.err.find("thrustlut check: warning: slipped.h5 (stored layout slipped): thrusters["),
              std::string::npos)
        << check.err;
    const CommandResult check_strict = InDir(dir, "check slipped.h5 --strict");
    EXPECT_EQ(check_strict.exit_code, 2) << check_strict.out << check_strict.err;
    EXPECT_NE(check_strict.err.find("an error with --strict (not checked)"), std::string::npos) << check_strict.err;
    EXPECT_EQ(check_strict.out.find("PASS"), std::string::npos) << check_strict.out;
  }
}

TEST(GenCliUnitSlips, CommittedLayoutsGiveNoWarningEvenWithStrict) {
  TempDir dir;
  for (const char* name : {"kajiwara2009", "quad-azimuth-limited", "hexa-drillship-limited"}) {
    const std::string layout = Q(std::string(THRUSTLUT_SOURCE_DIR) + "/tables/layouts/" + name + ".yaml");
    const CommandResult r = InDir(dir, "generate " + layout + " -o t.h5 --grid-points 3 -q --strict");
    EXPECT_EQ(r.exit_code, 0) << name << r.err;
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << name << r.err;
    const CommandResult c = InDir(dir, "check t.h5 --strict --samples 5");
    EXPECT_EQ(c.exit_code, 0) << name << c.out << c.err;
    EXPECT_EQ(c.err.find("warning"), std::string::npos) << name << c.err;
  }
}

TEST(GenCliGenerate, AmplificationWarning) {
  TempDir dir;
  // The user guide's example layout (docs/user-guide.md#your-layout) with the aft sectors typed in
  // radians (45 deg as 0.785).
  const char* radians = R"(name: myship
thrusters:
  - {name: aft-port,      x: -30.0, y: -6.0, mount_angle_deg: 180, max_swing_deg: 0.785, thrust_coefficient: 0.9}
  - {name: aft-starboard, x: -30.0, y:  6.0, mount_angle_deg: 180, max_swing_deg: 0.785, thrust_coefficient: 0.9}
  - {name: bow,           x:  28.0, y:  0.0, mount_angle_deg:  90, max_swing_deg: 90, thrust_coefficient: 0.5}
grid:
  X: {min: -300, max: 300, points: 5}
  Y: {min: -200, max: 200, points: 5}
  N: {min: -6000, max: 6000, points: 5}
)";
  WriteFile(dir / "radians.yaml", radians);
  WriteFile(dir / "paper.yaml", test::kPaperYaml);
  const CommandResult bad = InDir(dir, "generate radians.yaml -o radians.h5 --grid-points 5");
  ASSERT_EQ(bad.exit_code, 0) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("warning: radians.yaml: a thruster gives up to"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("given in radians"), std::string::npos) << bad.err;
  EXPECT_NE(bad.out.find("amplification"), std::string::npos) << bad.out;
  const CommandResult good = InDir(dir, "generate paper.yaml -o paper.h5 --grid-points 5");
  ASSERT_EQ(good.exit_code, 0) << good.out << good.err;
  EXPECT_EQ(good.err.find("warning"), std::string::npos) << good.err;
  EXPECT_NE(good.out.find("amplification"), std::string::npos) << good.out;
  const CommandResult check = InDir(dir, "check radians.h5");
  EXPECT_NE(check.out.find("amplification"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("(extreme)"), std::string::npos) << check.out;
}

// ----------------------------------------------------------------------------------- allocate

struct CsvRow {
  std::vector<std::string> fields;
};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  return f;
}

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

double Parse(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  EXPECT_EQ(*end, '\0') << "'" << s << "' is not a full number";
  return v;
}

std::string ExpectedHeader(int n) {
  std::string h = "X,Y,N,status";
  for (int i = 1; i <= n; ++i) {
    const std::string s = std::to_string(i);
    h += ",T" + s + "x,T" + s + "y,thrust" + s + ",angle" + s + ",speed" + s;
  }
  return h + ",X_out,Y_out,N_out";
}

/// The tau sequence of the allocate tests: inside the box, outside it, tau = 0, non-finite.
std::vector<std::array<double, 3>> AllocateInputs() {
  std::mt19937_64 rng(kSeed);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<std::array<double, 3>> v;
  for (int k = 0; k < 40; ++k) v.push_back({u(-1, 1), u(-1, 1), u(-1, 1)});
  for (int k = 0; k < 10; ++k) v.push_back({u(-30, 30), u(-30, 30), u(-30, 30)});
  v.push_back({0.0, 0.0, 0.0});
  v.push_back({1.0, 0.0, 0.0});
  v.push_back({1e-300, -1e-310, 0.0});
  v.push_back({std::nan(""), 0.0, 0.0});
  v.push_back({HUGE_VAL, 1.0, 1.0});
  v.push_back({0.5, -HUGE_VAL, 0.25});
  return v;
}

std::string Csv(const std::vector<std::array<double, 3>>& rows) {
  std::string s = "X,Y,N\n";
  for (const auto& t : rows) s += Num(t[0]) + "," + Num(t[1]) + "," + Num(t[2]) + "\n";
  return s;
}

void CompareAllocateOutput(const std::string& out, const std::vector<std::array<double, 3>>& inputs, bool pinv) {
  std::cout << "seed " << kSeed << "\n";
  const Table table = LoadTable(KAJIWARA_H5);
  const TableView view = TableView::Create(table.Data());
  ASSERT_TRUE(view.valid());
  Allocator allocator(view);
  const int n = table.thrusters();
  const std::vector<std::string> lines = test::SplitLines(out);
  ASSERT_EQ(lines.size(), inputs.size() + 1) << out;
  EXPECT_EQ(lines[0], ExpectedHeader(n));
  int seen[6] = {0, 0, 0, 0, 0, 0};
  for (size_t k = 0; k < inputs.size(); ++k) {
    const std::vector<std::string> f = Split(lines[k + 1]);
    ASSERT_EQ(f.size(), static_cast<size_t>(7 + 5 * n)) << lines[k + 1];
    ThrusterCommand cmd[kMaxThrusters];
    double produced[3] = {0.0, 0.0, 0.0};
    const AllocStatus status = pinv ? allocator.AllocatePinv(inputs[k].data(), cmd)
                                    : allocator.Allocate(inputs[k].data(), cmd, produced);
    if (pinv) allocator.Produced(cmd, produced);
    for (int a = 0; a < 3; ++a) {
      EXPECT_TRUE(SameBits(Parse(f[static_cast<size_t>(4 + 5 * n + a)]), produced[a])) << "produced, " << lines[k + 1];
    }
    ++seen[static_cast<int>(status)];
    for (int a = 0; a < 3; ++a) {
      const double v = Parse(f[static_cast<size_t>(a)]);
      EXPECT_TRUE(SameBits(v, inputs[k][a]) || (std::isnan(v) && std::isnan(inputs[k][a]))) << lines[k + 1];
    }
    EXPECT_EQ(f[3], ToString(status)) << lines[k + 1];
    for (int i = 0; i < n; ++i) {
      const double want[5] = {cmd[i].tx, cmd[i].ty, cmd[i].thrust, cmd[i].theta, cmd[i].speed};
      for (int j = 0; j < 5; ++j) {
        const std::string& text = f[static_cast<size_t>(4 + 5 * i + j)];
        EXPECT_TRUE(SameBits(Parse(text), want[j])) << "row " << k + 2 << " thruster " << i + 1 << " field " << j
                                                    << ": printed " << text << ", runtime " << Num(want[j]);
      }
    }
  }
  if (!pinv) {
    EXPECT_GT(seen[static_cast<int>(AllocStatus::kOk)], 0);
    EXPECT_GT(seen[static_cast<int>(AllocStatus::kScaled)], 0);
  }
  EXPECT_EQ(seen[static_cast<int>(AllocStatus::kInvalid)], 3);
}

// Type fixed end to end (issue 33): generate, check, allocate; the CSV's thrust of a fixed unit is
// never negative, its angle column its mount. A tunnel whose reverse rating is below 1e-6 of its
// forward one is a unit slip pointing to the type (--strict: exit 2, nothing written).
TEST(GenCliFixed, GeneratesChecksAllocatesOneWayAndAVanishingReverseIsASlip) {
  TempDir dir;
  const std::string yaml = R"(name: corners
thrusters:
  - {name: fore-port, type: fixed, x: 0.3, y: -0.1, mount_angle_deg: 45, thrust_coefficient: 2, max_thrust: 1}
  - {name: fore-stbd, type: fixed, x: 0.3, y: 0.1, mount_angle_deg: -45, thrust_coefficient: 2, max_thrust: 0.8}
  - {name: aft-port, type: fixed, x: -0.3, y: -0.1, mount_angle_deg: 135, thrust_coefficient: 2, max_thrust: 0.6}
  - {name: aft-stbd, type: fixed, x: -0.35, y: 0.12, mount_angle_deg: -135, thrust_coefficient: 2, max_thrust: 0.4}
grid: {X: {points: 7}, Y: {points: 7}, N: {points: 7}}
)";
  WriteFile(dir / "corners.yaml", yaml);
  const CommandResult g = InDir(dir, "generate corners.yaml -o corners.h5 --cpp corners.hpp --strict");
  ASSERT_EQ(g.exit_code, 0) << g.out << g.err;
  const CommandResult c = InDir(dir, "check corners.h5 --layout corners.yaml");
  EXPECT_EQ(c.exit_code, 0) << c.out << c.err;
  std::string rows = "X,Y,N\n";
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (int k = 0; k < 200; ++k) rows += Num(u(rng)) + "," + Num(u(rng)) + "," + Num(0.2 * u(rng)) + "\n";
  const CommandResult a = InDir(dir, "allocate corners.h5", rows);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const std::vector<std::string> lines = test::SplitLines(a.out);
  ASSERT_EQ(lines.size(), 201u);
  const double mounts[4] = {45, -45, 135, -135};
  int ok = 0;
  for (size_t k = 1; k < lines.size(); ++k) {
    std::vector<std::string> f;
    std::stringstream in(lines[k]);
    for (std::string cell; std::getline(in, cell, ',');) f.push_back(cell);
    ASSERT_EQ(f.size(), 4u + 5u * 4u + 3u) << lines[k];
    ok += f[3] == "ok" ? 1 : 0;
    for (int i = 0; i < 4; ++i) {
      const double thrust = std::stod(f[4 + 5 * i + 2]);
      EXPECT_GE(thrust, 0.0) << lines[k];
      EXPECT_EQ(std::stod(f[4 + 5 * i + 1]), 0.0) << "no thrust across a fixed unit's axis: " << lines[k];
      EXPECT_NEAR(std::stod(f[4 + 5 * i + 3]), mounts[i] * std::acos(-1.0) / 180.0, 1e-15) << lines[k];
      EXPECT_NEAR(std::stod(f[4 + 5 * i + 4]), std::sqrt(thrust / 2.0), 1e-12) << "n = sqrt(T / k): " << lines[k];
    }
  }
  EXPECT_GT(ok, 20);

  // A tunnel rated 1e-7 of ahead in reverse: the slip names the unit and the type that fits.
  const std::string weak = R"(name: weak
thrusters:
  - {name: bow, type: tunnel, x: 10, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 100,
     max_reverse_thrust: 1e-5}
  - {name: stern, type: tunnel, x: -10, y: 0, mount_angle_deg: 90, thrust_coefficient: 1, max_thrust: 100}
  - {name: main, type: azimuth-360, x: -12, y: 0, mount_angle_deg: 0, thrust_coefficient: 1, max_thrust: 300}
grid: {X: {points: 5}, Y: {points: 5}, N: {points: 5}}
)";
  WriteFile(dir / "weak.yaml", weak);
  PlantOutputs(dir);
  const CommandResult strict = InDir(dir, "generate weak.yaml -o out.h5 --cpp out.hpp --strict");
  EXPECT_EQ(strict.exit_code, 2) << strict.err;
  EXPECT_NE(strict.err.find("thrustlut generate: error: weak.yaml:3: thrusters[0] (\"bow\").max_reverse_thrust = 1e-05: "
                            "1e-07 of its max_thrust 100 (below 1e-06: a unit slip? A unit that does not reverse is "
                            "type fixed)"),
            std::string::npos)
      << strict.err;
  ExpectOutputsUntouched(dir, {"corners.yaml", "corners.h5", "corners.hpp", "weak.yaml"});
}

TEST(GenCliAllocate, LutOutputRoundTripsBitForBitAgainstTheRuntime) {
  const auto inputs = AllocateInputs();
  const CommandResult r = test::Run(Exe() + " allocate " + Q(KAJIWARA_H5), Csv(inputs));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  CompareAllocateOutput(r.out, inputs, false);
  EXPECT_NE(r.out.find(",ok,"), std::string::npos);
  EXPECT_NE(r.out.find(",scaled,"), std::string::npos);
  EXPECT_NE(r.out.find(",invalid,"), std::string::npos);
}

TEST(GenCliAllocate, PinvOutputRoundTripsBitForBitAgainstTheRuntime) {
  const auto inputs = AllocateInputs();
  const CommandResult r = test::Run(Exe() + " allocate " + Q(KAJIWARA_H5) + " --method pinv", Csv(inputs));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  CompareAllocateOutput(r.out, inputs, true);
}

TEST(GenCliAllocate, QpAgreesWithTheExactOptimum) {
  std::cout << "seed " << kSeed << "\n";
  const Table table = LoadTable(KAJIWARA_H5);
  const test::Matrix A = test::ReferenceA(table.layout);
  const test::Matrix G = test::ReferenceG(table.layout);
  std::vector<std::array<double, 3>> inputs = AllocateInputs();
  inputs.resize(20);  // Ipopt costs ms per row
  const CommandResult r = test::Run(Exe() + " allocate " + Q(KAJIWARA_H5) + " --method qp", Csv(inputs));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = test::SplitLines(r.out);
  ASSERT_EQ(lines.size(), inputs.size() + 1);
  EXPECT_EQ(lines[0], ExpectedHeader(3));
  for (size_t k = 0; k < inputs.size(); ++k) {
    const std::vector<std::string> f = Split(lines[k + 1]);
    ASSERT_EQ(f.size(), 22u);
    EXPECT_EQ(f[3], "ok") << lines[k + 1];
    const Eigen::Vector3d tau(inputs[k][0], inputs[k][1], inputs[k][2]);
    const test::OracleAnswer o = test::BruteForce(A, G, tau);
    ASSERT_TRUE(o.feasible);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(Parse(f[static_cast<size_t>(4 + 5 * i)]), o.T(2 * i), kQpAgreement * std::fmax(1.0, tau.norm()))
          << lines[k + 1];
      EXPECT_NEAR(Parse(f[static_cast<size_t>(5 + 5 * i)]), o.T(2 * i + 1), kQpAgreement * std::fmax(1.0, tau.norm()))
          << lines[k + 1];
      EXPECT_NEAR(Parse(f[static_cast<size_t>(6 + 5 * i)]), o.T.segment(2 * i, 2).norm(),
                  kQpAgreement * std::fmax(1.0, tau.norm()));
    }
  }
}

TEST(GenCliAllocate, CellsTouchingInfeasibleNodesReportInfeasible) {
  TempDir dir;
  WriteFile(dir / "fwd.yaml", test::kInfeasibleYaml);
  ASSERT_EQ(InDir(dir, "generate fwd.yaml -o fwd.h5 --allow-infeasible --quiet --solver nlopt").exit_code, 0);
  const CommandResult r = test::Run(Exe() + " allocate " + Q(dir / "fwd.h5"), "X,Y,N\n-0.5,0,0\n0.8,0,0\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = test::SplitLines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(Split(lines[1])[3], "infeasible") << lines[1];
  EXPECT_EQ(Split(lines[2])[3], "ok") << lines[2];
}

TEST(GenCliAllocate, MalformedRowsAreReportedWithLineNumbersAndTheRunContinues) {
  const std::string input =
      "X,Y,N\n"          // 1
      "0.1,0.2,0.3\n"    // 2
      "1,2\n"            // 3: two fields
      "a,b,c\n"          // 4: not numbers
      "\n"               // 5: blank, skipped
      "0.4,-0.2,0.1\n"   // 6
      "1,2,3,\n"         // 7: four fields
      "0.5,0.5,x\n"      // 8
      "-0.3,0.1,0.0\n";  // 9
  const CommandResult r = test::Run(Exe() + " allocate " + Q(KAJIWARA_H5), input);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  for (const char* where : {"stdin:3:", "stdin:4:", "stdin:7:", "stdin:8:"}) {
    EXPECT_NE(r.err.find(where), std::string::npos) << where << " in:\n" << r.err;
  }
  EXPECT_EQ(r.err.find("stdin:2:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("stdin:9:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("4 malformed rows"), std::string::npos) << r.err;
  const std::vector<std::string> lines = test::SplitLines(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;  // header + rows 2, 6, 9
  EXPECT_EQ(lines[1].rfind("0.10000000000000001,0.20000000000000001,0.29999999999999999,ok,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[3].rfind("-0.29999999999999999,0.10000000000000001,0,ok,", 0), 0u) << lines[3];
}

TEST(GenCliAllocate, HeaderIsRequired) {
  const CommandResult wrong = test::Run(Exe() + " allocate " + Q(KAJIWARA_H5), "1,2,3\n4,5,6\n");
  EXPECT_EQ(wrong.exit_code, 2) << wrong.err;
  EXPECT_NE(wrong.err.find("stdin:1"), std::string::npos) << wrong.err;
  EXPECT_NE(wrong.err.find("X,Y,N"), std::string::npos) << wrong.err;
  const CommandResult empty = test::Run(Exe() + " allocate " + Q(KAJIWARA_H5), "");
  EXPECT_EQ(empty.exit_code, 2) << empty.err;
  EXPECT_NE(empty.err.find("header"), std::string::npos) << empty.err;
  const CommandResult spaced = test::Run(Exe() + " allocate " + Q(KAJIWARA_H5), " X, Y ,N\n0,0,0\n");
  EXPECT_EQ(spaced.exit_code, 0) << spaced.err;
  const CommandResult method = test::Run(Exe() + " allocate " + Q(KAJIWARA_H5) + " --method magic", "X,Y,N\n");
  EXPECT_EQ(method.exit_code, 2) << method.err;
  const CommandResult missing = test::Run(Exe() + " allocate /nonexistent/t.h5", "X,Y,N\n");
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_NE(missing.err.find("/nonexistent/t.h5"), std::string::npos) << missing.err;
}

// ------------------------------------------------------------------------------ help, version

// Subcommand names listed under "Subcommands:" in a CLI11 help text.
std::vector<std::string> Subcommands(const std::string& help) {
  std::vector<std::string> names;
  const size_t at = help.find("Subcommands:\n");
  if (at == std::string::npos) return names;
  std::istringstream in(help.substr(at + 13));
  std::string line;
  while (std::getline(in, line) && line.rfind("  ", 0) == 0) {
    std::istringstream words(line);
    std::string name;
    words >> name;
    names.push_back(name);
  }
  return names;
}

// Every subcommand, nested ones too (found from the help texts, so later ones are covered).
void ExpectHelpEverywhere(const std::string& prefix, int* count) {
  const CommandResult r = test::Run(Exe() + prefix + " --help");
  EXPECT_EQ(r.exit_code, 0) << prefix << ": " << r.err;
  EXPECT_NE(r.out.find("Usage: thrustlut" + prefix), std::string::npos) << r.out;
  ++*count;
  for (const std::string& sub : Subcommands(r.out)) ExpectHelpEverywhere(prefix + " " + sub, count);
}

TEST(GenCliHelp, EverySubcommandHasHelpAndVersionIsPrinted) {
  const CommandResult top = test::Run(Exe() + " --help");
  ASSERT_EQ(top.exit_code, 0);
  const std::vector<std::string> subs = Subcommands(top.out);
  for (const char* sub : {"generate", "check", "allocate"}) {
    EXPECT_NE(std::find(subs.begin(), subs.end(), sub), subs.end()) << sub << " missing from:\n" << top.out;
  }
  int count = 0;
  ExpectHelpEverywhere("", &count);
  EXPECT_GE(count, 4);
  const CommandResult gen = test::Run(Exe() + " generate --help");
  for (const char* opt :
       {"-o", "--cpp", "--solver", "--grid-points", "--jobs", "--allow-infeasible", "--no-continuation", "--quiet"}) {
    EXPECT_NE(gen.out.find(opt), std::string::npos) << opt;
  }
  const CommandResult v = test::Run(Exe() + " --version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out, "thrustlut " THRUSTLUT_PROJECT_VERSION "\n");
  EXPECT_EQ(test::Run(Exe()).exit_code, 2) << "a subcommand is required";
  EXPECT_EQ(test::Run(Exe() + " frobnicate").exit_code, 2);
}

}  // namespace
}  // namespace thrustlut
