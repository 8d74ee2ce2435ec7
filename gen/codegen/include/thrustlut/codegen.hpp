// Generated headers: a table compiled into a controller, no loading at all (docs/formats.md).
#pragma once

#include <string>

#include "thrustlut/table.hpp"

namespace thrustlut {

/// C++17 header: `namespace thrustlut::tables::<name>` with the arrays as `inline constexpr` data
/// (hexadecimal floating literals: they read back bit for bit), named size constants and
/// `kTable`, a thrustlut::TableData to build a TableView from. No timestamp: the same table gives
/// the same bytes. Compiles with -std=c++17 -Wall -Wextra -Werror against the runtime headers.
std::string GenerateCppHeader(const Table& table);

/// C99 header for the C API: `static const` arrays prefixed `thrustlut_<name>_` and a function
/// `thrustlut_<name>_table()` returning a thrustlut_table.
std::string GenerateCHeader(const Table& table);

}  // namespace thrustlut
