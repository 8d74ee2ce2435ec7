// The checks FileReader makes before HDF5 reads any data: the memory a dataset's declared shape
// needs, and that its storage is what a table writer produces.
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "file_reader.hpp"

namespace thrustlut::table_io_internal {
namespace {

struct ChunkShape {
  Dims chunk;
  std::uint64_t bytes = 0;   // of one chunk's elements
  std::uint64_t count = 0;   // chunks the dataset's shape needs
};

void CheckContiguous(const FileReader& r, const std::string& name, const Handle& ds, std::uint64_t bytes) {
  const std::uint64_t stored = H5Dget_storage_size(ds.get());
  if (stored != bytes) {
    r.Fail(name, "stores " + std::to_string(stored) + " bytes, its shape needs " + std::to_string(bytes) +
                     " (corrupted file?)");
  }
}

ChunkShape ChunkShapeOf(const FileReader& r, const std::string& name, const Handle& dcpl, size_t element,
                        const Dims& dims) {
  const int rank = static_cast<int>(dims.size());
  if (rank == 0 || H5Pget_chunk(dcpl.get(), 0, nullptr) != rank) r.Fail(name, "has a chunk shape of the wrong rank");
  ChunkShape shape;
  shape.chunk.resize(dims.size());
  H5Pget_chunk(dcpl.get(), rank, shape.chunk.data());
  shape.bytes = element;
  shape.count = 1;
  for (int k = 0; k < rank; ++k) {
    const hsize_t c = shape.chunk[k];
    if (c == 0 || c > std::max<hsize_t>(dims[k], 1)) {
      r.Fail(name, "chunk shape " + DimsText(shape.chunk) + " must lie within the shape " + DimsText(dims) +
                       " (corrupted file?)");
    }
    shape.bytes = SaturatingMultiply(shape.bytes, c);
    shape.count = SaturatingMultiply(shape.count, (dims[k] + c - 1) / c);
  }
  return shape;
}

// Bytes the filter pipeline adds to each chunk: 4 for the one Fletcher-32 checksum, else 0.
std::uint64_t FilterOverhead(const FileReader& r, const std::string& name, const Handle& dcpl) {
  std::uint64_t overhead = 0;
  const int filters = H5Pget_nfilters(dcpl.get());
  for (int f = 0; f < filters; ++f) {
    unsigned flags = 0;
    size_t nvalues = 0;
    const H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(f), &flags, &nvalues, nullptr, 0,
                                           nullptr, nullptr);
    if (id != H5Z_FILTER_FLETCHER32 || overhead != 0) r.Fail(name, "has a filter other than one Fletcher-32 checksum");
    overhead = 4;
  }
  if (filters < 0) r.Fail(name, "has an unreadable filter pipeline (corrupted file?)");
  return overhead;
}

// Every stored chunk, as the chunk index says, has exactly its shape's bytes.
void CheckChunkIndex(const FileReader& r, const std::string& name, const Handle& ds, const Dims& dims,
                     const ChunkShape& shape, std::uint64_t overhead) {
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  hsize_t stored_chunks = 0;
  if (H5Dget_num_chunks(ds.get(), space.get(), &stored_chunks) < 0) r.Fail(name, "has an unreadable chunk index");
  if (stored_chunks != shape.count) {
    r.Fail(name, "stores " + std::to_string(stored_chunks) + " chunks of " + DimsText(shape.chunk) + ", its shape " +
                     DimsText(dims) + " has " + std::to_string(shape.count) + " (truncated or corrupted file)");
  }
  for (hsize_t c = 0; c < stored_chunks; ++c) {
    unsigned mask = 0;
    haddr_t address = 0;
    hsize_t size = 0;
    if (H5Dget_chunk_info(ds.get(), space.get(), c, nullptr, &mask, &address, &size) < 0) {
      r.Fail(name, "has an unreadable chunk index");
    }
    if (size != shape.bytes + overhead || mask != 0) {
      r.Fail(name, "chunk " + std::to_string(c) + " stores " + std::to_string(size) + " bytes, its shape " +
                       DimsText(shape.chunk) + " needs " + std::to_string(shape.bytes + overhead) +
                       " (corrupted chunk index)");
    }
  }
}

}  // namespace

void FileReader::RequireWithinLimit(const std::string& name, const std::string& what, std::uint64_t bytes) const {
  if (bytes <= max_bytes_) return;
  Fail(name, what + " = " + std::to_string(bytes) + " bytes, more than the loader's limit of " +
                 std::to_string(max_bytes_) +
                 " bytes: raise it with --max-table-bytes (LoadOptions::max_bytes) if the file is trusted");
}

// HDF5 1.10 sizes its chunk buffers from what the file claims, so a corrupted layout message or
// chunk index (a chunk larger than the dataset, a chunk shorter than its shape) makes it read or
// allocate out of bounds inside H5Dread. Contiguous storage must hold exactly the declared shape;
// chunked storage needs chunk dimensions within the dataset's, no filter but Fletcher-32, and
// every stored chunk exactly its shape's bytes (+ 4 for the checksum). Compact storage is refused
// (no writer of this format uses it).
void FileReader::CheckStorage(const std::string& name, Handle& ds, size_t element, const Dims& dims) const {
  Handle dcpl(H5Dget_create_plist(ds.get()), H5Pclose);
  if (!dcpl.ok()) Fail(name, "has unreadable creation properties (corrupted file?)");
  std::uint64_t bytes = element;
  for (hsize_t d : dims) bytes = SaturatingMultiply(bytes, d);
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_CONTIGUOUS) {
    CheckContiguous(*this, name, ds, bytes);
    return;
  }
  if (layout != H5D_CHUNKED) Fail(name, "has a storage layout other than contiguous or chunked (corrupted file?)");
  const ChunkShape shape = ChunkShapeOf(*this, name, dcpl, element, dims);
  const std::uint64_t overhead = FilterOverhead(*this, name, dcpl);
  CheckChunkIndex(*this, name, ds, dims, shape, overhead);
}

}  // namespace thrustlut::table_io_internal
