// One YAML reader for every input file (layouts, and sim's vessels, environments and scenarios):
// each value read through it, each error reported the same way, "file:line: field = value: rule",
// as an InputError (exit 2 on the command line). Shared by thrustlut_model and thrustlut_sim; not
// installed: it exposes yaml-cpp, which the installed headers do not.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "thrustlut/layout.hpp"

namespace thrustlut {

/// Context of one YAML document for messages: "file:line: path: what".
class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& path, const std::string& what) const;
  [[noreturn]] void FailAt(int line, const std::string& path, const std::string& what) const;

  /// A map with exactly the given keys allowed; `required` must all be present. Complex and
  /// repeated keys are refused (yaml-cpp would keep the first of repeated keys silently).
  void CheckKeys(const YAML::Node& map, const std::string& path, const std::set<std::string>& allowed,
                 const std::set<std::string>& required) const;

  double Number(const YAML::Node& node, const std::string& path) const;  ///< finite
  int Integer(const YAML::Node& node, const std::string& path) const;    ///< |v| <= 1e9
  std::string String(const YAML::Node& node, const std::string& path) const;
  bool Bool(const YAML::Node& node, const std::string& path) const;

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

/// Line (1-based) of a node, 0 when it has none.
inline int LineOf(const YAML::Node& n) { return n.IsDefined() ? n.Mark().line + 1 : 0; }

/// Parses a document; a syntax error or an empty document is an InputError naming `source`
/// ("empty <what>").
YAML::Node ParseYamlDocument(const std::string& yaml_text, const std::string& source, const std::string& what);

/// A file's text; InputError "path: cannot open <what>" when it cannot be read.
std::string ReadTextFile(const std::string& path, const std::string& what);

}  // namespace thrustlut
