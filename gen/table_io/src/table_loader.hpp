// Internal to thrustlut_table_io: the parts of LoadTable that live in different source files (the
// loader, the isolated reader, the version-1 conversion) and call each other.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "file_reader.hpp"
#include "thrustlut/table.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::table_io_internal {

// Loads the file `path` in this process, or (image not null) its bytes already in memory
// (table_loader.cpp).
// `prefix` (a group such as "/tables/2") reads a combination set's table; "" the file's root.
Table LoadTableFrom(const std::string& path, const LoadOptions& options, const std::string* image,
                    const std::string& prefix = "");
// A combination-set file (table_loader.cpp), or (prefix a group such as "/tables/1") a combination
// set stored in a failure set of format 5; `utilisation` (if not null) receives its box tables'
// stored node utilisation, table after table (empty when none is stored).
TableSet LoadTableSetFrom(const std::string& path, const LoadOptions& options, const std::string* image,
                          const std::string& prefix = "", std::vector<double>* utilisation = nullptr);

// A failure-set file (table_loader.cpp).
FailureSet LoadFailureSetFrom(const std::string& path, const LoadOptions& options, const std::string* image);

// The isolated reader (isolated_reader.cpp). The whole file in memory, refused beyond `limit` bytes.
std::string ReadWholeFile(const std::string& path, std::uint64_t limit);
// Loads `image` in a child process under options.isolate_seconds; returns when the child loaded
// it, throws InputError when it refused, crashed or ran out of time.
// What the child loads: a table, a combination set, or whichever the file's format_version says.
enum class ProbeKind { kTable, kSet, kFailureSet, kAny };
void ProbeInChild(const std::string& path, const LoadOptions& options, const std::string& image,
                  ProbeKind kind = ProbeKind::kTable);
// The root's format_version of the file (or of its image) after checking its format attribute.
int ReadFileVersion(const std::string& path, const LoadOptions& options, const std::string* image);

// Format version 1 (v1_conversion.cpp). The per-node arrays of a v1 file, whose /table/c holds the
// null-space coefficients of `nodes` nodes: T~, scale and target, from t's P, V2 and grid.
void ReadV1NodeArrays(const FileReader& r, const Dims& nodes, const std::string& grid_why, Table* t);
// Version 1 stored no objective values: |T~|^2 of every node (the only objective it had).
void ComputeV1Objective(Table* t);

}  // namespace thrustlut::table_io_internal
