// Internal to thrustlut_table_io: reading one table file's attributes and datasets, each checked
// (presence, type, shape, storage, size limit, finite values) before it is used, and the steps of
// the loader that the source files share.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "hdf5_handle.hpp"
#include "thrustlut/table.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::table_io_internal {

// Every failure is an InputError "FILE: object: what is wrong" (Fail).
class FileReader {
 public:
  // Reads the file `path`, or (image not null) the file's bytes already in memory, named `path`.
  FileReader(const std::string& path, const LoadOptions& options, const std::string* image = nullptr);

  static constexpr const char* kNotHdf5 = "not an HDF5 file (missing, unreadable, truncated or corrupted)";

  // HDF5's signature at offset 0, 512, 1024, 2048, ... (after a user block), as H5Fis_hdf5 looks.
  static bool HasHdf5Signature(const std::string& bytes);

  [[noreturn]] void Fail(const std::string& object, const std::string& what) const;

  // From now on every object name (and the root attributes) is taken below the group `prefix`
  // ("/tables/3"; "" = the file's root): a combination set's tables (docs/formats.md#combination-sets).
  // Messages name the full path.
  void SetPrefix(const std::string& prefix);

  // Attributes of the root group, or of `group`.
  std::string StringAttribute(const char* name, const char* group = nullptr) const;
  bool HasAttribute(const char* name) const;
  long IntAttribute(const char* name) const;

  bool Exists(const std::string& object) const;

  // Reads a float64 dataset of shape `want` (empty `want`: any 1-D shape, returned in *dims).
  std::vector<double> Doubles(const std::string& name, const Dims& want, const std::string& why,
                              Dims* dims = nullptr, bool allow_inf = false) const;
  template <typename T>
  std::vector<T> Integers(const std::string& name, const Dims& want, const std::string& why, hid_t mem_type) const;
  std::vector<std::string> Strings(const std::string& name, const Dims& want, const std::string& why) const;

  // Refuses `bytes` (computed from declared shapes, saturating) beyond the limit, before allocating
  // (storage_checks.cpp).
  void RequireWithinLimit(const std::string& name, const std::string& what, std::uint64_t bytes) const;

 private:
  // Whether a string type is variable-length; refused (before HDF5 reads the value) when untrusted.
  bool IsVariableString(const std::string& object, hid_t type) const;
  // Opens a dataset and checks its type class and element size; returns its dimensions.
  Dims Open(const std::string& name, H5T_class_t cls, size_t size, const char* type_text, Handle* ds) const;
  void ExpectShape(const std::string& name, const Dims& got, const Dims& want, const std::string& why) const;
  // The dataset's storage is what a table writer produces (storage_checks.cpp).
  void CheckStorage(const std::string& name, Handle& ds, size_t element, const Dims& dims) const;
  // Reads a dataset of a fixed-size element type whose shape has been checked.
  template <typename T>
  std::vector<T> Read(const std::string& name, Handle& ds, hid_t mem_type, const Dims& dims) const;

  // The object root attributes are read from: the prefix group or the file.
  hid_t RootObject() const { return root_.ok() ? root_.get() : file_.get(); }

  std::string path_;
  std::string prefix_;
  std::uint64_t max_bytes_;
  bool untrusted_;
  Handle file_;
  Handle root_{-1, H5Gclose};
};

template <typename T>
std::vector<T> FileReader::Read(const std::string& name, Handle& ds, hid_t mem_type, const Dims& dims) const {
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

template <typename T>
std::vector<T> FileReader::Integers(const std::string& name, const Dims& want, const std::string& why,
                                    hid_t mem_type) const {
  Handle ds(-1, H5Dclose);
  const Dims got = Open(name, H5T_INTEGER, sizeof(T), sizeof(T) == 1 ? "int8" : "int32", &ds);
  ExpectShape(name, got, want, why);
  return Read<T>(name, ds, mem_type, got);
}

}  // namespace thrustlut::table_io_internal
