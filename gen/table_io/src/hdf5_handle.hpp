// Internal to thrustlut_table_io: what the writer and the reader of table files share (an RAII
// HDF5 identifier, dataset shapes and their sizes).
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace thrustlut::table_io_internal {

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

// Sizes computed from the shapes a file declares saturate instead of wrapping, so that a crafted
// shape cannot pass a limit by overflowing.
inline std::uint64_t SaturatingMultiply(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}

inline std::string DimsText(const Dims& d) {
  std::string s;
  for (hsize_t v : d) s += "[" + std::to_string(v) + "]";
  return s.empty() ? "scalar" : s;
}

}  // namespace thrustlut::table_io_internal
