// The CSV row parser of `thrustlut allocate`: one "X,Y,N" row of demanded forces. Its own file so
// that it is unit-tested and fuzzed (tests/fuzz/fuzz_csv.cpp) apart from the command.
#pragma once

#include <string>

namespace thrustlut::cli {

/// `s` without leading and trailing blanks (space, tab, carriage return).
std::string TrimBlanks(const std::string& s);

/// Parses a row "X,Y,N" (fields trimmed; "nan" and "inf" parse, and the allocator reports them as
/// invalid; out-of-range numbers become +-inf). Returns false with *why naming the field and its
/// text when the row is malformed; tau is then partly written and must not be used.
bool ParseTauRow(const std::string& line, double tau[3], std::string* why);

}  // namespace thrustlut::cli
