#include "thrustlut/table_io.hpp"

#include <hdf5.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "thrustlut/atomic_file.hpp"

namespace thrustlut {
namespace {

// RAII for one HDF5 identifier.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  void reset(hid_t id) {
    if (id_ >= 0) close_(id_);
    id_ = id;
  }
  void release() { id_ = -1; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

using Dims = std::vector<hsize_t>;

// Half the entries of a chunk-index B-tree node (HDF5's "istore_k"; its default is 32).
constexpr unsigned kChunkIndexK = 2;

// Longest string attribute the loader reads (bytes, terminator included); the tools write a few
// hundred at most (a layout's description).
constexpr size_t kMaxAttributeStringBytes = size_t{1} << 20;

std::uint64_t SaturatingMultiply(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}

std::string DimsText(const Dims& d) {
  std::string s;
  for (hsize_t v : d) s += "[" + std::to_string(v) + "]";
  return s.empty() ? "scalar" : s;
}

// ---------------------------------------------------------------- writing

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

  void Check(herr_t status, const std::string& what) const {
    if (status < 0) {
      const std::string reason = Hdf5Reason();
      throw std::runtime_error(target_ + ": HDF5 write failed at " + what + (reason.empty() ? "" : " (" + reason + ")"));
    }
  }

  void Group(const char* name) {
    Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
    Check(H5Pset_obj_track_times(gcpl.get(), 0), name);
    Handle g(H5Gcreate2(file(), name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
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
  void Dataset(const char* name, hid_t file_type, hid_t mem_type, const Dims& dims, const void* data,
               const char* units) {
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    Check(H5Pset_obj_track_times(dcpl.get(), 0), name);
    Check(H5Pset_chunk(dcpl.get(), static_cast<int>(dims.size()), dims.data()), name);
    Check(H5Pset_fletcher32(dcpl.get()), name);
    Handle ds(H5Dcreate2(file(), name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
    Check(ds.ok() ? H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : -1, name);
    if (units != nullptr) StringAttribute(ds.get(), "units", units);
  }

  void Doubles(const char* name, const Dims& dims, const double* data, const char* units) {
    Dataset(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, data, units);
  }

  void Strings(const char* name, const std::vector<std::string>& values) {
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
};

// ---------------------------------------------------------------- reading

class Reader {
 public:
  // Reads the file `path`, or (image not null) the file's bytes already in memory, named `path`.
  Reader(const std::string& path, const LoadOptions& options, const std::string* image = nullptr)
      : path_(path), max_bytes_(options.max_bytes), untrusted_(options.untrusted), file_(-1, H5Fclose) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (image == nullptr) {
      if (H5Fis_hdf5(path.c_str()) <= 0) Fail("", kNotHdf5);
      file_.reset(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    } else {
      if (!HasHdf5Signature(*image)) Fail("", kNotHdf5);
      // The core driver on a copy of the image: HDF5 reads memory, never the file again.
      Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
      if (H5Pset_fapl_core(fapl.get(), size_t{1} << 20, 0) < 0 ||
          H5Pset_file_image(fapl.get(), const_cast<char*>(image->data()), image->size()) < 0) {
        Fail("", "cannot hand the file's bytes to HDF5");
      }
      // HDF5's core driver refuses an image whose name exists on disk: a path below /dev/null cannot.
      file_.reset(H5Fopen("/dev/null/thrustlut-table-image", H5F_ACC_RDONLY, fapl.get()));
    }
    if (!file_.ok()) Fail("", "cannot open as HDF5 (truncated or corrupted file?)");
  }

  static constexpr const char* kNotHdf5 = "not an HDF5 file (missing, unreadable, truncated or corrupted)";

  // HDF5's signature at offset 0, 512, 1024, 2048, ... (after a user block), as H5Fis_hdf5 looks.
  static bool HasHdf5Signature(const std::string& bytes) {
    static const char kSignature[8] = {'\211', 'H', 'D', 'F', '\r', '\n', '\032', '\n'};
    for (size_t at = 0; at + 8 <= bytes.size(); at = at == 0 ? 512 : 2 * at) {
      if (std::memcmp(bytes.data() + at, kSignature, 8) == 0) return true;
    }
    return false;
  }

  [[noreturn]] void Fail(const std::string& object, const std::string& what) const {
    throw InputError(path_ + (object.empty() ? "" : ": " + object) + ": " + what);
  }

  std::string StringAttribute(const char* name, const char* group = nullptr) const {
    Handle g(group != nullptr ? H5Gopen2(file_.get(), group, H5P_DEFAULT) : -1, H5Gclose);
    if (group != nullptr && !g.ok()) Fail(group, "group missing");
    const hid_t obj = group != nullptr ? g.get() : file_.get();
    const std::string where = group != nullptr ? std::string(group) + " " : std::string();
    if (H5Aexists(obj, name) <= 0) Fail(where + "attribute '" + name + "'", "missing");
    Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(attr.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING) Fail(where + "attribute '" + name + "'", "must be a string");
    std::string value;
    if (IsVariableString(where + "attribute '" + name + "'", type.get())) {
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
      char* p = nullptr;
      if (H5Aread(attr.get(), mem.get(), &p) < 0) Fail(where + "attribute '" + name + "'", "cannot be read");
      value = p != nullptr ? p : "";
      H5free_memory(p);
    } else {
      const size_t size = H5Tget_size(type.get());
      if (size == 0 || size > kMaxAttributeStringBytes) {
        Fail(where + "attribute '" + name + "'", "declares a string of " + std::to_string(size) + " bytes, must be 1 to " +
                                                     std::to_string(kMaxAttributeStringBytes));
      }
      std::vector<char> buf(size + 1, '\0');
      if (H5Aread(attr.get(), type.get(), buf.data()) < 0) Fail(where + "attribute '" + name + "'", "cannot be read");
      value.assign(buf.data());
    }
    return value;
  }

  // Whether a string type is variable-length; refused (before HDF5 reads the value) when untrusted.
  bool IsVariableString(const std::string& object, hid_t type) const {
    const htri_t variable = H5Tis_variable_str(type);
    if (variable < 0) Fail(object, "has an unreadable string type");
    if (variable > 0 && untrusted_) {
      Fail(object, "is a variable-length string, refused with --untrusted (LoadOptions::untrusted): HDF5 reads "
                   "those through its global heap, which a crafted file can make read out of bounds; a table "
                   "written by an older thrustlut has them: load it without --untrusted only if you trust it");
    }
    return variable > 0;
  }

  bool HasAttribute(const char* name) const { return H5Aexists(file_.get(), name) > 0; }

  long IntAttribute(const char* name) const {
    if (H5Aexists(file_.get(), name) <= 0) Fail(std::string("attribute '") + name + "'", "missing");
    Handle attr(H5Aopen(file_.get(), name, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(attr.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_INTEGER) Fail(std::string("attribute '") + name + "'", "must be an integer");
    long long v = 0;
    if (H5Aread(attr.get(), H5T_NATIVE_LLONG, &v) < 0) Fail(std::string("attribute '") + name + "'", "cannot be read");
    return static_cast<long>(v);
  }

  bool Exists(const std::string& object) const {
    // Check each level, as H5Lexists requires.
    size_t pos = 1;
    while (true) {
      const size_t next = object.find('/', pos);
      const std::string prefix = object.substr(0, next);
      if (H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
      if (next == std::string::npos) return true;
      pos = next + 1;
    }
  }

  // Opens a dataset and checks its type class and element size; returns its dimensions.
  Dims Open(const std::string& name, H5T_class_t cls, size_t size, const char* type_text, Handle* ds) const {
    if (!Exists(name)) Fail(name, "dataset missing");
    ds->reset(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT));
    if (!ds->ok()) Fail(name, "cannot be opened (corrupted file?)");
    Handle type(H5Dget_type(ds->get()), H5Tclose);
    if (H5Tget_class(type.get()) != cls || (size != 0 && H5Tget_size(type.get()) != size)) {
      Fail(name, std::string("must be ") + type_text);
    }
    Handle space(H5Dget_space(ds->get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) Fail(name, "has an unreadable shape");
    Dims dims(static_cast<size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    return dims;
  }

  void ExpectShape(const std::string& name, const Dims& got, const Dims& want, const std::string& why) const {
    if (got != want) Fail(name, "shape " + DimsText(got) + " must be " + DimsText(want) + " (" + why + ")");
  }

  // Refuses `bytes` (computed from declared shapes, saturating) beyond the limit, before allocating.
  void RequireWithinLimit(const std::string& name, const std::string& what, std::uint64_t bytes) const {
    if (bytes <= max_bytes_) return;
    Fail(name, what + " = " + std::to_string(bytes) + " bytes, more than the loader's limit of " +
                   std::to_string(max_bytes_) +
                   " bytes: raise it with --max-table-bytes (LoadOptions::max_bytes) if the file is trusted");
  }

  // The storage must be what a table writer produces, checked before HDF5 reads any data: HDF5
  // 1.10 sizes its chunk buffers from what the file claims, so a corrupted layout message or chunk
  // index (a chunk larger than the dataset, a chunk shorter than its shape) makes it read or
  // allocate out of bounds inside H5Dread. Contiguous storage must hold exactly the declared
  // shape; chunked storage needs chunk dimensions within the dataset's, no filter but Fletcher-32,
  // and every stored chunk exactly its shape's bytes (+ 4 for the checksum). Compact storage is
  // refused (no writer of this format uses it).
  void CheckStorage(const std::string& name, Handle& ds, size_t element, const Dims& dims) const {
    Handle dcpl(H5Dget_create_plist(ds.get()), H5Pclose);
    if (!dcpl.ok()) Fail(name, "has unreadable creation properties (corrupted file?)");
    std::uint64_t bytes = element;
    for (hsize_t d : dims) bytes = SaturatingMultiply(bytes, d);
    const H5D_layout_t layout = H5Pget_layout(dcpl.get());
    if (layout == H5D_CONTIGUOUS) {
      const std::uint64_t stored = H5Dget_storage_size(ds.get());
      if (stored != bytes) {
        Fail(name, "stores " + std::to_string(stored) + " bytes, its shape needs " + std::to_string(bytes) +
                       " (corrupted file?)");
      }
      return;
    }
    if (layout != H5D_CHUNKED) Fail(name, "has a storage layout other than contiguous or chunked (corrupted file?)");
    const int rank = static_cast<int>(dims.size());
    if (rank == 0 || H5Pget_chunk(dcpl.get(), 0, nullptr) != rank) Fail(name, "has a chunk shape of the wrong rank");
    Dims chunk(dims.size());
    H5Pget_chunk(dcpl.get(), rank, chunk.data());
    std::uint64_t chunk_bytes = element, chunks = 1;
    for (int k = 0; k < rank; ++k) {
      if (chunk[k] == 0 || chunk[k] > std::max<hsize_t>(dims[k], 1)) {
        Fail(name, "chunk shape " + DimsText(chunk) + " must lie within the shape " + DimsText(dims) + " (corrupted file?)");
      }
      chunk_bytes = SaturatingMultiply(chunk_bytes, chunk[k]);
      chunks = SaturatingMultiply(chunks, (dims[k] + chunk[k] - 1) / chunk[k]);
    }
    std::uint64_t overhead = 0;
    const int filters = H5Pget_nfilters(dcpl.get());
    for (int f = 0; f < filters; ++f) {
      unsigned flags = 0;
      size_t nvalues = 0;
      const H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(f), &flags, &nvalues, nullptr, 0,
                                             nullptr, nullptr);
      if (id != H5Z_FILTER_FLETCHER32 || overhead != 0) Fail(name, "has a filter other than one Fletcher-32 checksum");
      overhead = 4;
    }
    if (filters < 0) Fail(name, "has an unreadable filter pipeline (corrupted file?)");
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    hsize_t stored_chunks = 0;
    if (H5Dget_num_chunks(ds.get(), space.get(), &stored_chunks) < 0) Fail(name, "has an unreadable chunk index");
    if (stored_chunks != chunks) {
      Fail(name, "stores " + std::to_string(stored_chunks) + " chunks of " + DimsText(chunk) + ", its shape " +
                     DimsText(dims) + " has " + std::to_string(chunks) + " (truncated or corrupted file)");
    }
    for (hsize_t c = 0; c < stored_chunks; ++c) {
      unsigned mask = 0;
      haddr_t address = 0;
      hsize_t size = 0;
      if (H5Dget_chunk_info(ds.get(), space.get(), c, nullptr, &mask, &address, &size) < 0) {
        Fail(name, "has an unreadable chunk index");
      }
      if (size != chunk_bytes + overhead || mask != 0) {
        Fail(name, "chunk " + std::to_string(c) + " stores " + std::to_string(size) + " bytes, its shape " +
                       DimsText(chunk) + " needs " + std::to_string(chunk_bytes + overhead) + " (corrupted chunk index)");
      }
    }
  }

  template <typename T>
  std::vector<T> Read(const std::string& name, Handle& ds, hid_t mem_type, const Dims& dims) const {
    std::uint64_t count = 1;
    for (hsize_t d : dims) count = SaturatingMultiply(count, d);
    RequireWithinLimit(name, "declares " + DimsText(dims) + " elements of " + std::to_string(sizeof(T)) + " bytes",
                       SaturatingMultiply(count, sizeof(T)));
    CheckStorage(name, ds, sizeof(T), dims);
    std::vector<T> v(static_cast<size_t>(count));
    if (count > 0 && H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) {
      Fail(name, "cannot be read (checksum mismatch: the file is corrupted or truncated)");
    }
    return v;
  }

  // Reads a float64 dataset of shape `want` (empty `want`: any 1-D shape, returned in *dims).
  std::vector<double> Doubles(const std::string& name, const Dims& want, const std::string& why,
                              Dims* dims = nullptr, bool allow_inf = false) const {
    Handle ds(-1, H5Dclose);
    const Dims got = Open(name, H5T_FLOAT, 8, "float64", &ds);
    if (!want.empty()) {
      ExpectShape(name, got, want, why);
    } else if (got.size() != 1) {
      Fail(name, "shape " + DimsText(got) + " must be one-dimensional");
    }
    if (dims != nullptr) *dims = got;
    std::vector<double> v = Read<double>(name, ds, H5T_NATIVE_DOUBLE, got);
    for (size_t k = 0; k < v.size(); ++k) {
      if (!std::isfinite(v[k]) && !(allow_inf && v[k] == std::numeric_limits<double>::infinity())) {
        std::ostringstream s;
        s << "element " << k << " is " << v[k] << (allow_inf ? ": every value must be finite or +inf" : ": every value must be finite");
        Fail(name, s.str());
      }
    }
    return v;
  }

  template <typename T>
  std::vector<T> Integers(const std::string& name, const Dims& want, const std::string& why, hid_t mem_type) const {
    Handle ds(-1, H5Dclose);
    const Dims got = Open(name, H5T_INTEGER, sizeof(T), sizeof(T) == 1 ? "int8" : "int32", &ds);
    ExpectShape(name, got, want, why);
    return Read<T>(name, ds, mem_type, got);
  }

  std::vector<std::string> Strings(const std::string& name, const Dims& want, const std::string& why) const {
    Handle ds(-1, H5Dclose);
    const Dims got = Open(name, H5T_STRING, 0, "strings", &ds);
    ExpectShape(name, got, want, why);
    Handle type(H5Dget_type(ds.get()), H5Tclose);
    std::vector<std::string> out;
    if (IsVariableString(name, type.get())) {
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
      std::vector<char*> ptrs(got.empty() ? 0 : got[0], nullptr);
      if (!ptrs.empty() && H5Dread(ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0) {
        Fail(name, "cannot be read");
      }
      for (char* p : ptrs) {
        out.emplace_back(p != nullptr ? p : "");
        H5free_memory(p);
      }
    } else {
      const size_t size = H5Tget_size(type.get());
      const size_t n = got.empty() ? 0 : got[0];
      RequireWithinLimit(name, "declares " + DimsText(got) + " strings of " + std::to_string(size) + " bytes",
                         SaturatingMultiply(n, size));
      CheckStorage(name, ds, size, got);
      std::vector<char> buf(size * n, '\0');
      if (n > 0 && H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) {
        Fail(name, "cannot be read");
      }
      for (size_t k = 0; k < n; ++k) out.emplace_back(std::string(buf.data() + k * size, size).c_str());
    }
    return out;
  }

 private:
  std::string path_;
  std::uint64_t max_bytes_;
  bool untrusted_;
  Handle file_;
};

RowMatrix ToMatrix(const std::vector<double>& v, hsize_t rows, hsize_t cols) {
  RowMatrix m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (size_t k = 0; k < v.size(); ++k) m.data()[k] = v[k];
  return m;
}

GridAxis AxisOf(const std::vector<double>& v) {
  GridAxis a;
  a.min = v.front();
  a.max = v.back();
  a.points = static_cast<int>(v.size());
  return a;
}

}  // namespace

// One per-node dataset being written slice by slice.
struct SliceDataset {
  Handle ds{-1, H5Dclose};
  hid_t mem_type = -1;
  Dims dims;      // whole dataset
  hsize_t width;  // values per node (T: 2n, target: 3, others 1)
};

struct TableFileWriter::Impl {
  Impl(const std::string& file, const std::string& target_path) : w(file, target_path) {}
  Writer w;
  long slices = 0;
  long next = 0;
  hsize_t slice_nodes = 0;
  int thrusters = 0;
  SliceDataset T, status, scale, target, path, iterations, objective, max_violation, kkt_residual;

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
    d->ds.reset(H5Dcreate2(w.file(), name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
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
};

TableFileWriter::TableFileWriter(const Table& t, const std::string& file, const std::string& target)
    : impl_(std::make_unique<Impl>(file, target)) {
  Writer& w = impl_->w;
  const hid_t root = w.file();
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

  const hsize_t n = static_cast<hsize_t>(t.thrusters());
  const hsize_t m = static_cast<hsize_t>(t.null_dim());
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
  // Objectives (docs/allocation.md#objectives): written only when used, so that a quadratic,
  // unweighted table has the bytes it always had.
  if (t.layout.weighted()) w.Doubles("/layout/weight", {n}, t.weight.data(), nullptr);
  if (t.layout.swing_weighted()) w.Doubles("/layout/swing_weight", {n}, t.swing_weight.data(), nullptr);
  if (t.layout.objective.kind == ObjectiveKind::kBiased) {
    w.Group("/objective");
    const double bias = t.layout.objective.bias;
    w.Doubles("/objective/bias", {1}, &bias, "N");
    w.Doubles("/objective/bias_pattern", {n, 2}, t.bias_pattern.data(), nullptr);
    if (!t.layout.objective.pattern.empty()) {
      w.Doubles("/objective/layout_pattern", {n, 2}, t.layout.objective.pattern.data(), nullptr);
    }
    if (t.is_bias_shells()) w.Doubles("/objective/bias_reference", {1}, &t.bias_reference, "N");
  }

  const hsize_t rows = static_cast<hsize_t>(t.G.rows());
  w.Group("/allocation");
  w.Doubles("/allocation/A", {3, 2 * n}, t.A.data(), nullptr);
  w.Doubles("/allocation/P", {2 * n, 3}, t.P.data(), nullptr);
  w.Doubles("/allocation/V2", {2 * n, m}, t.V2.data(), nullptr);
  w.Doubles("/allocation/G", {rows, 2 * n}, t.G.data(), nullptr);
  w.Doubles("/allocation/h", {rows}, t.h.data(), "N");

  w.Group("/grid");
  {
    Handle g(H5Gopen2(root, "/grid", H5P_DEFAULT), H5Gclose);
    w.StringAttribute(g.get(), "kind", ToString(t.layout.grid.kind));
    if (t.is_shells()) w.StringAttribute(g.get(), "face_spacing", t.layout.grid.equiangular ? "equiangular" : "uniform");
    if (t.is_bias_shells()) w.StringAttribute(g.get(), "radial", "bias-ratio");
  }
  // Box: the node values; shells: the layout's {min, max} per axis (the scale is max(|min|, max)).
  w.Doubles("/grid/X", {t.axis_x.size()}, t.axis_x.data(), "N");
  w.Doubles("/grid/Y", {t.axis_y.size()}, t.axis_y.data(), "N");
  w.Doubles("/grid/N", {t.axis_n.size()}, t.axis_n.data(), "N m");
  Dims nodes = {t.axis_x.size(), t.axis_y.size(), t.axis_n.size()};
  if (t.is_shells()) {
    w.Doubles("/grid/face", {t.face_axis.size()}, t.face_axis.data(), nullptr);
    w.Doubles("/grid/shells", {t.shells.size()}, t.shells.data(), nullptr);
    w.Doubles("/grid/scale", {3}, t.scale_axes, "N, N, N m");
    nodes = {6, t.face_axis.size(), t.face_axis.size(), t.shells.size()};
  }

  // The per-node datasets, one chunk per slice (the first dimension is the slice).
  impl_->slices = t.slices();
  impl_->slice_nodes = static_cast<hsize_t>(t.slice_nodes());
  impl_->thrusters = t.thrusters();
  w.Group("/table");
  Impl& d = *impl_;
  d.Create(&d.T, "/table/T", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 2 * n, "N");
  d.Create(&d.status, "/table/status", H5T_STD_I8LE, H5T_NATIVE_INT8, nodes, 1, nullptr);
  d.Create(&d.scale, "/table/scale", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 1, nullptr);
  d.Create(&d.target, "/table/target", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 3, "N, N, N m");
  d.Create(&d.path, "/table/path", H5T_STD_I8LE, H5T_NATIVE_INT8, nodes, 1, nullptr);
  d.Create(&d.iterations, "/table/iterations", H5T_STD_I32LE, H5T_NATIVE_INT32, nodes, 1, nullptr);
  d.Create(&d.objective, "/table/objective", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 1, "N^2");
  d.Create(&d.max_violation, "/table/max_violation", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 1, "N");
  d.Create(&d.kkt_residual, "/table/kkt_residual", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nodes, 1, "N");
}

TableFileWriter::~TableFileWriter() = default;

void TableFileWriter::WriteSlice(long s, const TableSlice& x) {
  Impl& d = *impl_;
  if (s != d.next || s >= d.slices) d.w.Check(-1, "slice " + std::to_string(s) + " (out of order)");
  d.Write(&d.T, "/table/T", s, x.T.data(), x.T.size());
  d.Write(&d.status, "/table/status", s, x.status.data(), x.status.size());
  d.Write(&d.scale, "/table/scale", s, x.scale.data(), x.scale.size());
  d.Write(&d.target, "/table/target", s, x.target.data(), x.target.size());
  d.Write(&d.path, "/table/path", s, x.path.data(), x.path.size());
  d.Write(&d.iterations, "/table/iterations", s, x.iterations.data(), x.iterations.size());
  d.Write(&d.objective, "/table/objective", s, x.objective.data(), x.objective.size());
  d.Write(&d.max_violation, "/table/max_violation", s, x.max_violation.data(), x.max_violation.size());
  d.Write(&d.kkt_residual, "/table/kkt_residual", s, x.kkt_residual.data(), x.kkt_residual.size());
  // The first slice goes to the file at once, whoever writes (a flush changes where HDF5 places
  // later blocks, so it is part of every writer's sequence and the bytes stay the same).
  if (s == 0) d.w.Check(H5Fflush(d.w.file(), H5F_SCOPE_GLOBAL), "flush");
  ++d.next;
}

void TableFileWriter::Close() {
  Impl& d = *impl_;
  if (d.next != d.slices) d.w.Check(-1, "close (" + std::to_string(d.slices - d.next) + " slices not written)");
  for (SliceDataset* x : {&d.T, &d.status, &d.scale, &d.target, &d.path, &d.iterations, &d.objective,
                          &d.max_violation, &d.kkt_residual}) {
    const hid_t id = x->ds.get();
    x->ds.release();
    d.w.Check(H5Dclose(id), "close");
  }
  d.w.Close();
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

bool LoadOptions::IsValid(std::string* why) const {
  if (max_bytes == 0) {
    if (why != nullptr) *why = "max_bytes = 0 must be > 0";
    return false;
  }
  if (!(isolate_seconds > 0.0) || !(isolate_seconds <= 86400.0)) {
    if (why != nullptr) *why = "isolate_seconds = " + std::to_string(isolate_seconds) + " must be in (0, 86400]";
    return false;
  }
  return true;
}

namespace {

// The whole file in memory, for the isolated reader (both processes read these bytes, never the
// file again). Refused beyond the loader's limit: a table file is about the size of its arrays.
std::string ReadWholeFile(const std::string& path, std::uint64_t limit) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": " + Reader::kNotHdf5);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot read the file");
  if (static_cast<std::uint64_t>(size) > limit) {
    throw InputError(path + ": the file has " + std::to_string(size) + " bytes, more than the loader's limit of " +
                     std::to_string(limit) + " bytes: raise it with --max-table-bytes (LoadOptions::max_bytes) if the file is trusted");
  }
  std::string bytes(static_cast<size_t>(size), '\0');
  in.seekg(0);
  if (size > 0 && !in.read(bytes.data(), size)) throw InputError(path + ": cannot read the file");
  return bytes;
}

// Writes all of `text` to fd, ignoring failures (the reader then sees a shorter message).
void WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0 && errno != EINTR) return;
    if (n > 0) done += static_cast<size_t>(n);
  }
}

Table LoadTableFrom(const std::string& path, const LoadOptions& options, const std::string* image);

// The isolated reader (LoadOptions::isolate): a child process (fork) loads the image first, under
// a time limit, and reports through a pipe. A crash or an endless loop inside HDF5 then ends only
// the child, and becomes a refusal. Only when the child loaded the table does this process load
// the same bytes the same way (HDF5 is deterministic: the same calls on the same bytes).
// The child's exit statuses besides 0 (loaded): refused (the InputError's text follows on the pipe),
// failed otherwise (another exception's text). Anything else is a crash.
constexpr int kChildRefused = 97;
constexpr int kChildFailed = 98;

void ProbeInChild(const std::string& path, const LoadOptions& options, const std::string& image) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(path + ": cannot create a pipe for the isolated reader");
  std::fflush(nullptr);  // nothing buffered twice
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(path + ": cannot fork the isolated reader (" + std::strerror(errno) + ")");
  }
  if (pid == 0) {  // the child: load, report, _exit (no atexit handlers, no flushing of the parent's streams)
    ::close(fds[0]);
    const struct rlimit no_core = {0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);
    int code = 0;
    try {
      LoadTableFrom(path, options, &image);
    } catch (const InputError& e) {
      WriteAll(fds[1], e.what());
      code = kChildRefused;
    } catch (const std::exception& e) {
      WriteAll(fds[1], e.what());
      code = kChildFailed;
    } catch (...) {
      code = kChildFailed;
    }
    ::_exit(code);
  }
  ::close(fds[1]);
  std::string message;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.isolate_seconds);
  bool timed_out = false;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    struct pollfd p = {fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the child has exited (or closed the pipe)
    if (message.size() < 65536) message.append(buf, static_cast<size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  bool reaped = false;
  if (timed_out) {
    // SIGABRT first, so that a sanitizer in the child prints where it was; SIGKILL only if the child
    // is still there after 5 s (never to a pid already reaped, which may be another process's now).
    ::kill(pid, SIGABRT);
    for (int i = 0; i < 50 && !reaped; ++i) {
      reaped = ::waitpid(pid, &status, WNOHANG) == pid;
      if (!reaped) ::usleep(100000);
    }
    if (!reaped) ::kill(pid, SIGKILL);
  }
  while (!reaped && ::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    std::ostringstream s;
    s << path << ": HDF5 did not finish reading the file within " << options.isolate_seconds
      << " s in the isolated reader (--untrusted): the file is corrupted or crafted; refused";
    throw InputError(s.str());
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0) return;
  if (code == kChildRefused) throw InputError(message);
  if (code == kChildFailed) throw std::runtime_error(message.empty() ? path + ": the isolated reader failed" : message);
  // A signal, or another exit status (a sanitizer's, in an instrumented build).
  const std::string how = WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) + ", " + ::strsignal(WTERMSIG(status))
                                              : "exit status " + std::to_string(code);
  throw InputError(path + ": reading the file crashed the isolated reader (--untrusted; " + how +
                   "), inside HDF5: the file is corrupted or crafted; refused");
}

}  // namespace

Table LoadTable(const std::string& path, const LoadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("LoadOptions: " + why);
  if (!options.isolate) return LoadTableFrom(path, options, nullptr);
  const std::string image = ReadWholeFile(path, options.max_bytes);
  ProbeInChild(path, options, image);
  return LoadTableFrom(path, options, &image);
}

namespace {

Table LoadTableFrom(const std::string& path, const LoadOptions& options, const std::string* image) {
  Reader r(path, options, image);
  const std::string format = r.StringAttribute("format");
  if (format != kTableFormatName) {
    r.Fail("attribute 'format'", "is '" + format + "', must be '" + kTableFormatName + "' (not a thrustlut table)");
  }
  const long version = r.IntAttribute("format_version");
  if (version != 1 && version != kTableFormatVersion) {
    r.Fail("attribute 'format_version'", "is " + std::to_string(version) + ", this thrustlut reads versions 1 and " +
                                             std::to_string(kTableFormatVersion) + " (regenerate the table)");
  }
  const bool v2 = version == 2;
  Table t;
  t.loaded_version = static_cast<int>(version);
  t.layout.name = r.StringAttribute("layout_name");
  if (r.HasAttribute("layout_description")) t.layout.description = r.StringAttribute("layout_description");
  t.layout_sha256 = r.StringAttribute("layout_sha256");
  t.generator = r.StringAttribute("generator");
  t.solver = r.StringAttribute("solver");
  const size_t slash = path.find_last_of('/');
  t.layout.source = slash == std::string::npos ? path : path.substr(slash + 1);

  Dims dx;
  const std::vector<double> x = r.Doubles("/layout/x", {}, "", &dx);
  const hsize_t n = dx[0];
  if (n < static_cast<hsize_t>(kMinLayoutThrusters) || n > static_cast<hsize_t>(kMaxLayoutThrusters)) {
    r.Fail("/layout/x", "has " + std::to_string(n) + " thrusters, must have 2 to 16");
  }
  const std::string per_thruster = std::to_string(n) + " thrusters, from /layout/x";
  const std::vector<std::string> names = r.Strings("/layout/names", {n}, per_thruster);
  const std::vector<double> y = r.Doubles("/layout/y", {n}, per_thruster);
  const std::vector<double> mount = r.Doubles("/layout/mount_angle", {n}, per_thruster);
  const std::vector<double> swing = r.Doubles("/layout/max_swing", {n}, per_thruster);
  const std::vector<double> k = r.Doubles("/layout/thrust_coefficient", {n}, per_thruster);
  std::vector<double> tmax(n, std::numeric_limits<double>::infinity());
  std::vector<double> idle(n, 0.0);
  std::vector<double> weight(n, 1.0);
  std::vector<double> swing_weight(n, 1.0);
  if (v2) {
    const std::string policy = r.StringAttribute("saturation_policy");
    if (policy == "direction") {
      t.layout.saturation = SaturationPolicy::kDirection;
    } else if (policy == "yaw-first") {
      t.layout.saturation = SaturationPolicy::kYawFirst;
    } else {
      r.Fail("attribute 'saturation_policy'", "is '" + policy + "', must be direction or yaw-first");
    }
    const std::string objective = r.StringAttribute("objective");
    if (objective == "quadratic") {
      t.layout.objective.kind = ObjectiveKind::kQuadratic;
    } else if (objective == "biased") {
      t.layout.objective.kind = ObjectiveKind::kBiased;
    } else if (objective == "power") {
      t.layout.objective.kind = ObjectiveKind::kPower;
    } else {
      r.Fail("attribute 'objective'", "is '" + objective + "', must be quadratic, biased or power");
    }
    t.layout.polygon_chords = static_cast<int>(r.IntAttribute("polygon_chords"));
    tmax = r.Doubles("/layout/max_thrust", {n}, per_thruster, nullptr, /*allow_inf=*/true);
    idle = r.Doubles("/layout/idle_thrust", {n}, per_thruster);
    if (r.Exists("/layout/weight")) weight = r.Doubles("/layout/weight", {n}, per_thruster);
    if (r.Exists("/layout/swing_weight")) swing_weight = r.Doubles("/layout/swing_weight", {n}, per_thruster);
    if (t.layout.objective.kind == ObjectiveKind::kBiased) {
      t.layout.objective.bias = r.Doubles("/objective/bias", {1}, "one level")[0];
      t.bias_pattern = r.Doubles("/objective/bias_pattern", {n, 2}, per_thruster + " and 2 components");
      if (r.Exists("/objective/layout_pattern")) {
        t.layout.objective.pattern = r.Doubles("/objective/layout_pattern", {n, 2}, per_thruster + " and 2 components");
      }
    }
    for (hsize_t i = 0; i < n; ++i) {
      if (!(tmax[i] > 0.0)) r.Fail("/layout/max_thrust", "element " + std::to_string(i) + " must be > 0 (inf = unlimited)");
    }
  }
  for (hsize_t i = 0; i < n; ++i) {
    Thruster th;
    th.name = names[i];
    th.x = x[i];
    th.y = y[i];
    th.mount_angle = mount[i];
    th.max_swing = swing[i];
    th.thrust_coefficient = k[i];
    th.max_thrust = tmax[i];
    th.idle_thrust = idle[i];
    th.weight = weight[i];
    th.swing_weight = swing_weight[i];
    t.layout.thrusters.push_back(th);
  }
  // The grid kind takes part in the layout's rules (a biased table without limits is a shell table).
  const std::string kind = v2 ? r.StringAttribute("kind", "/grid") : "box";
  if (kind == "shells") {
    t.layout.grid.kind = GridKind::kShells;
  } else if (kind != "box") {
    r.Fail("/grid attribute 'kind'", "is '" + kind + "', must be box or shells");
  }
  try {
    ValidateLayout(t.layout);
  } catch (const InputError& e) {
    r.Fail("/layout", e.what());
  }
  // The polygon rows follow from the layout; the stored G and h must have as many.
  const AllocationModel shape(t.layout, RowMatrix::Zero(2 * static_cast<Eigen::Index>(n), 3),
                              RowMatrix::Zero(2 * static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(2 * n - 3)));
  for (hsize_t i = 0; i < n; ++i) t.chords.push_back(shape.chords(static_cast<int>(i)));
  const hsize_t m = 2 * n - 3;
  const std::string two_n = "2n = " + std::to_string(2 * n) + ", 2n-3 = " + std::to_string(m);
  t.A = ToMatrix(r.Doubles("/allocation/A", {3, 2 * n}, two_n), 3, 2 * n);
  t.P = ToMatrix(r.Doubles("/allocation/P", {2 * n, 3}, two_n), 2 * n, 3);
  t.V2 = ToMatrix(r.Doubles("/allocation/V2", {2 * n, m}, two_n), 2 * n, m);
  const hsize_t rows = static_cast<hsize_t>(shape.G().rows());
  const std::string rows_why = two_n + ", " + std::to_string(rows) + " rows: 2n sector rows and the chords of /layout";
  t.G = ToMatrix(r.Doubles("/allocation/G", {rows, 2 * n}, v2 ? rows_why : two_n), rows, 2 * n);
  t.h = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows));
  if (v2) {
    const std::vector<double> h = r.Doubles("/allocation/h", {rows}, rows_why);
    t.h = Eigen::VectorXd::Map(h.data(), static_cast<Eigen::Index>(rows));
  }
  if (v2) {
    const std::vector<std::int32_t> chords = r.Integers<std::int32_t>("/layout/chords", {n}, per_thruster, H5T_NATIVE_INT32);
    for (hsize_t i = 0; i < n; ++i) {
      if (chords[i] != t.chords[i]) {
        r.Fail("/layout/chords", "element " + std::to_string(i) + " is " + std::to_string(chords[i]) + ", the layout gives " +
                                     std::to_string(t.chords[i]));
      }
    }
  }

  t.axis_x = r.Doubles("/grid/X", {}, "");
  t.axis_y = r.Doubles("/grid/Y", {}, "");
  t.axis_n = r.Doubles("/grid/N", {}, "");
  const std::pair<const char*, const std::vector<double>*> axes[3] = {
      {"/grid/X", &t.axis_x}, {"/grid/Y", &t.axis_y}, {"/grid/N", &t.axis_n}};
  for (const auto& [name, v] : axes) {
    if (v->size() < 2) r.Fail(name, "must have at least 2 points");
    for (size_t i = 1; i < v->size(); ++i) {
      if (!((*v)[i] > (*v)[i - 1])) r.Fail(name, "must be strictly increasing (element " + std::to_string(i) + ")");
    }
    if (!(v->front() < 0.0 && v->back() > 0.0)) r.Fail(name, "range must contain 0 inside (min < 0 < max)");
    // As the runtime view requires: every difference of axis values (cell widths) stays finite.
    if (!std::isfinite(v->back() - v->front())) r.Fail(name, "span max - min must be finite");
  }
  t.layout.grid.X = AxisOf(t.axis_x);
  t.layout.grid.Y = AxisOf(t.axis_y);
  t.layout.grid.N = AxisOf(t.axis_n);
  if (t.is_shells()) {
    for (const auto& [name, v] : axes) {
      if (v->size() != 2) r.Fail(name, "has " + std::to_string(v->size()) + " values; a shell table stores {min, max}");
    }
    t.face_axis = r.Doubles("/grid/face", {}, "");
    if (t.face_axis.size() < 2) r.Fail("/grid/face", "has " + std::to_string(t.face_axis.size()) + " points: M must be >= 2");
    if (t.face_axis.front() != -1.0 || t.face_axis.back() != 1.0) {
      r.Fail("/grid/face", "must run from exactly -1 to exactly 1 (the faces' edges are shared)");
    }
    for (size_t i = 1; i < t.face_axis.size(); ++i) {
      if (!(t.face_axis[i] > t.face_axis[i - 1])) {
        r.Fail("/grid/face", "must be strictly increasing (element " + std::to_string(i) + ")");
      }
    }
    t.shells = r.Doubles("/grid/shells", {}, "");
    if (t.shells.empty()) r.Fail("/grid/shells", "must hold at least one shell level");
    if (t.is_bias_shells()) {
      // Levels kappa of the (|tau| : b) ratio: exactly 0, ..., exactly 1, ..., exactly 2.
      bool one = false;
      for (size_t q = 0; q < t.shells.size(); ++q) {
        one = one || t.shells[q] == 1.0;
        if (q > 0 && !(t.shells[q] > t.shells[q - 1])) {
          r.Fail("/grid/shells", "levels must be strictly increasing (element " + std::to_string(q) + ")");
        }
      }
      if (t.shells.front() != 0.0 || t.shells.back() != 2.0 || !one) {
        r.Fail("/grid/shells", "bias-ratio levels must run from exactly 0 through exactly 1 to exactly 2");
      }
      t.bias_reference = r.Doubles("/objective/bias_reference", {1}, "one level")[0];
      if (!(t.bias_reference > 0.0) || !std::isfinite(t.bias_reference)) {
        r.Fail("/objective/bias_reference", "must be finite and > 0");
      }
    } else {
      for (size_t q = 0; q < t.shells.size(); ++q) {
        if (!(t.shells[q] > (q == 0 ? 0.0 : t.shells[q - 1]))) {
          r.Fail("/grid/shells", "levels must be > 0 and strictly increasing (element " + std::to_string(q) + ")");
        }
      }
    }
    const std::vector<double> scale = r.Doubles("/grid/scale", {3}, "S_X, S_Y, S_N");
    for (int a = 0; a < 3; ++a) {
      t.scale_axes[a] = scale[static_cast<size_t>(a)];
      if (!(t.scale_axes[a] > 0.0)) r.Fail("/grid/scale", "element " + std::to_string(a) + " must be > 0");
      if (t.scale_axes[a] != t.layout.grid.Scale(a)) {
        r.Fail("/grid/scale", "element " + std::to_string(a) + " is not max(|min|, max) of its /grid axis");
      }
    }
    t.layout.grid.face_points = static_cast<int>(t.face_axis.size());
    t.layout.grid.shells = static_cast<int>(t.shells.size());
    t.layout.grid.equiangular = r.StringAttribute("face_spacing", "/grid") == "equiangular";
  }

  const Dims nodes = t.is_shells() ? Dims{6, t.face_axis.size(), t.face_axis.size(), t.shells.size()}
                                    : Dims{t.axis_x.size(), t.axis_y.size(), t.axis_n.size()};
  const std::string grid_why = t.is_shells() ? "6 faces, M x M face points from /grid/face, K shells from /grid/shells"
                                             : "the grid sizes from /grid/X, /grid/Y, /grid/N";
  // Everything the per-node arrays of the loaded Table take (T, c, target, scale, the records;
  // format v1 also reads c), from the declared grid, before any of them is read.
  {
    std::uint64_t declared = 1;
    for (hsize_t d : nodes) declared = SaturatingMultiply(declared, d);
    const std::uint64_t per_node = 8 * (2 * n + m + 3 + 1 + 3) + 1 + 1 + 4 + (v2 ? 0 : 8 * m);
    r.RequireWithinLimit("/table", "the grid " + DimsText(nodes) + " of " + std::to_string(n) + " thrusters needs " +
                                     std::to_string(declared) + " nodes x " + std::to_string(per_node) + " bytes",
                       SaturatingMultiply(declared, per_node));
  }
  const size_t count = static_cast<size_t>(t.nodes());
  if (v2) {
    Dims tdims = nodes;
    tdims.push_back(2 * n);
    Dims targetdims = nodes;
    targetdims.push_back(3);
    t.T = r.Doubles("/table/T", tdims, grid_why + " and 2n = " + std::to_string(2 * n));
    t.scale = r.Doubles("/table/scale", nodes, grid_why);
    t.target = r.Doubles("/table/target", targetdims, grid_why + " and 3 force components");
  } else {
    Dims cdims = nodes;
    cdims.push_back(m);
    const std::vector<double> c = r.Doubles("/table/c", cdims, grid_why + " and 2n-3 = " + std::to_string(m));
    // Format v1 stored the null-space coefficients: convert to T~ = P tau + V2 c once, here, outside
    // the runtime's hot path. Every c reproduces its tau (A~ V2 = 0), so the target is tau.
    t.T.resize(count * 2 * n);
    t.scale.assign(count, 1.0);
    t.target.resize(count * 3);
    for (size_t node = 0; node < count; ++node) {
      const Eigen::Vector3d tau = t.TauAt(static_cast<long>(node));
      const Eigen::VectorXd thrust = t.P * tau + t.V2 * Eigen::VectorXd::Map(c.data() + node * m, static_cast<Eigen::Index>(m));
      for (hsize_t j = 0; j < 2 * n; ++j) t.T[node * 2 * n + j] = thrust(static_cast<Eigen::Index>(j));
      for (int a = 0; a < 3; ++a) t.target[node * 3 + static_cast<size_t>(a)] = tau(a);
    }
  }
  t.status = r.Integers<std::int8_t>("/table/status", nodes, grid_why, H5T_NATIVE_INT8);
  t.path = r.Integers<std::int8_t>("/table/path", nodes, grid_why, H5T_NATIVE_INT8);
  t.iterations = r.Integers<std::int32_t>("/table/iterations", nodes, grid_why, H5T_NATIVE_INT32);
  t.objective = r.Doubles("/table/objective", nodes, grid_why);
  t.max_violation = r.Doubles("/table/max_violation", nodes, grid_why);
  t.kkt_residual = r.Doubles("/table/kkt_residual", nodes, grid_why);
  const int top = v2 && t.layout.limited() ? 2 : 1;
  for (size_t i = 0; i < t.status.size(); ++i) {
    if (t.status[i] < 0 || t.status[i] > top) {
      r.Fail("/table/status", "element " + std::to_string(i) + " is " + std::to_string(t.status[i]) +
                                  (top == 2 ? ": must be 0 (optimal), 1 (infeasible) or 2 (saturated)"
                                            : ": must be 0 (optimal) or 1 (infeasible)" +
                                                  std::string(v2 ? " (2, saturated, needs a thruster with max_thrust)" : "")));
    }
  }
  if (!v2) {
    for (size_t node = 0; node < count; ++node) {
      const Eigen::Map<const Eigen::VectorXd> thrust(t.T.data() + node * 2 * n, static_cast<Eigen::Index>(2 * n));
      t.objective[node] = thrust.squaredNorm();
    }
  }

  const std::string hash = v2 ? LayoutSha256(t.layout) : LayoutSha256V1(t.layout);
  if (hash != t.layout_sha256) {
    r.Fail("attribute 'layout_sha256'", "is " + t.layout_sha256 + " but the stored /layout hashes to " + hash +
                                            " (the layout was changed or the table belongs to another layout)");
  }
  t.SyncThrusterArrays();
  t.SyncCoefficients();
  return t;
}

}  // namespace

}  // namespace thrustlut
