// The checks FileReader makes before HDF5 reads any data: the memory a dataset's declared shape
// needs, and that its storage is what a table writer produces.
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "file_reader.hpp"

namespace thrustlut::table_io_internal {

void FileReader::RequireWithinLimit(const std::string& name, const std::string& what, std::uint64_t bytes) const {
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
void FileReader::CheckStorage(const std::string& name, Handle& ds, size_t element, const Dims& dims) const {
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

}  // namespace thrustlut::table_io_internal
