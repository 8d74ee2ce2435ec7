// Internal to thrustlut_table_io: the parts of LoadTable that live in different source files (the
// loader and the isolated reader) and call each other.
#pragma once

#include <cstdint>
#include <string>

#include "file_reader.hpp"
#include "thrustlut/table.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::table_io_internal {

// Loads the file `path` in this process, or (image not null) its bytes already in memory
// (table_loader.cpp).
Table LoadTableFrom(const std::string& path, const LoadOptions& options, const std::string* image);

// The isolated reader (isolated_reader.cpp). The whole file in memory, refused beyond `limit` bytes.
std::string ReadWholeFile(const std::string& path, std::uint64_t limit);
// Loads `image` in a child process under options.isolate_seconds; returns when the child loaded
// it, throws InputError when it refused, crashed or ran out of time.
void ProbeInChild(const std::string& path, const LoadOptions& options, const std::string& image);

}  // namespace thrustlut::table_io_internal
