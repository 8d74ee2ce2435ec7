// FileReader: opening a table file (from disk or from its bytes in memory), its attributes and
// datasets, each checked before HDF5 reads it. The storage checks are in storage_checks.cpp.
#include "file_reader.hpp"

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace thrustlut::table_io_internal {
namespace {

// Longest string attribute the loader reads (bytes, terminator included); the tools write a few
// hundred at most (a layout's description).
constexpr size_t kMaxAttributeStringBytes = size_t{1} << 20;

}  // namespace

FileReader::FileReader(const std::string& path, const LoadOptions& options, const std::string* image)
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

bool FileReader::HasHdf5Signature(const std::string& bytes) {
  static const char kSignature[8] = {'\211', 'H', 'D', 'F', '\r', '\n', '\032', '\n'};
  for (size_t at = 0; at + 8 <= bytes.size(); at = at == 0 ? 512 : 2 * at) {
    if (std::memcmp(bytes.data() + at, kSignature, 8) == 0) return true;
  }
  return false;
}

void FileReader::Fail(const std::string& object, const std::string& what) const {
  std::string where = object;
  if (!prefix_.empty()) where = !object.empty() && object[0] == '/' ? prefix_ + object : prefix_ + (object.empty() ? "" : " " + object);
  throw InputError(path_ + (where.empty() ? "" : ": " + where) + ": " + what);
}

void FileReader::SetPrefix(const std::string& prefix) {
  prefix_.clear();
  root_.reset(-1);
  if (prefix.empty()) return;
  if (!Exists(prefix)) Fail(prefix, "group missing");
  root_.reset(H5Gopen2(file_.get(), prefix.c_str(), H5P_DEFAULT));
  if (!root_.ok()) Fail(prefix, "is not a group");
  prefix_ = prefix;
}

std::string FileReader::StringAttribute(const char* name, const char* group) const {
  const std::string full = group != nullptr ? prefix_ + group : std::string();
  Handle g(group != nullptr ? H5Gopen2(file_.get(), full.c_str(), H5P_DEFAULT) : -1, H5Gclose);
  if (group != nullptr && !g.ok()) Fail(group, "group missing");
  const hid_t obj = group != nullptr ? g.get() : RootObject();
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

bool FileReader::IsVariableString(const std::string& object, hid_t type) const {
  const htri_t variable = H5Tis_variable_str(type);
  if (variable < 0) Fail(object, "has an unreadable string type");
  if (variable > 0 && untrusted_) {
    Fail(object, "is a variable-length string, refused with --untrusted (LoadOptions::untrusted): HDF5 reads "
                 "those through its global heap, which a crafted file can make read out of bounds; a table "
                 "written by an older thrustlut has them: load it without --untrusted only if you trust it");
  }
  return variable > 0;
}

bool FileReader::HasAttribute(const char* name) const { return H5Aexists(RootObject(), name) > 0; }

long FileReader::IntAttribute(const char* name) const {
  if (H5Aexists(RootObject(), name) <= 0) Fail(std::string("attribute '") + name + "'", "missing");
  Handle attr(H5Aopen(RootObject(), name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_INTEGER) Fail(std::string("attribute '") + name + "'", "must be an integer");
  long long v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_LLONG, &v) < 0) Fail(std::string("attribute '") + name + "'", "cannot be read");
  return static_cast<long>(v);
}

bool FileReader::Exists(const std::string& relative) const {
  const std::string object = prefix_ + relative;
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

Dims FileReader::Open(const std::string& name, H5T_class_t cls, size_t size, const char* type_text, Handle* ds) const {
  if (!Exists(name)) Fail(name, "dataset missing");
  ds->reset(H5Dopen2(file_.get(), (prefix_ + name).c_str(), H5P_DEFAULT));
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

void FileReader::ExpectShape(const std::string& name, const Dims& got, const Dims& want, const std::string& why) const {
  if (got != want) Fail(name, "shape " + DimsText(got) + " must be " + DimsText(want) + " (" + why + ")");
}

std::vector<double> FileReader::Doubles(const std::string& name, const Dims& want, const std::string& why, Dims* dims,
                                        bool allow_inf) const {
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

std::vector<std::string> FileReader::Strings(const std::string& name, const Dims& want, const std::string& why) const {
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

}  // namespace thrustlut::table_io_internal
