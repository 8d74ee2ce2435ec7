// HDF5 table files, format version 2; version 1 files are read and converted (docs/formats.md).
#pragma once

#include <string>

#include "thrustlut/table.hpp"

namespace thrustlut {

inline constexpr const char* kTableFormatName = "thrustlut-table";

/// Writes `table` to `path` atomically (temporary file in the same folder, renamed at the end).
/// Same table, same bytes: no timestamps are stored. Every dataset has a Fletcher-32 checksum.
/// Throws std::runtime_error naming the file on failure; an existing file is then untouched.
void WriteTable(const Table& table, const std::string& path);

/// Reads and checks a table file: format and version, every dataset's presence, type and shape,
/// their consistency, finite data, checksums, layout ranges and the layout hash. A version-1 file
/// (null-space coefficients c) is converted to T~ = P tau + V2 c per node. Throws InputError
/// "FILE: /dataset: what is wrong" on any failure; a file is never read half.
Table LoadTable(const std::string& path);

}  // namespace thrustlut
