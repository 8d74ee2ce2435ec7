// The table file writer (docs/formats.md): the header groups at once, the per-node datasets slice
// by slice, so that generation never holds the whole table.
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "hdf5_handle.hpp"
#include "thrustlut/atomic_file.hpp"
#include "thrustlut/table_io.hpp"
#include "thrustlut/failure_set.hpp"
#include "thrustlut/table_set.hpp"

namespace thrustlut {
namespace {

using table_io_internal::Dims;
using table_io_internal::Handle;

// Half the entries of a chunk-index B-tree node (HDF5's "istore_k"; its default is 32).
constexpr unsigned kChunkIndexK = 2;

// The system error behind the current HDF5 error stack, if any ("errno = 27, error message = 'File
// too large'" from the file driver), else the innermost HDF5 message; empty without an error.
std::string Hdf5Reason() {
  std::string reason;
  auto walk = [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
    auto* out = static_cast<std::string*>(data);
    std::string desc = e->desc != nullptr ? e->desc : "";
    // The file driver's text: "... errno = 27, error message = 'File too large', buf = ...".
    const size_t errno_at = desc.find("errno = ");
    const size_t text_at = desc.find("error message = '");
    if (errno_at != std::string::npos && text_at != std::string::npos) {
      const size_t end = desc.find('\'', text_at + 17);
      desc = "errno " + desc.substr(errno_at + 8, desc.find(',', errno_at) - errno_at - 8) + ": " +
             desc.substr(text_at + 17, end == std::string::npos ? std::string::npos : end - text_at - 17);
    }
    if (out->empty() || (desc.find("errno") != std::string::npos && out->find("errno") == std::string::npos)) {
      *out = desc;
    }
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &reason);
  return reason;
}

class Writer {
 public:
  Writer(const std::string& temp, const std::string& target) : target_(target), file_(-1, H5Fclose) {
    // After a failed write (a full disk, EFBIG) HDF5 1.10.8 cannot close the file and crashes when
    // its atexit handler closes it again (H5F__close_cb): skip that handler. Every file we open is
    // closed by us; this only has effect before HDF5's first call in the process (the generator).
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    // No modification times anywhere: the same table gives the same bytes.
    Check(H5Pset_obj_track_times(fcpl.get(), 0), "file properties");
    // Chunk-index B-tree nodes of 2 * kChunkIndexK entries instead of HDF5's 64: a node is written at
    // full size however few chunks it holds, and at 64 entries the index was three quarters of a
    // small table's bytes. Readable by every HDF5 since 1.6 (superblock version 1).
    Check(H5Pset_istore_k(fcpl.get(), kChunkIndexK), "file properties");
    file_.reset(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT));
    if (!file_.ok()) throw std::runtime_error(target_ + ": cannot create HDF5 file " + temp + " (" + Hdf5Reason() + ")");
  }

  hid_t file() const { return file_.get(); }

  // Every name below is taken relative to the prefix (a group path such as "/tables/0", or "" for
  // the file's root): a combination set holds one table per group (docs/formats.md#combination-sets).
  void SetPrefix(const std::string& prefix) {
    prefix_ = prefix;
    if (!prefix.empty()) Group("");
  }
  // Enters `group` below the present prefix (creating it) and returns the prefix to go back to.
  std::string Enter(const std::string& group) {
    std::string outer = prefix_;
    SetPrefix(outer + group);
    return outer;
  }
  // Back to a prefix Enter returned (its group exists).
  void Leave(const std::string& outer) { prefix_ = outer; }
  std::string Path(const std::string& name) const { return prefix_ + name; }
  // The object a table's root attributes go on: the prefix group, or the file.
  Handle Root() const {
    if (prefix_.empty()) return Handle(H5Iinc_ref(file()) >= 0 ? file() : -1, H5Idec_ref);
    return Handle(H5Gopen2(file(), prefix_.c_str(), H5P_DEFAULT), H5Gclose);
  }

  void Check(herr_t status, const std::string& what) const {
    if (status < 0) {
      const std::string reason = Hdf5Reason();
      throw std::runtime_error(target_ + ": HDF5 write failed at " + what + (reason.empty() ? "" : " (" + reason + ")"));
    }
  }

  void Group(const std::string& relative) {
    const std::string name = Path(relative);
    Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
    Check(H5Pset_obj_track_times(gcpl.get(), 0), name);
    Handle g(H5Gcreate2(file(), name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
    if (!g.ok()) throw std::runtime_error(target_ + ": cannot create group " + name);
  }

  // Strings are fixed-length (NUL-terminated UTF-8, the longest value's length + 1): a
  // variable-length string lives in HDF5's global heap, whose reader in HDF5 1.10 a crafted file can
  // make read out of bounds (docs/formats.md#strings). Every reader of this format reads both kinds.
  Handle FixedStringType(size_t longest, const char* name) const {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    Check(H5Tset_size(type.get(), longest + 1), name);
    Check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), name);
    Check(H5Tset_cset(type.get(), H5T_CSET_UTF8), name);
    return type;
  }

  void StringAttribute(hid_t obj, const char* name, const std::string& value) {
    Handle type = FixedStringType(value.size(), name);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attr(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    Check(attr.ok() ? H5Awrite(attr.get(), type.get(), value.c_str()) : -1, name);
  }

  void IntAttribute(hid_t obj, const char* name, int value) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attr(H5Acreate2(obj, name, H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    Check(attr.ok() ? H5Awrite(attr.get(), H5T_NATIVE_INT, &value) : -1, name);
  }

  // A chunked dataset with a Fletcher-32 checksum, so corruption is detected on reading.
  void Dataset(const char* relative, hid_t file_type, hid_t mem_type, const Dims& dims, const void* data,
               const char* units) {
    const std::string full = Path(relative);
    const char* name = full.c_str();
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    Check(H5Pset_obj_track_times(dcpl.get(), 0), name);
    // An empty dataset (V2 and c of a layout whose null space is {0}: docs/formats.md) has no chunk
    // to checksum: it is stored contiguous, its shape all there is to read.
    const bool empty = std::find(dims.begin(), dims.end(), hsize_t{0}) != dims.end();
    if (!empty) {
      Check(H5Pset_chunk(dcpl.get(), static_cast<int>(dims.size()), dims.data()), name);
      Check(H5Pset_fletcher32(dcpl.get()), name);
    }
    Handle ds(H5Dcreate2(file(), name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
    Check(ds.ok() ? H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : -1, name);
    if (units != nullptr) StringAttribute(ds.get(), "units", units);
  }

  void Doubles(const char* name, const Dims& dims, const double* data, const char* units) {
    Dataset(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, data, units);
  }

  void Strings(const char* relative, const std::vector<std::string>& values) {
    const std::string full = Path(relative);
    const char* name = full.c_str();
    size_t longest = 0;
    for (const auto& v : values) longest = std::max(longest, v.size());
    Handle type = FixedStringType(longest, name);
    const size_t width = longest + 1;
    std::vector<char> packed(values.size() * width, '\0');
    for (size_t k = 0; k < values.size(); ++k) std::copy(values[k].begin(), values[k].end(), packed.begin() + k * width);
    const Dims dims = {values.size()};
    Handle space(H5Screate_simple(1, dims.data(), nullptr), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    Check(H5Pset_obj_track_times(dcpl.get(), 0), name);
    Handle ds(H5Dcreate2(file(), name, type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
    Check(ds.ok() ? H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()) : -1, name);
  }

  void Close() {
    const hid_t id = file_.get();
    file_.release();
    Check(H5Fclose(id), "close");
  }

 private:
  std::string target_;
  Handle file_;
  std::string prefix_;
};

// The header groups, in the order they go to the file (the order is part of the bytes). A new
// section of the format (another table in the file) joins as one more step here.

void WriteRootAttributes(const Table& t, Writer& w) {
  const Handle root_handle = w.Root();
  const hid_t root = root_handle.get();
  w.StringAttribute(root, "format", kTableFormatName);
  w.IntAttribute(root, "format_version", kTableFormatVersion);
  w.StringAttribute(root, "layout_name", t.layout.name);
  w.StringAttribute(root, "layout_description", t.layout.description);
  w.StringAttribute(root, "layout_sha256", LayoutSha256(t.layout));
  w.StringAttribute(root, "generator", t.generator);
  w.StringAttribute(root, "solver", t.solver);
  w.StringAttribute(root, "objective", ToString(t.layout.objective.kind));
  w.StringAttribute(root, "saturation_policy", ToString(t.layout.saturation));
  w.IntAttribute(root, "polygon_chords", t.layout.polygon_chords);
}

void WriteLayoutGroup(const Table& t, Writer& w) {
  const hsize_t n = static_cast<hsize_t>(t.thrusters());
  w.Group("/layout");
  std::vector<std::string> names;
  std::vector<double> x, y;
  for (const Thruster& th : t.layout.thrusters) {
    names.push_back(th.name);
    x.push_back(th.x);
    y.push_back(th.y);
  }
  std::vector<double> mount, swing, k, tmax, idle;
  for (const Thruster& th : t.layout.thrusters) {
    mount.push_back(th.mount_angle);
    swing.push_back(th.max_swing);
    k.push_back(th.thrust_coefficient);
    tmax.push_back(th.max_thrust);
    idle.push_back(th.idle_thrust);
  }
  std::vector<std::int32_t> chords(t.chords.begin(), t.chords.end());
  w.Strings("/layout/names", names);
  w.Doubles("/layout/x", {n}, x.data(), "m");
  w.Doubles("/layout/y", {n}, y.data(), "m");
  w.Doubles("/layout/mount_angle", {n}, mount.data(), "rad");
  w.Doubles("/layout/max_swing", {n}, swing.data(), "rad");
  w.Doubles("/layout/thrust_coefficient", {n}, k.data(), "N/(rev/s)^2");
  w.Doubles("/layout/max_thrust", {n}, tmax.data(), "N");
  w.Doubles("/layout/idle_thrust", {n}, idle.data(), "N");
  w.Dataset("/layout/chords", H5T_STD_I32LE, H5T_NATIVE_INT32, {n}, chords.data(), nullptr);
  // The least-squares policy's weights (docs/formats.md): only with that policy.
  if (t.layout.saturation == SaturationPolicy::kLeastSquares) {
    w.Doubles("/layout/saturation_weights", {3}, t.layout.saturation_weights.data(), nullptr);
  }
  // Objectives (docs/allocation.md#objectives): written only when used, so that a quadratic,
  // unweighted table has the bytes it always had.
  if (t.layout.weighted()) w.Doubles("/layout/weight", {n}, t.weight.data(), nullptr);
  if (t.layout.swing_weighted()) w.Doubles("/layout/swing_weight", {n}, t.swing_weight.data(), nullptr);
  // Thruster types (docs/allocation.md#thruster-types): only when some thruster is not an azimuth.
  if (t.layout.typed()) {
    std::vector<std::int8_t> type;
    std::vector<double> reverse, efficiency;
    for (const Thruster& th : t.layout.thrusters) {
      type.push_back(static_cast<std::int8_t>(th.type));
      reverse.push_back(th.max_reverse_thrust);
      efficiency.push_back(th.reverse_efficiency);
    }
    w.Dataset("/layout/type", H5T_STD_I8LE, H5T_NATIVE_INT8, {n}, type.data(), nullptr);
    w.Doubles("/layout/max_reverse_thrust", {n}, reverse.data(), "N");
    w.Doubles("/layout/reverse_efficiency", {n}, efficiency.data(), nullptr);
  }
}

void WriteObjectiveGroup(const Table& t, Writer& w) {
  if (t.layout.objective.kind != ObjectiveKind::kBiased) return;
  const hsize_t n = static_cast<hsize_t>(t.thrusters());
  w.Group("/objective");
  const double bias = t.layout.objective.bias;
  w.Doubles("/objective/bias", {1}, &bias, "N");
  w.Doubles("/objective/bias_pattern", {n, 2}, t.bias_pattern.data(), nullptr);
  if (!t.layout.objective.pattern.empty()) {
    w.Doubles("/objective/layout_pattern", {n, 2}, t.layout.objective.pattern.data(), nullptr);
  }
  if (t.is_bias_shells()) w.Doubles("/objective/bias_reference", {1}, &t.bias_reference, "N");
}

void WriteAllocationGroup(const Table& t, Writer& w) {
  const hsize_t n = static_cast<hsize_t>(t.thrusters());
  const hsize_t m = static_cast<hsize_t>(t.null_dim());
  const hsize_t rows = static_cast<hsize_t>(t.G.rows());
  w.Group("/allocation");
  w.Doubles("/allocation/A", {3, 2 * n}, t.A.data(), nullptr);
  w.Doubles("/allocation/P", {2 * n, 3}, t.P.data(), nullptr);
  w.Doubles("/allocation/V2", {2 * n, m}, t.V2.data(), nullptr);
  w.Doubles("/allocation/G", {rows, 2 * n}, t.G.data(), nullptr);
  w.Doubles("/allocation/h", {rows}, t.h.data(), "N");
}

// Returns the shape of the per-node datasets: the box grid's (X, Y, N) or the shells' (face, i, j, k).
Dims WriteGridGroup(const Table& t, Writer& w) {
  w.Group("/grid");
  {
    Handle g(H5Gopen2(w.file(), w.Path("/grid").c_str(), H5P_DEFAULT), H5Gclose);
    // Capacity shells are a kind of their own in the file: a loader that does not know them refuses
    // the kind ("must be box or shells") instead of reading their levels as cube norms.
    w.StringAttribute(g.get(), "kind", t.is_capacity_shells() ? "capacity-shells" : ToString(t.layout.grid.kind));
    if (t.is_shells()) w.StringAttribute(g.get(), "face_spacing", t.layout.grid.equiangular ? "equiangular" : "uniform");
    if (t.is_bias_shells()) w.StringAttribute(g.get(), "radial", "bias-ratio");
    if (t.is_capacity_shells()) w.StringAttribute(g.get(), "radial", "capacity-fraction");
  }
  // Box: the node values; shells: the layout's {min, max} per axis (the scale is max(|min|, max)).
  w.Doubles("/grid/X", {t.axis_x.size()}, t.axis_x.data(), "N");
  w.Doubles("/grid/Y", {t.axis_y.size()}, t.axis_y.data(), "N");
  w.Doubles("/grid/N", {t.axis_n.size()}, t.axis_n.data(), "N m");
  if (!t.is_shells()) return {t.axis_x.size(), t.axis_y.size(), t.axis_n.size()};
  w.Doubles("/grid/face", {t.face_axis.size()}, t.face_axis.data(), nullptr);
  w.Doubles("/grid/shells", {t.shells.size()}, t.shells.data(), nullptr);
  w.Doubles("/grid/scale", {3}, t.scale_axes, "N, N, N m");
  if (t.is_capacity_shells()) {
    w.Doubles("/grid/capacity", {6, t.face_axis.size(), t.face_axis.size()}, t.capacity.data(), nullptr);
  }
  return {6, t.face_axis.size(), t.face_axis.size(), t.shells.size()};
}

// One per-node dataset being written slice by slice.
struct SliceDataset {
  Handle ds{-1, H5Dclose};
  hid_t mem_type = -1;
  Dims dims;      // whole dataset
  hsize_t width;  // values per node (T: 2n, target: 3, others 1)
};

// A table's per-node datasets, written slice by slice into `w` (below its prefix).
struct NodeDatasets {
  explicit NodeDatasets(Writer* writer) : w(*writer) {}
  Writer& w;
  long slices = 0;
  long next = 0;
  hsize_t slice_nodes = 0;
  int thrusters = 0;
  SliceDataset T, status, scale, target, path, iterations, objective, max_violation, kkt_residual;

  // The /table group: every per-node dataset, one chunk per slice (the first dimension is the slice).
  void CreateNodeDatasets(const Table& t, const Dims& nodes) {
    slices = t.slices();
    slice_nodes = static_cast<hsize_t>(t.slice_nodes());
    thrusters = t.thrusters();
    const hsize_t n = static_cast<hsize_t>(thrusters);
    w.Group("/table");
    Create(&T, "/table/T", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 2 * n, "N");
    Create(&status, "/table/status", H5T_STD_I8LE, H5T_NATIVE_INT8, nodes, 1, nullptr);
    Create(&scale, "/table/scale", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 1, nullptr);
    Create(&target, "/table/target", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 3, "N, N, N m");
    Create(&path, "/table/path", H5T_STD_I8LE, H5T_NATIVE_INT8, nodes, 1, nullptr);
    Create(&iterations, "/table/iterations", H5T_STD_I32LE, H5T_NATIVE_INT32, nodes, 1, nullptr);
    Create(&objective, "/table/objective", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 1, "N^2");
    Create(&max_violation, "/table/max_violation", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 1, "N");
    Create(&kkt_residual, "/table/kkt_residual", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 1, "N");
  }

  // A per-node dataset of shape nodes (+ width), one chunk per slice, with a Fletcher-32 checksum.
  void Create(SliceDataset* d, const char* name, hid_t file_type, hid_t mem, const Dims& nodes, hsize_t width,
              const char* units) {
    d->dims = nodes;
    if (width > 1) d->dims.push_back(width);
    d->mem_type = mem;
    d->width = width;
    Dims chunk = d->dims;
    chunk[0] = 1;
    Handle space(H5Screate_simple(static_cast<int>(d->dims.size()), d->dims.data(), nullptr), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    w.Check(H5Pset_obj_track_times(dcpl.get(), 0), name);
    w.Check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), name);
    w.Check(H5Pset_fletcher32(dcpl.get()), name);
    d->ds.reset(H5Dcreate2(w.file(), w.Path(name).c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    if (!d->ds.ok()) w.Check(-1, name);
    if (units != nullptr) w.StringAttribute(d->ds.get(), "units", units);
  }

  void Write(SliceDataset* d, const char* name, long s, const void* data, size_t size) {
    if (size != slice_nodes * d->width) w.Check(-1, std::string(name) + " (slice of the wrong size)");
    Handle file_space(H5Dget_space(d->ds.get()), H5Sclose);
    Dims start(d->dims.size(), 0);
    Dims count = d->dims;
    start[0] = static_cast<hsize_t>(s);
    count[0] = 1;
    w.Check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), name);
    Handle mem_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
    w.Check(H5Dwrite(d->ds.get(), d->mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, data), name);
  }

  void WriteSlice(long s, const TableSlice& x) {
    if (s != next || s >= slices) w.Check(-1, "slice " + std::to_string(s) + " (out of order)");
    Write(&T, "/table/T", s, x.T.data(), x.T.size());
    Write(&status, "/table/status", s, x.status.data(), x.status.size());
    Write(&scale, "/table/scale", s, x.scale.data(), x.scale.size());
    Write(&target, "/table/target", s, x.target.data(), x.target.size());
    Write(&path, "/table/path", s, x.path.data(), x.path.size());
    Write(&iterations, "/table/iterations", s, x.iterations.data(), x.iterations.size());
    Write(&objective, "/table/objective", s, x.objective.data(), x.objective.size());
    Write(&max_violation, "/table/max_violation", s, x.max_violation.data(), x.max_violation.size());
    Write(&kkt_residual, "/table/kkt_residual", s, x.kkt_residual.data(), x.kkt_residual.size());
    // The first slice goes to the file at once, whoever writes (a flush changes where HDF5 places
    // later blocks, so it is part of every writer's sequence and the bytes stay the same).
    if (s == 0) w.Check(H5Fflush(w.file(), H5F_SCOPE_GLOBAL), "flush");
    ++next;
  }

  void Close() {
    if (next != slices) w.Check(-1, "close (" + std::to_string(slices - next) + " slices not written)");
    for (SliceDataset* x : {&T, &status, &scale, &target, &path, &iterations, &objective, &max_violation, &kkt_residual}) {
      const hid_t id = x->ds.get();
      x->ds.release();
      w.Check(H5Dclose(id), "close");
    }
  }
};

// Everything of one table: header groups, then the per-node datasets (below w's prefix).
void WriteHeader(const Table& t, Writer& w, NodeDatasets* nodes) {
  WriteRootAttributes(t, w);
  WriteLayoutGroup(t, w);
  WriteObjectiveGroup(t, w);
  WriteAllocationGroup(t, w);
  const Dims dims = WriteGridGroup(t, w);
  nodes->CreateNodeDatasets(t, dims);
}

}  // namespace

struct TableFileWriter::Impl {
  Impl(const std::string& file, const std::string& target_path) : w(file, target_path), nodes(&w) {}
  Writer w;
  NodeDatasets nodes;
};

TableFileWriter::TableFileWriter(const Table& t, const std::string& file, const std::string& target)
    : impl_(std::make_unique<Impl>(file, target)) {
  WriteHeader(t, impl_->w, &impl_->nodes);
}

TableFileWriter::~TableFileWriter() = default;

void TableFileWriter::WriteSlice(long s, const TableSlice& x) { impl_->nodes.WriteSlice(s, x); }

void TableFileWriter::Close() {
  impl_->nodes.Close();
  impl_->w.Close();
}

void WriteTable(const Table& t, const std::string& path) {
  AtomicOutput out(path);
  {
    TableFileWriter w(t, out.temp_path(), path);
    TableSlice slice;
    for (long s = 0; s < t.slices(); ++s) {
      t.CopySlice(s, &slice);
      w.WriteSlice(s, slice);
    }
    w.Close();
  }
  out.Commit();
}

namespace {

// One table's whole content below `group` (a combination set's or a failure set's /tables/<k>).
void WriteTableGroup(Writer& w, const std::string& group, const Table& t) {
  const std::string outer = w.Enter(group);
  NodeDatasets nodes(&w);
  WriteHeader(t, w, &nodes);
  TableSlice slice;
  for (long s = 0; s < t.slices(); ++s) {
    t.CopySlice(s, &slice);
    nodes.WriteSlice(s, slice);
  }
  nodes.Close();
  w.Leave(outer);
}

// A combination set's whole content at the writer's prefix (the file's root, or a failure set's
// /tables/<k>); `utilisation` (may be empty): every box table's node utilisation, table after table.
void WriteSetGroup(Writer& w, const TableSet& set, const std::vector<double>& utilisation, const std::string& path) {
  const hsize_t n = static_cast<hsize_t>(set.thrusters());
  const hsize_t count = static_cast<hsize_t>(set.tables.size());
  if (count == 0 || set.combinations.size() != count) throw std::runtime_error(path + ": a combination set needs its tables");
  {
    {
      const Handle root = w.Root();
      w.StringAttribute(root.get(), "format", kTableFormatName);
      w.IntAttribute(root.get(), "format_version", kTableSetFormatVersion);
      w.StringAttribute(root.get(), "kind", "combination-set");
      w.StringAttribute(root.get(), "layout_name", set.layout.name);
      w.StringAttribute(root.get(), "layout_description", set.layout.description);
      w.StringAttribute(root.get(), "layout_sha256", LayoutSha256(set.layout));
      w.StringAttribute(root.get(), "generator", set.generator);
      w.IntAttribute(root.get(), "combinations_enumerated", static_cast<int>(set.enumerated));
    }
    // The layout as its file gave it, where the tables' layouts differ from it (each pieced unit's
    // mount, swing and type are its piece's there), and which piece each table serves.
    w.Group("/set");
    std::vector<std::string> names;
    std::vector<double> mount, swing, weight, swing_weight, zone_from, zone_to;
    std::vector<std::int8_t> type, combination;
    std::vector<std::int32_t> zone_thruster;
    for (size_t i = 0; i < set.layout.thrusters.size(); ++i) {
      const Thruster& t = set.layout.thrusters[i];
      names.push_back(t.name);
      mount.push_back(t.mount_angle);
      swing.push_back(t.max_swing);
      type.push_back(static_cast<std::int8_t>(t.type));
      weight.push_back(t.weight);
      swing_weight.push_back(t.swing_weight);
      for (const ForbiddenZone& z : t.forbidden_zones) {
        zone_thruster.push_back(static_cast<std::int32_t>(i));
        zone_from.push_back(z.from);
        zone_to.push_back(z.to);
      }
    }
    for (const std::vector<int>& c : set.combinations) {
      for (int p : c) combination.push_back(static_cast<std::int8_t>(p));
    }
    w.Strings("/set/names", names);
    w.Doubles("/set/mount_angle", {n}, mount.data(), "rad");
    w.Doubles("/set/max_swing", {n}, swing.data(), "rad");
    w.Dataset("/set/type", H5T_STD_I8LE, H5T_NATIVE_INT8, {n}, type.data(), nullptr);
    w.Doubles("/set/weight", {n}, weight.data(), nullptr);
    w.Doubles("/set/swing_weight", {n}, swing_weight.data(), nullptr);
    w.Dataset("/set/combination", H5T_STD_I8LE, H5T_NATIVE_INT8, {count, n}, combination.data(), nullptr);
    if (!zone_thruster.empty()) {
      const hsize_t z = static_cast<hsize_t>(zone_thruster.size());
      w.Dataset("/set/zone_thruster", H5T_STD_I32LE, H5T_NATIVE_INT32, {z}, zone_thruster.data(), nullptr);
      w.Doubles("/set/zone_from", {z}, zone_from.data(), "rad");
      w.Doubles("/set/zone_to", {z}, zone_to.data(), "rad");
    }
    w.Group("/tables");
    size_t at = 0;
    for (size_t k = 0; k < set.tables.size(); ++k) {
      const std::string group = "/tables/" + std::to_string(k);
      WriteTableGroup(w, group, set.tables[k]);
      if (utilisation.empty() || set.tables[k].is_shells()) continue;
      const size_t nodes = static_cast<size_t>(set.tables[k].nodes());
      if (at + nodes > utilisation.size()) throw std::runtime_error(path + ": utilisation shorter than the box tables' nodes");
      w.Dataset((group + "/utilisation").c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {static_cast<hsize_t>(nodes)},
                utilisation.data() + at, nullptr);
      at += nodes;
    }
    if (at != utilisation.size()) throw std::runtime_error(path + ": utilisation longer than the box tables' nodes");
  }
}

}  // namespace

void WriteTableSet(const TableSet& set, const std::string& path) {
  AtomicOutput out(path);
  {
    Writer w(out.temp_path(), path);
    WriteSetGroup(w, set, {}, path);
    w.Close();
  }
  out.Commit();
}

void WriteFailureSet(const FailureSet& set, const std::string& path) {
  const hsize_t n = static_cast<hsize_t>(set.thrusters());
  const hsize_t count = static_cast<hsize_t>(set.configurations.size());
  if (count == 0 || !set.configurations[0].failed.empty() || !set.configurations[0].authority) {
    throw std::runtime_error(path + ": a failure set starts with its intact configuration");
  }
  AtomicOutput out(path);
  {
    Writer w(out.temp_path(), path);
    {
      const Handle root = w.Root();
      w.StringAttribute(root.get(), "format", kTableFormatName);
      w.IntAttribute(root.get(), "format_version", set.format_version());
      w.StringAttribute(root.get(), "kind", "failure-set");
      w.IntAttribute(root.get(), "configurations", static_cast<int>(count));
      w.StringAttribute(root.get(), "layout_name", set.layout.name);
      w.StringAttribute(root.get(), "layout_description", set.layout.description);
      w.StringAttribute(root.get(), "layout_sha256", LayoutSha256(set.layout));
      w.StringAttribute(root.get(), "generator", set.generator);
    }
    // Which thrusters work in each configuration, and whether it has a table (docs/formats.md#failure-sets).
    w.Group("/configurations");
    std::vector<std::string> names, lost;
    std::vector<std::int8_t> active, authority;
    for (const FailureConfiguration& c : set.configurations) {
      names.push_back(c.name);
      lost.push_back(c.authority ? std::string() : c.lost);
      authority.push_back(c.authority ? 1 : 0);
      for (hsize_t i = 0; i < n; ++i) {
        active.push_back(std::find(c.failed.begin(), c.failed.end(), static_cast<int>(i)) == c.failed.end() ? 1 : 0);
      }
    }
    w.Strings("/configurations/names", names);
    w.Strings("/configurations/lost", lost);
    w.Dataset("/configurations/active", H5T_STD_I8LE, H5T_NATIVE_INT8, {count, n}, active.data(), nullptr);
    w.Dataset("/configurations/authority", H5T_STD_I8LE, H5T_NATIVE_INT8, {count}, authority.data(), nullptr);
    w.Group("/tables");
    for (size_t k = 0; k < set.configurations.size(); ++k) {
      const FailureConfiguration& c = set.configurations[k];
      if (!c.authority) continue;
      if (set.pieced()) {
        // Format 5: the configuration's combination set, as a format-3 file's root holds it.
        const std::string outer = w.Enter("/tables/" + std::to_string(k));
        WriteSetGroup(w, c.set, c.utilisation, path);
        w.Leave(outer);
        continue;
      }
      WriteTableGroup(w, "/tables/" + std::to_string(k), c.table);
      if (!c.utilisation.empty()) {
        const std::string name = "/tables/" + std::to_string(k) + "/utilisation";
        w.Dataset(name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  {static_cast<hsize_t>(c.utilisation.size())}, c.utilisation.data(), nullptr);
      }
    }
    w.Close();
  }
  out.Commit();
}

std::uint64_t EstimateTableFileBytes(const Table& header) {
  const auto n = static_cast<std::uint64_t>(header.thrusters());
  const auto nodes = static_cast<std::uint64_t>(header.nodes());
  const auto slices = static_cast<std::uint64_t>(header.slices());
  constexpr std::uint64_t kNodeDatasets = 9;
  return nodes * (16 * n + 64) + slices * kNodeDatasets * 160 + 32768 + 1024 * n;  // 62 per node + 2 margin
}

}  // namespace thrustlut
