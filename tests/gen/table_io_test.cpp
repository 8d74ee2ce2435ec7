// Table files (issue 2 §4): the HDF5 v1 writer and loader, the generated headers, and the
// loader's (and `thrustlut check`'s) refusal of broken files. Broken files are made with the HDF5
// C API, or by truncating / byte-editing a copy, in a TempDir.
#include "thrustlut/table_io.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "kajiwara2009.hpp"
#include "quad_azimuth.hpp"
#include "test_util.hpp"
#include "thrustlut/codegen.hpp"
#include "thrustlut/table_builder.hpp"

namespace thrustlut {
namespace {

using test::Q;
using test::TempDir;

// ------------------------------------------------------------------------ HDF5 editing helpers

class H5File {
 public:
  explicit H5File(const std::string& path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    id_ = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (id_ < 0) throw std::runtime_error("cannot open " + path + " for editing");
  }
  ~H5File() { H5Fclose(id_); }
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  hid_t id() const { return id_; }

  void SetStringAttribute(const char* name, const std::string& value) {
    if (H5Aexists(id_, name) > 0) H5Adelete(id_, name);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(id_, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* p = value.c_str();
    Check(H5Awrite(attr, type, &p), name);
    H5Aclose(attr);
    H5Sclose(space);
    H5Tclose(type);
  }

  void SetIntAttribute(const char* name, int value) {
    if (H5Aexists(id_, name) > 0) H5Adelete(id_, name);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(id_, name, H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT);
    Check(H5Awrite(attr, H5T_NATIVE_INT, &value), name);
    H5Aclose(attr);
    H5Sclose(space);
  }

  void Delete(const char* name) { Check(H5Ldelete(id_, name, H5P_DEFAULT), name); }
  void DeleteAttribute(const char* name) { Check(H5Adelete(id_, name), name); }

  template <typename T>
  std::vector<T> Read(const char* name, hid_t mem_type) {
    const hid_t ds = H5Dopen2(id_, name, H5P_DEFAULT);
    const hid_t space = H5Dget_space(ds);
    std::vector<T> v(static_cast<size_t>(H5Sget_simple_extent_npoints(space)));
    Check(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name);
    H5Sclose(space);
    H5Dclose(ds);
    return v;
  }

  /// Rewrites a dataset in place (HDF5 recomputes its checksum).
  template <typename T>
  void Write(const char* name, hid_t mem_type, const std::vector<T>& v) {
    const hid_t ds = H5Dopen2(id_, name, H5P_DEFAULT);
    Check(H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name);
    H5Dclose(ds);
  }

  /// Replaces a dataset by a new one of another shape or type (contiguous, no checksum).
  void Replace(const char* name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims, const void* data) {
    Delete(name);
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const hid_t ds = H5Dcreate2(id_, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    Check(H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
    H5Dclose(ds);
    H5Sclose(space);
  }

 private:
  static void Check(herr_t status, const char* what) {
    if (status < 0) throw std::runtime_error(std::string("HDF5 edit failed at ") + what);
  }
  hid_t id_ = -1;
};

/// File offset and size of the first chunk of a chunked dataset (per-node datasets have one chunk
/// per slice, the others one).
void ChunkLocation(const std::string& path, const char* name, haddr_t* offset, hsize_t* size) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  hsize_t chunks = 0;
  H5Dget_num_chunks(ds, space, &chunks);
  ASSERT_GE(chunks, 1u) << name;
  unsigned mask = 0;
  ASSERT_GE(H5Dget_chunk_info(ds, space, 0, nullptr, &mask, offset, size), 0);
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
}

void CopyFile(const std::string& from, const std::string& to) { test::WriteFile(to, test::ReadFile(from)); }

using test::ListDir;

std::string LoadError(const std::string& path) {
  try {
    LoadTable(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// --------------------------------------------------------------------------------- round trip

Table BuildSmall(const char* yaml, const char* source, bool allow_infeasible) {
  Layout layout = ParseLayout(yaml, source);
  BuildOptions o;
  o.solver = SolverKind::kActiveSet;
  o.jobs = 1;
  o.allow_infeasible = allow_infeasible;
  return BuildTable(layout, o, nullptr);
}

template <typename T>
void ExpectSameBits(const std::vector<T>& a, const std::vector<T>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(T)), 0) << what;
}

void ExpectSameBits(const RowMatrix& a, const RowMatrix& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())), 0) << what;
}

void ExpectSameTable(const Table& a, const Table& b) {
  EXPECT_EQ(a.layout.name, b.layout.name);
  EXPECT_EQ(a.layout.description, b.layout.description);
  EXPECT_EQ(a.generator, b.generator);
  EXPECT_EQ(a.solver, b.solver);
  EXPECT_EQ(a.layout_sha256, b.layout_sha256);
  ASSERT_EQ(a.layout.thrusters.size(), b.layout.thrusters.size());
  for (size_t i = 0; i < a.layout.thrusters.size(); ++i) {
    const Thruster& x = a.layout.thrusters[i];
    const Thruster& y = b.layout.thrusters[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.x, y.x);
    EXPECT_EQ(x.y, y.y);
    EXPECT_EQ(x.mount_angle, y.mount_angle);
    EXPECT_EQ(x.max_swing, y.max_swing);
    EXPECT_EQ(x.thrust_coefficient, y.thrust_coefficient);
  }
  const std::pair<const GridAxis*, const GridAxis*> axes[3] = {
      {&a.layout.grid.X, &b.layout.grid.X}, {&a.layout.grid.Y, &b.layout.grid.Y}, {&a.layout.grid.N, &b.layout.grid.N}};
  for (const auto& [p, q] : axes) {
    EXPECT_EQ(p->min, q->min);
    EXPECT_EQ(p->max, q->max);
    EXPECT_EQ(p->points, q->points);
  }
  ExpectSameBits(a.A, b.A, "A");
  ExpectSameBits(a.P, b.P, "P");
  ExpectSameBits(a.V2, b.V2, "V2");
  ExpectSameBits(a.G, b.G, "G");
  ExpectSameBits(a.axis_x, b.axis_x, "axis X");
  ExpectSameBits(a.axis_y, b.axis_y, "axis Y");
  ExpectSameBits(a.axis_n, b.axis_n, "axis N");
  ExpectSameBits(a.c, b.c, "c");
  ExpectSameBits(a.status, b.status, "status");
  ExpectSameBits(a.path, b.path, "path");
  ExpectSameBits(a.iterations, b.iterations, "iterations");
  ExpectSameBits(a.objective, b.objective, "objective");
  ExpectSameBits(a.max_violation, b.max_violation, "max_violation");
  ExpectSameBits(a.kkt_residual, b.kkt_residual, "kkt_residual");
  ExpectSameBits(a.mount_angle, b.mount_angle, "mount_angle");
  ExpectSameBits(a.max_swing, b.max_swing, "max_swing");
  ExpectSameBits(a.thrust_coefficient, b.thrust_coefficient, "thrust_coefficient");
}

struct BuiltCase {
  const char* name;
  const char* yaml;
  bool allow_infeasible;
};

void PrintTo(const BuiltCase& c, std::ostream* os) { *os << c.name; }

class GenTableIoRoundTrip : public ::testing::TestWithParam<BuiltCase> {};

TEST_P(GenTableIoRoundTrip, EveryDatasetAndAttributeReadsBackEqual) {
  const Table t = BuildSmall(GetParam().yaml, "layout.yaml", GetParam().allow_infeasible);
  TempDir dir;
  const std::string path = dir / "t.h5";
  WriteTable(t, path);
  EXPECT_EQ(ListDir(dir.path()), std::vector<std::string>{"t.h5"}) << "no temporary file left behind";
  const Table back = LoadTable(path);
  ExpectSameTable(t, back);
  EXPECT_EQ(back.layout.source, "t.h5");
  if (GetParam().allow_infeasible) {
    EXPECT_GT(std::count(back.status.begin(), back.status.end(), std::int8_t{1}), 0)
        << "the case must store infeasible nodes";
  }
}

TEST_P(GenTableIoRoundTrip, SameTableWrittenTwiceGivesTheSameBytes) {
  const Table t = BuildSmall(GetParam().yaml, "layout.yaml", GetParam().allow_infeasible);
  TempDir dir;
  WriteTable(t, dir / "a.h5");
  WriteTable(t, dir / "b.h5");
  const std::string a = test::ReadFile(dir / "a.h5");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == test::ReadFile(dir / "b.h5"));
  // Built again from scratch (new worker process, new solver): the same bytes too.
  WriteTable(BuildSmall(GetParam().yaml, "layout.yaml", GetParam().allow_infeasible), dir / "c.h5");
  EXPECT_TRUE(a == test::ReadFile(dir / "c.h5"));
}

INSTANTIATE_TEST_SUITE_P(Layouts, GenTableIoRoundTrip,
                         ::testing::Values(BuiltCase{"paper", test::kPaperYaml, false},
                                           BuiltCase{"quad", test::kQuadYaml, false},
                                           BuiltCase{"infeasible", test::kInfeasibleYaml, true}),
                         [](const auto& p) { return std::string(p.param.name); });

TEST(GenTableIo, LoadingAndRewritingTheBuildTableReproducesItsBytes) {
  for (const char* path : {KAJIWARA_H5, QUAD_H5}) {
    const Table t = LoadTable(path);
    TempDir dir;
    WriteTable(t, dir / "again.h5");
    EXPECT_TRUE(test::ReadFile(path) == test::ReadFile(dir / "again.h5")) << path;
  }
}

// Raw HDF5 view of the file: the names, types, attributes and filters issue 2 §4 fixes.
TEST(GenTableIo, FileFollowsFormatVersion2) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(KAJIWARA_H5, H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  auto string_attr = [](hid_t obj, const char* name) {
    const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) return std::string("<missing>");
    const hid_t type = H5Aget_type(a);
    // Strings are fixed-length, NUL-terminated UTF-8 (no global heap: docs/formats.md#strings).
    std::string value = "<not a fixed-length NUL-terminated UTF-8 string>";
    if (H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) == 0 && H5Tget_strpad(type) == H5T_STR_NULLTERM &&
        H5Tget_cset(type) == H5T_CSET_UTF8) {
      std::vector<char> buf(H5Tget_size(type) + 1, '\0');
      H5Aread(a, type, buf.data());
      value = buf.data();
    }
    H5Tclose(type);
    H5Aclose(a);
    return value;
  };
  EXPECT_EQ(string_attr(f, "format"), "thrustlut-table");
  EXPECT_EQ(string_attr(f, "layout_name"), "kajiwara2009");
  EXPECT_EQ(string_attr(f, "generator"), "thrustlut " THRUSTLUT_PROJECT_VERSION);
  EXPECT_EQ(string_attr(f, "solver"), "ipopt");
  EXPECT_EQ(string_attr(f, "saturation_policy"), "direction");
  EXPECT_EQ(string_attr(f, "objective"), "quadratic");
  {
    const hid_t g = H5Gopen2(f, "/grid", H5P_DEFAULT);
    EXPECT_EQ(string_attr(g, "kind"), "box");
    H5Gclose(g);
  }
  const Table t = LoadTable(KAJIWARA_H5);
  EXPECT_EQ(string_attr(f, "layout_sha256"), LayoutSha256(t.layout));
  {
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    const hid_t type = H5Aget_type(a);
    EXPECT_EQ(H5Tget_class(type), H5T_INTEGER);
    int v = 0;
    H5Aread(a, H5T_NATIVE_INT, &v);
    EXPECT_EQ(v, 2);
    H5Tclose(type);
    H5Aclose(a);
  }
  struct Expect {
    const char* name;
    H5T_class_t cls;
    size_t size;
    std::vector<hsize_t> dims;
    const char* units;  // nullptr: dimensionless, no attribute required
  };
  const hsize_t n = 3, m = 3, k = 33;
  const std::vector<Expect> datasets = {
      {"/layout/names", H5T_STRING, 0, {n}, nullptr},
      {"/layout/x", H5T_FLOAT, 8, {n}, "m"},
      {"/layout/y", H5T_FLOAT, 8, {n}, "m"},
      {"/layout/mount_angle", H5T_FLOAT, 8, {n}, "rad"},
      {"/layout/max_swing", H5T_FLOAT, 8, {n}, "rad"},
      {"/layout/thrust_coefficient", H5T_FLOAT, 8, {n}, "N/(rev/s)^2"},
      {"/layout/max_thrust", H5T_FLOAT, 8, {n}, "N"},
      {"/layout/idle_thrust", H5T_FLOAT, 8, {n}, "N"},
      {"/layout/chords", H5T_INTEGER, 4, {n}, nullptr},
      {"/allocation/A", H5T_FLOAT, 8, {3, 2 * n}, nullptr},
      {"/allocation/P", H5T_FLOAT, 8, {2 * n, 3}, nullptr},
      {"/allocation/V2", H5T_FLOAT, 8, {2 * n, m}, nullptr},
      {"/allocation/G", H5T_FLOAT, 8, {2 * n, 2 * n}, nullptr},
      {"/allocation/h", H5T_FLOAT, 8, {2 * n}, "N"},
      {"/grid/X", H5T_FLOAT, 8, {k}, "N"},
      {"/grid/Y", H5T_FLOAT, 8, {k}, "N"},
      {"/grid/N", H5T_FLOAT, 8, {k}, "N m"},
      {"/table/T", H5T_FLOAT, 8, {k, k, k, 2 * n}, "N"},
      {"/table/status", H5T_INTEGER, 1, {k, k, k}, nullptr},
      {"/table/scale", H5T_FLOAT, 8, {k, k, k}, nullptr},
      {"/table/target", H5T_FLOAT, 8, {k, k, k, 3}, "N, N, N m"},
      {"/table/max_violation", H5T_FLOAT, 8, {k, k, k}, "N"},
      {"/table/kkt_residual", H5T_FLOAT, 8, {k, k, k}, "N"},
      {"/table/iterations", H5T_INTEGER, 4, {k, k, k}, nullptr},
  };
  for (const Expect& e : datasets) {
    const hid_t ds = H5Dopen2(f, e.name, H5P_DEFAULT);
    ASSERT_GE(ds, 0) << e.name;
    const hid_t type = H5Dget_type(ds);
    EXPECT_EQ(H5Tget_class(type), e.cls) << e.name;
    if (e.size != 0) {
      EXPECT_EQ(H5Tget_size(type), e.size) << e.name;
    }
    if (e.cls != H5T_STRING) {
      EXPECT_EQ(H5Tget_order(type), H5T_ORDER_LE) << e.name;
    }
    const hid_t space = H5Dget_space(ds);
    std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    EXPECT_EQ(dims, e.dims) << e.name;
    if (e.units != nullptr) {
      EXPECT_EQ(string_attr(ds, "units"), e.units) << e.name;
    }
    if (e.cls != H5T_STRING) {
      // Fletcher-32 on every numeric dataset, so that corruption is detected on reading.
      const hid_t dcpl = H5Dget_create_plist(ds);
      bool fletcher = false;
      for (int i = 0; i < H5Pget_nfilters(dcpl); ++i) {
        unsigned flags = 0;
        size_t nelem = 0;
        unsigned config = 0;
        fletcher = fletcher || H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &nelem, nullptr, 0, nullptr,
                                              &config) == H5Z_FILTER_FLETCHER32;
      }
      EXPECT_TRUE(fletcher) << e.name;
      H5Pclose(dcpl);
    }
    H5Sclose(space);
    H5Tclose(type);
    H5Dclose(ds);
  }
  H5Fclose(f);
  // Grid axes strictly increasing; tau = 0 on the grid (33 points on [-1, 1]).
  for (const auto* axis : {&t.axis_x, &t.axis_y, &t.axis_n}) {
    for (size_t i = 1; i < axis->size(); ++i) EXPECT_LT((*axis)[i - 1], (*axis)[i]);
    EXPECT_EQ((*axis)[16], 0.0);
  }
}

// ------------------------------------------------------------------------ generated headers

// The header compiled into this test against the HDF5 file of the same build, bit for bit.
template <typename T, size_t N>
void ExpectHeaderArray(const T (&array)[N], const T* data, size_t count, const char* what) {
  ASSERT_EQ(N, count) << what;
  EXPECT_EQ(std::memcmp(array, data, sizeof(T) * N), 0) << what;
}

std::vector<double> Positions(const Table& t, bool y) {
  std::vector<double> v;
  for (const Thruster& th : t.layout.thrusters) v.push_back(y ? th.y : th.x);
  return v;
}

template <size_t N>
void ExpectNames(const char* const (&names)[N], const Table& t) {
  ASSERT_EQ(N, t.layout.thrusters.size());
  for (size_t i = 0; i < N; ++i) EXPECT_EQ(std::string(names[i]), t.layout.thrusters[i].name) << i;
}

// Every array of a generated header (namespace alias H) bit-equal to table t; the sizes come from
// the header's own array types.
#define EXPECT_HEADER_MATCHES_TABLE(H, t)                                                                   \
  do {                                                                                                      \
    ExpectHeaderArray(H::kT, (t).T.data(), (t).T.size(), "kT");                                             \
    ExpectHeaderArray(H::kP, (t).P.data(), static_cast<size_t>((t).P.size()), "kP");                        \
    ExpectHeaderArray(H::kA, (t).A.data(), static_cast<size_t>((t).A.size()), "kA");                        \
    ExpectHeaderArray(H::kMaxThrust, (t).max_thrust.data(), (t).max_thrust.size(), "kMaxThrust");           \
    ExpectHeaderArray(H::kIdleThrust, (t).idle_thrust.data(), (t).idle_thrust.size(), "kIdleThrust");       \
    ExpectHeaderArray(H::kAxisX, (t).axis_x.data(), (t).axis_x.size(), "kAxisX");                           \
    ExpectHeaderArray(H::kAxisY, (t).axis_y.data(), (t).axis_y.size(), "kAxisY");                           \
    ExpectHeaderArray(H::kAxisN, (t).axis_n.data(), (t).axis_n.size(), "kAxisN");                           \
    ExpectHeaderArray(H::kStatus, (t).status.data(), (t).status.size(), "kStatus");                         \
    ExpectHeaderArray(H::kMountAngle, (t).mount_angle.data(), (t).mount_angle.size(), "kMountAngle");       \
    ExpectHeaderArray(H::kMaxSwing, (t).max_swing.data(), (t).max_swing.size(), "kMaxSwing");               \
    ExpectHeaderArray(H::kThrustCoefficient, (t).thrust_coefficient.data(), (t).thrust_coefficient.size(), \
                      "kThrustCoefficient");                                                                \
    ExpectHeaderArray(H::kThrusterX, Positions((t), false).data(), (t).layout.thrusters.size(), "kThrusterX"); \
    ExpectHeaderArray(H::kThrusterY, Positions((t), true).data(), (t).layout.thrusters.size(), "kThrusterY");  \
    ExpectNames(H::kThrusterNames, (t));                                                                    \
  } while (false)

TEST(GenHeader, CompiledKajiwaraHeaderIsBitEqualToItsHdf5File) {
  namespace h = thrustlut::tables::kajiwara2009;
  const Table t = LoadTable(KAJIWARA_H5);
  EXPECT_EQ(h::kFormatVersion, 2);
  EXPECT_STREQ(h::kLayoutName, "kajiwara2009");
  EXPECT_EQ(std::string(h::kLayoutSha256), t.layout_sha256);
  EXPECT_EQ(h::kThrusters, t.thrusters());
  EXPECT_EQ(static_cast<size_t>(h::kSizeX), t.axis_x.size());
  EXPECT_EQ(static_cast<size_t>(h::kSizeY), t.axis_y.size());
  EXPECT_EQ(static_cast<size_t>(h::kSizeN), t.axis_n.size());
  EXPECT_HEADER_MATCHES_TABLE(h, t);
  // kTable points at those arrays.
  EXPECT_EQ(h::kTable.T, h::kT);
  EXPECT_EQ(h::kTable.P, h::kP);
  EXPECT_EQ(h::kTable.A, h::kA);
  EXPECT_EQ(h::kTable.status, h::kStatus);
  EXPECT_EQ(h::kTable.thrusters, 3);
  EXPECT_EQ(h::kTable.size_x, 33);
  TableCheck check;
  EXPECT_TRUE(TableView::Create(h::kTable, &check).valid()) << ToString(check.error) << " " << check.field;
}

TEST(GenHeader, CompiledQuadHeaderIsBitEqualToItsHdf5File) {
  namespace h = thrustlut::tables::quad_azimuth;
  const Table t = LoadTable(QUAD_H5);
  EXPECT_STREQ(h::kLayoutName, "quad-azimuth");
  EXPECT_EQ(std::string(h::kLayoutSha256), t.layout_sha256);
  EXPECT_EQ(h::kThrusters, 4);
  EXPECT_HEADER_MATCHES_TABLE(h, t);
}

std::string Sibling(const char* h5, const char* extension) {
  std::string s = h5;
  return s.substr(0, s.size() - 3) + extension;
}

TEST(GenHeader, HeadersGeneratedFromTheLoadedFileEqualTheBuildHeaders) {
  Table t = LoadTable(KAJIWARA_H5);
  t.layout.source = "kajiwara2009.yaml";  // the banner names the layout file the build used
  const std::string cpp = GenerateCppHeader(t);
  EXPECT_TRUE(cpp == test::ReadFile(Sibling(KAJIWARA_H5, ".hpp"))) << "C++ header differs";
  EXPECT_TRUE(GenerateCHeader(t) == test::ReadFile(Sibling(KAJIWARA_H5, ".h"))) << "C header differs";
  const std::string banner =
      "// Generated by thrustlut " THRUSTLUT_PROJECT_VERSION " from kajiwara2009.yaml (sha256 " + t.layout_sha256 +
      "). Do not edit.\n";
  EXPECT_EQ(cpp.substr(0, banner.size()), banner);
  EXPECT_NE(cpp.find("#pragma once"), std::string::npos);
  EXPECT_NE(cpp.find("namespace thrustlut::tables::kajiwara2009 {"), std::string::npos);
  EXPECT_EQ(GenerateCppHeader(t), cpp) << "no timestamp: the same table gives the same text";
}

// ------------------------------------------------------------------------ loader refusals

struct Breakage {
  const char* name;
  std::function<void(const std::string& path)> apply;
  std::vector<std::string> expect;  // besides the file path
};

void PrintTo(const Breakage& b, std::ostream* os) { *os << b.name; }

std::vector<Breakage> Breakages() {
  std::vector<Breakage> v;
  v.push_back({"WrongFormat",
               [](const std::string& p) { H5File(p).SetStringAttribute("format", "some-other-table"); },
               {"attribute 'format'", "some-other-table", "must be 'thrustlut-table'"}});
  v.push_back({"WrongFormatVersion",
               [](const std::string& p) { H5File(p).SetIntAttribute("format_version", 7); },
               {"attribute 'format_version'", "is 7", "versions 1 and 2"}});
  v.push_back({"MissingFormatVersion",
               [](const std::string& p) { H5File(p).DeleteAttribute("format_version"); },
               {"attribute 'format_version'", "missing"}});
  v.push_back({"MissingDataset",
               [](const std::string& p) { H5File(p).Delete("/table/kkt_residual"); },
               {"/table/kkt_residual", "dataset missing"}});
  v.push_back({"MissingGroup",
               [](const std::string& p) { H5File(p).Delete("/allocation"); },
               {"/allocation/A", "dataset missing"}});
  v.push_back({"WrongShapeStatus",
               [](const std::string& p) {
                 const std::vector<std::int8_t> s(17 * 17 * 16, 0);
                 H5File(p).Replace("/table/status", H5T_STD_I8LE, H5T_NATIVE_INT8, {17, 17, 16}, s.data());
               },
               {"/table/status", "shape [17][17][16] must be [17][17][17]"}});
  v.push_back({"WrongShapeP",
               [](const std::string& p) {
                 const std::vector<double> m(8 * 2, 0.0);
                 H5File(p).Replace("/allocation/P", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {8, 2}, m.data());
               },
               {"/allocation/P", "shape [8][2] must be [8][3]"}});
  v.push_back({"WrongTypeT",
               [](const std::string& p) {
                 const std::vector<float> c(17 * 17 * 17 * 8, 0.0f);
                 H5File(p).Replace("/table/T", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {17, 17, 17, 8}, c.data());
               },
               {"/table/T", "must be float64"}});
  v.push_back({"NanInT",
               [](const std::string& p) {
                 H5File f(p);
                 std::vector<double> c = f.Read<double>("/table/T", H5T_NATIVE_DOUBLE);
                 c[1234] = std::nan("");
                 f.Write("/table/T", H5T_NATIVE_DOUBLE, c);
               },
               {"/table/T", "element 1234", "nan", "must be finite"}});
  v.push_back({"MaxThrustZero",
               [](const std::string& p) {
                 H5File f(p);
                 std::vector<double> t = f.Read<double>("/layout/max_thrust", H5T_NATIVE_DOUBLE);
                 t[1] = 0.0;
                 f.Write("/layout/max_thrust", H5T_NATIVE_DOUBLE, t);
               },
               {"/layout/max_thrust", "element 1", "must be > 0"}});
  v.push_back({"SaturatedWithoutLimits",
               [](const std::string& p) {
                 H5File f(p);
                 std::vector<std::int8_t> s = f.Read<std::int8_t>("/table/status", H5T_NATIVE_INT8);
                 s[42] = 2;
                 f.Write("/table/status", H5T_NATIVE_INT8, s);
               },
               {"/table/status", "element 42 is 2", "needs a thruster with max_thrust"}});
  v.push_back({"UnknownSaturationPolicy",
               [](const std::string& p) { H5File(p).SetStringAttribute("saturation_policy", "sideways"); },
               {"attribute 'saturation_policy'", "sideways", "yaw-first or least-squares"}});
  v.push_back({"InfinityInV2",
               [](const std::string& p) {
                 H5File f(p);
                 std::vector<double> m = f.Read<double>("/allocation/V2", H5T_NATIVE_DOUBLE);
                 m[7] = -HUGE_VAL;
                 f.Write("/allocation/V2", H5T_NATIVE_DOUBLE, m);
               },
               {"/allocation/V2", "element 7", "must be finite"}});
  v.push_back({"LayoutChanged",
               [](const std::string& p) {
                 H5File f(p);
                 std::vector<double> x = f.Read<double>("/layout/x", H5T_NATIVE_DOUBLE);
                 x[0] += 1e-3;
                 f.Write("/layout/x", H5T_NATIVE_DOUBLE, x);
               },
               {"attribute 'layout_sha256'", "hashes to", "layout was changed"}});
  v.push_back({"HashOfAnotherLayout",
               [](const std::string& p) {
                 H5File(p).SetStringAttribute("layout_sha256", LayoutSha256(test::ParseFixture(test::kPaper)));
               },
               {"attribute 'layout_sha256'", "hashes to"}});
  v.push_back({"AxisNotIncreasing",
               [](const std::string& p) {
                 H5File f(p);
                 std::vector<double> x = f.Read<double>("/grid/Y", H5T_NATIVE_DOUBLE);
                 std::swap(x[3], x[4]);
                 f.Write("/grid/Y", H5T_NATIVE_DOUBLE, x);
               },
               {"/grid/Y", "strictly increasing", "element 4"}});
  v.push_back({"UnknownStatusCode",
               [](const std::string& p) {
                 H5File f(p);
                 std::vector<std::int8_t> s = f.Read<std::int8_t>("/table/status", H5T_NATIVE_INT8);
                 s[99] = 7;
                 f.Write("/table/status", H5T_NATIVE_INT8, s);
               },
               {"/table/status", "element 99 is 7"}});
  v.push_back({"SwingOutOfRange",
               [](const std::string& p) {
                 H5File f(p);
                 std::vector<double> s = f.Read<double>("/layout/max_swing", H5T_NATIVE_DOUBLE);
                 s[2] = 4.0;
                 f.Write("/layout/max_swing", H5T_NATIVE_DOUBLE, s);
               },
               {"/layout", "max_swing_deg", "(0, 180]"}});
  v.push_back({"Truncated",
               [](const std::string& p) {
                 const std::string bytes = test::ReadFile(p);
                 test::WriteFile(p, bytes.substr(0, bytes.size() / 2));
               },
               {"truncated"}});
  v.push_back({"TruncatedByOneByte",
               [](const std::string& p) {
                 const std::string bytes = test::ReadFile(p);
                 test::WriteFile(p, bytes.substr(0, bytes.size() - 1));
               },
               {"truncated"}});
  v.push_back({"FlippedByteInT",
               [](const std::string& p) {
                 haddr_t offset = 0;
                 hsize_t size = 0;
                 ChunkLocation(p, "/table/T", &offset, &size);
                 std::string bytes = test::ReadFile(p);
                 ASSERT_LT(offset + size, bytes.size());
                 bytes[offset + size / 2] = static_cast<char>(bytes[offset + size / 2] ^ 0x10);
                 test::WriteFile(p, bytes);
               },
               {"/table/T", "checksum mismatch"}});
  v.push_back({"FlippedByteInP",
               [](const std::string& p) {
                 haddr_t offset = 0;
                 hsize_t size = 0;
                 ChunkLocation(p, "/allocation/P", &offset, &size);
                 std::string bytes = test::ReadFile(p);
                 bytes[offset + 3] = static_cast<char>(bytes[offset + 3] ^ 0x01);
                 test::WriteFile(p, bytes);
               },
               {"/allocation/P", "checksum mismatch"}});
  v.push_back(
      {"NotHdf5", [](const std::string& p) { test::WriteFile(p, "name: kajiwara2009\n"); }, {"not an HDF5 file"}});
  // A small file that declares 2^37 grid points (1 TiB of doubles) in a chunked dataset without
  // data: the default limit refuses it before allocating.
  v.push_back({"DeclaresATebibyteAxis",
               [](const std::string& p) {
                 H5File f(p);
                 f.Delete("/grid/X");
                 const hsize_t dims[1] = {hsize_t{1} << 37};
                 const hsize_t chunk[1] = {1024};
                 const hid_t space = H5Screate_simple(1, dims, nullptr);
                 const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
                 H5Pset_chunk(dcpl, 1, chunk);
                 const hid_t ds = H5Dcreate2(f.id(), "/grid/X", H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
                 ASSERT_GE(ds, 0);
                 H5Dclose(ds);
                 H5Pclose(dcpl);
                 H5Sclose(space);
               },
               {"/grid/X", "declares [137438953472] elements of 8 bytes", "more than the loader's limit of 4294967296",
                "--max-table-bytes"}});
  // The storage checks made before HDF5 reads a dataset (HDF5 1.10 sizes its chunk buffers from
  // what the file claims): a filter the writer never uses, and a chunk shorter than its shape.
  v.push_back({"DeflateFilter",
               [](const std::string& p) {
                 H5File f(p);
                 const std::vector<double> m = f.Read<double>("/allocation/P", H5T_NATIVE_DOUBLE);
                 f.Delete("/allocation/P");
                 const hsize_t dims[2] = {8, 3};
                 const hid_t space = H5Screate_simple(2, dims, nullptr);
                 const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
                 H5Pset_chunk(dcpl, 2, dims);
                 H5Pset_deflate(dcpl, 6);
                 const hid_t ds = H5Dcreate2(f.id(), "/allocation/P", H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
                 ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.data()), 0);
                 H5Dclose(ds);
                 H5Pclose(dcpl);
                 H5Sclose(space);
               },
               {"/allocation/P", "a filter other than one Fletcher-32 checksum"}});
  v.push_back({"ChunkShorterThanItsShape",
               [](const std::string& p) {
                 H5File f(p);
                 // The raw chunk of /allocation/P (8 x 3 doubles + checksum), written 8 bytes short.
                 const std::vector<char> raw(8 * 3 * 8 + 4 - 8, 0);
                 const hid_t ds = H5Dopen2(f.id(), "/allocation/P", H5P_DEFAULT);
                 const hsize_t origin[2] = {0, 0};
                 ASSERT_GE(H5Dwrite_chunk(ds, H5P_DEFAULT, 0, origin, raw.size(), raw.data()), 0);
                 H5Dclose(ds);
               },
               {"/allocation/P", "chunk 0 stores 188 bytes, its shape [8][3] needs 196", "corrupted chunk index"}});
  return v;
}

class GenTableIoRefusal : public ::testing::TestWithParam<Breakage> {};

TEST_P(GenTableIoRefusal, LoadTableRefusesNamingFileAndObject) {
  TempDir dir;
  const std::string path = dir / "broken.h5";
  CopyFile(QUAD_H5, path);
  ASSERT_EQ(LoadError(path), "") << "the copy must load before it is broken";
  GetParam().apply(path);
  const std::string what = LoadError(path);
  ASSERT_NE(what, "") << "broken file accepted";
  EXPECT_EQ(what.rfind(path, 0), 0u) << "message must start with the file: " << what;
  for (const std::string& s : GetParam().expect)
    EXPECT_NE(what.find(s), std::string::npos) << "want '" << s << "' in: " << what;
}

INSTANTIATE_TEST_SUITE_P(Files, GenTableIoRefusal, ::testing::ValuesIn(Breakages()),
                         [](const auto& p) { return std::string(p.param.name); });

TEST(GenTableIo, EachRefusalHasItsOwnMessage) {
  TempDir dir;
  std::set<std::string> messages;
  const std::vector<Breakage> all = Breakages();
  for (const Breakage& b : all) {
    if (std::string(b.name) == "TruncatedByOneByte") continue;  // the same defect as Truncated
    const std::string path = dir / "broken.h5";                 // same path, so messages differ by what they say
    CopyFile(QUAD_H5, path);
    b.apply(path);
    const std::string what = LoadError(path);
    EXPECT_TRUE(messages.insert(what.substr(path.size())).second) << b.name << " repeats: " << what;
  }
}

TEST(GenTableIo, DefaultLoadOptionsAreValid) {
  std::string why;
  EXPECT_TRUE(LoadOptions().IsValid(&why)) << why;
  LoadOptions zero;
  zero.max_bytes = 0;
  EXPECT_FALSE(zero.IsValid(&why));
  EXPECT_NE(why.find("max_bytes = 0"), std::string::npos) << why;
}

TEST(GenTableIo, LoaderRefusesATableBeyondItsLimitBeforeReadingIt) {
  // The quad table: 17^3 nodes of 4 thrusters, 8 x (8 + 5 + 3 + 1 + 3) + 6 = 166 bytes per node.
  const Table t = LoadTable(QUAD_H5);
  const std::uint64_t need = static_cast<std::uint64_t>(t.nodes()) * 166;
  LoadOptions just;
  just.max_bytes = need;
  EXPECT_EQ(LoadTable(QUAD_H5, just).nodes(), t.nodes()) << "a limit of exactly what it needs loads";
  LoadOptions small;
  small.max_bytes = need - 1;
  try {
    LoadTable(QUAD_H5, small);
    ADD_FAILURE() << "a table beyond the limit was loaded";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(QUAD_H5, 0), 0u) << what;
    for (const std::string& s : {std::string("/table: the grid"), " x 166 bytes = " + std::to_string(need) + " bytes",
                                 "more than the loader's limit of " + std::to_string(need - 1) + " bytes",
                                 std::string("--max-table-bytes")}) {
      EXPECT_NE(what.find(s), std::string::npos) << "want '" << s << "' in: " << what;
    }
  }
}

TEST(GenTableIo, CheckAndAllocateTakeMaxTableBytes) {
  const test::CommandResult ok = test::Run(Q(test::Exe()) + " check " + Q(QUAD_H5) + " --max-table-bytes 1G");
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
  const test::CommandResult c = test::Run(Q(test::Exe()) + " check " + Q(QUAD_H5) + " --max-table-bytes 1K");
  // A file the loader refuses is bad input: exit 2, the reason on stderr (docs/cli.md).
  EXPECT_EQ(c.exit_code, 2) << c.out << c.err;
  EXPECT_NE(c.err.find("more than the loader's limit of 1024 bytes"), std::string::npos) << c.err;
  const test::CommandResult a =
      test::Run(Q(test::Exe()) + " allocate " + Q(QUAD_H5) + " --max-table-bytes 1K", "0.1,0.1,0.1\n");
  EXPECT_EQ(a.exit_code, 2) << a.out << a.err;
  EXPECT_NE(a.err.find("--max-table-bytes"), std::string::npos) << a.err;
  const test::CommandResult bad = test::Run(Q(test::Exe()) + " check " + Q(QUAD_H5) + " --max-table-bytes lots");
  EXPECT_EQ(bad.exit_code, 2) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("--max-table-bytes = 'lots'"), std::string::npos) << bad.err;
}

// Fixed-length strings in every file written; variable-length ones (older files, other writers)
// still load by default and are refused, before HDF5 reads them, with LoadOptions::untrusted.
TEST(GenTableIo, UntrustedRefusesVariableLengthStringsBeforeReadingThem) {
  LoadOptions untrusted;
  untrusted.untrusted = true;
  EXPECT_EQ(LoadTable(QUAD_H5, untrusted).nodes(), LoadTable(QUAD_H5).nodes()) << "a table written now loads";
  TempDir dir;
  const std::string path = dir / "vlen.h5";
  CopyFile(QUAD_H5, path);
  H5File(path).SetStringAttribute("generator", "thrustlut 0.1.0");  // variable-length, as older writers
  EXPECT_EQ(LoadTable(path).generator, "thrustlut 0.1.0") << "the default loader reads variable-length strings";
  try {
    LoadTable(path, untrusted);
    ADD_FAILURE() << "a variable-length string was read with untrusted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    for (const std::string& want : {path + ": attribute 'generator': is a variable-length string", std::string("--untrusted")}) {
      EXPECT_NE(what.find(want), std::string::npos) << "want '" << want << "' in: " << what;
    }
  }
  const std::string v1 = std::string(THRUSTLUT_SOURCE_DIR) + "/tests/gen/data/v1/quad-azimuth-7.h5";
  EXPECT_GT(LoadTable(v1).nodes(), 0);
  const test::CommandResult c = test::Run(Q(test::Exe()) + " check " + Q(v1) + " --untrusted");
  EXPECT_EQ(c.exit_code, 2) << c.out << c.err;
  EXPECT_NE(c.err.find("attribute 'format': is a variable-length string"), std::string::npos) << c.err;
}

TEST(GenTableIo, WriterUsesSmallChunkIndexNodesAndFixedStrings) {
  const hid_t f = H5Fopen(QUAD_H5, H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t fcpl = H5Fget_create_plist(f);
  unsigned k = 0;
  ASSERT_GE(H5Pget_istore_k(fcpl, &k), 0);
  EXPECT_EQ(k, 2u) << "chunk-index B-tree nodes hold 2k entries, written at full size";
  H5Pclose(fcpl);
  const hid_t ds = H5Dopen2(f, "/layout/names", H5P_DEFAULT);
  const hid_t type = H5Dget_type(ds);
  EXPECT_EQ(H5Tis_variable_str(type), 0) << "/layout/names must be fixed-length strings";
  H5Tclose(type);
  H5Dclose(ds);
  H5Fclose(f);
}

// Inputs the table_loader fuzzer found (tests/fuzz/corpus/table_loader/regression-*): each is refused
// with its reason, before HDF5 reads past a buffer (chunk) or the view would refuse it (axis).
TEST(GenTableIo, FuzzerFindingsAreRefused) {
  const std::string corpus = std::string(THRUSTLUT_SOURCE_DIR) + "/tests/fuzz/corpus/table_loader/";
  const std::pair<const char*, const char*> cases[] = {
      {"regression-chunk-larger-than-dataset", "/table/T: chunk shape [1][3][32771][8] must lie within the shape [3][3][3][8]"},
      {"regression-axis-span-overflow", "span max - min must be finite"}};
  for (const auto& [file, want] : cases) {
    LoadOptions untrusted;
    untrusted.untrusted = true;
    for (const LoadOptions& o : {LoadOptions(), untrusted}) {
      try {
        LoadTable(corpus + file, o);
        ADD_FAILURE() << file << " loaded";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << file << ": " << e.what();
      }
    }
  }
}

TEST(GenTableIo, ContiguousDatasetsOfTheRightSizeLoad) {
  // Another writer (h5py, MATLAB) may store datasets contiguous and without checksums.
  TempDir dir;
  const std::string path = dir / "contiguous.h5";
  CopyFile(QUAD_H5, path);
  {
    H5File f(path);
    const std::vector<double> p = f.Read<double>("/allocation/P", H5T_NATIVE_DOUBLE);
    f.Replace("/allocation/P", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {8, 3}, p.data());
  }
  EXPECT_EQ(LoadError(path), "");
}

// The isolated reader (LoadOptions::isolate, part of --untrusted): a child process loads first.
LoadOptions Isolated(double seconds = 60.0) {
  LoadOptions o;
  o.isolate = true;
  o.isolate_seconds = seconds;
  return o;
}

std::string LoadError(const std::string& path, const LoadOptions& options) {
  try {
    LoadTable(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GenTableIo, IsolatedReaderLoadsTheSameTable) {
  const Table direct = LoadTable(QUAD_H5);
  const Table isolated = LoadTable(QUAD_H5, Isolated());
  EXPECT_EQ(isolated.nodes(), direct.nodes());
  EXPECT_EQ(isolated.T, direct.T);
  EXPECT_EQ(isolated.layout_sha256, direct.layout_sha256);
  LoadOptions bad = Isolated(0.0);
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("isolate_seconds = 0"), std::string::npos) << why;
}

// Every broken file of the refusal list gets the same message from both readers.
TEST(GenTableIo, IsolatedReaderRefusesWithTheDirectReadersMessages) {
  TempDir dir;
  for (const Breakage& b : Breakages()) {
    const std::string path = dir / "broken.h5";
    CopyFile(QUAD_H5, path);
    b.apply(path);
    EXPECT_EQ(LoadError(path, Isolated()), LoadError(path)) << b.name;
  }
  EXPECT_EQ(LoadError("/nonexistent/t.h5", Isolated()), LoadError("/nonexistent/t.h5"));
}

// Two files that HDF5 1.10.8 itself cannot read (tests/fuzz/hdf5-findings/): one crashes it
// (SIGSEGV in a release build; under ASan the child reports and aborts), one makes it loop for
// ever. Loaded in this process they would end the test; isolated, each is an InputError.
TEST(GenTableIo, IsolatedReaderTurnsHdf5CrashesAndHangsIntoRefusals) {
  const std::string findings = std::string(THRUSTLUT_SOURCE_DIR) + "/tests/fuzz/hdf5-findings/";
  const std::string crash = LoadError(findings + "h5hg-read-vlen-attribute", Isolated());
  EXPECT_NE(crash.find("crashed the isolated reader"), std::string::npos) << crash;
  EXPECT_EQ(crash.rfind(findings, 0), 0u) << "the message starts with the file: " << crash;
  const std::string hang = LoadError(findings + "h5hg-protect-hang-vlen-attribute", Isolated(2.0));
  EXPECT_NE(hang.find("did not finish reading the file within 2 s"), std::string::npos) << hang;
  // --untrusted refuses both before HDF5 reads their variable-length strings.
  for (const char* f : {"h5hg-read-vlen-attribute", "h5hg-protect-hang-vlen-attribute"}) {
    const test::CommandResult c = test::Run(Q(test::Exe()) + " check " + Q(findings + f) + " --untrusted");
    EXPECT_EQ(c.exit_code, 2) << f << c.out << c.err;
    EXPECT_NE(c.err.find("variable-length string"), std::string::npos) << f << c.err;
  }
}

// Every input known to crash or hang HDF5 1.10.8 itself (tests/fuzz/hdf5-findings/, the fuzzers'
// findings inside the library) is refused by `check --untrusted`: exit 2 with the file's name,
// never a signal or a hang; the two that crash it outright in every build are refused as crashes.
TEST(GenTableIo, UntrustedRefusesEveryKnownHdf5Crasher) {
  const std::string dir = std::string(THRUSTLUT_SOURCE_DIR) + "/tests/fuzz/hdf5-findings";
  int files = 0;
  for (const std::string& name : ListDir(dir)) {
    if (name == "README.md") continue;
    ++files;
    const std::string path = dir + "/" + name;
    const test::CommandResult c = test::Run("timeout 120 " + Q(test::Exe()) + " check " + Q(path) + " --untrusted");
    EXPECT_EQ(c.exit_code, 2) << name << ": " << c.out << c.err;
    // (In a sanitized build the child's sanitizer report comes first on stderr.)
    EXPECT_NE(c.err.find("thrustlut: error: " + path + ": "), std::string::npos) << name << ": " << c.err;
    if (name.rfind("sigfpe-", 0) == 0 || name.rfind("sigsegv-", 0) == 0) {
      EXPECT_NE(c.err.find("crashed the isolated reader"), std::string::npos) << name << ": " << c.err;
    }
  }
  EXPECT_GE(files, 14);  // every file in the folder: a finding removed by mistake shows here
}

TEST(GenTableIo, MissingFileIsRefusedWithItsName) {
  const std::string what = LoadError("/nonexistent/t.h5");
  EXPECT_NE(what.find("/nonexistent/t.h5"), std::string::npos) << what;
}

// ------------------------------------------------------------------ `thrustlut check` refusals

class GenCheckRefusal : public ::testing::TestWithParam<Breakage> {};

// A file the loader refuses is bad input (docs/cli.md): exit 2 with the loader's reason on stderr;
// exit 1 is for tables that load and then fail a check.
TEST_P(GenCheckRefusal, CheckExitsTwoWithTheReason) {
  TempDir dir;
  const std::string path = dir / "broken.h5";
  CopyFile(QUAD_H5, path);
  GetParam().apply(path);
  const test::CommandResult r = test::Run(Q(test::Exe()) + " check " + Q(path));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  const std::string all = r.err;
  EXPECT_NE(all.find("thrustlut: error: " + path), std::string::npos) << all;
  EXPECT_EQ(r.out.find("table OK"), std::string::npos) << r.out;
  for (const std::string& s : GetParam().expect)
    EXPECT_NE(all.find(s), std::string::npos) << "want '" << s << "' in: " << all;
}

std::vector<Breakage> CheckBreakages() {
  std::vector<Breakage> v;
  for (const Breakage& b : Breakages()) {
    const std::string n = b.name;
    if (n == "WrongFormatVersion" || n == "LayoutChanged" || n == "HashOfAnotherLayout" || n == "WrongFormat") {
      v.push_back(b);
    }
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(Files, GenCheckRefusal, ::testing::ValuesIn(CheckBreakages()),
                         [](const auto& p) { return std::string(p.param.name); });

// Files the loader accepts (finite, consistent shapes, valid checksums) but whose content is wrong:
// `check` recomputes and re-solves, and must fail them.
TEST(GenCheck, FailsAStoredNodeMovedOffItsOptimum) {
  TempDir dir;
  const std::string path = dir / "t.h5";
  CopyFile(QUAD_H5, path);
  {
    // Node 2000 moved along the null space (column 1 of V2): still exact in force, no longer optimal.
    H5File f(path);
    std::vector<double> t = f.Read<double>("/table/T", H5T_NATIVE_DOUBLE);
    const std::vector<double> v2 = f.Read<double>("/allocation/V2", H5T_NATIVE_DOUBLE);
    for (int r = 0; r < 8; ++r) t[8 * 2000 + r] += 1e-6 * v2[5 * r + 1];
    f.Write("/table/T", H5T_NATIVE_DOUBLE, t);
  }
  ASSERT_EQ(LoadError(path), "");
  const test::CommandResult r = test::Run(Q(test::Exe()) + " check " + Q(path));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("FAIL  stored nodes satisfy KKT"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("table FAILED the check"), std::string::npos) << r.out;
}

TEST(GenCheck, FailsAPThatIsNotThePseudoinverse) {
  TempDir dir;
  const std::string path = dir / "t.h5";
  CopyFile(QUAD_H5, path);
  {
    H5File f(path);
    std::vector<double> p = f.Read<double>("/allocation/P", H5T_NATIVE_DOUBLE);
    p[4] *= 1.0 + 1e-9;
    f.Write("/allocation/P", H5T_NATIVE_DOUBLE, p);
  }
  const test::CommandResult r = test::Run(Q(test::Exe()) + " check " + Q(path));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("FAIL  P is the pseudoinverse"), std::string::npos) << r.out;
}

TEST(GenCheck, FailsAV2ThatIsNotOrthonormal) {
  TempDir dir;
  const std::string path = dir / "t.h5";
  CopyFile(QUAD_H5, path);
  {
    H5File f(path);
    std::vector<double> v2 = f.Read<double>("/allocation/V2", H5T_NATIVE_DOUBLE);
    for (double& x : v2) x *= 1.0 + 1e-9;
    f.Write("/allocation/V2", H5T_NATIVE_DOUBLE, v2);
  }
  const test::CommandResult r = test::Run(Q(test::Exe()) + " check " + Q(path));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("FAIL  V2^T V2 = I"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace thrustlut
