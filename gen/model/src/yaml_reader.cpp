// The one YAML reader of every input file (yaml_reader.hpp).
#include "thrustlut/yaml_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace thrustlut {

void YamlReader::Fail(const YAML::Node& node, const std::string& path, const std::string& what) const {
  std::ostringstream s;
  s << source_;
  if (node.IsDefined() && node.Mark().line >= 0) s << ":" << node.Mark().line + 1;
  s << ": " << path << ": " << what;
  throw InputError(s.str());
}

void YamlReader::FailAt(int line, const std::string& path, const std::string& what) const {
  std::ostringstream s;
  s << source_;
  if (line > 0) s << ":" << line;
  s << ": " << path << ": " << what;
  throw InputError(s.str());
}

void YamlReader::CheckKeys(const YAML::Node& map, const std::string& path, const std::set<std::string>& allowed,
                           const std::set<std::string>& required) const {
  if (!map.IsMap()) Fail(map, path.empty() ? "(top level)" : path, "must be a mapping (key: value pairs)");
  std::set<std::string> seen;
  for (const auto& kv : map) {
    // A complex key ("? [a, b]: 1", "? {a: 1}: 2") is not a name: refuse it rather than let
    // yaml-cpp's conversion throw (found by the layout fuzzer).
    if (!kv.first.IsScalar()) Fail(kv.first, path.empty() ? "(top level)" : path, "keys must be plain names, not lists or mappings");
    const std::string key = kv.first.Scalar();
    // yaml-cpp keeps the first of repeated keys: a repeated key is an ignored value.
    if (!seen.insert(key).second) Fail(kv.first, path.empty() ? key : path + "." + key, "duplicate key");
    if (allowed.count(key) == 0) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(kv.first, path.empty() ? key : path + "." + key, "unknown key (allowed: " + list + ")");
    }
  }
  for (const auto& r : required) {
    if (!map[r]) Fail(map, path.empty() ? r : path + "." + r, "missing required key");
  }
}

double YamlReader::Number(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) Fail(node, path, "must be a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    Fail(node, path + " = '" + node.Scalar() + "'", "must be a number");
  }
  if (!std::isfinite(v)) Fail(node, path + " = " + node.Scalar(), "must be finite");
  return v;
}

int YamlReader::Integer(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) Fail(node, path, "must be an integer");
  long long v = 0;
  try {
    v = node.as<long long>();
  } catch (const YAML::Exception&) {
    Fail(node, path + " = '" + node.Scalar() + "'", "must be an integer");
  }
  if (v < -1000000000LL || v > 1000000000LL) Fail(node, path + " = " + node.Scalar(), "out of range");
  return static_cast<int>(v);
}

std::string YamlReader::String(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) Fail(node, path, "must be a string");
  return node.Scalar();
}

bool YamlReader::Bool(const YAML::Node& node, const std::string& path) const {
  if (node.IsScalar()) {
    const std::string& v = node.Scalar();
    if (v == "true") return true;
    if (v == "false") return false;
  }
  Fail(node, path + (node.IsScalar() ? " = '" + node.Scalar() + "'" : std::string()), "must be true or false");
}

YAML::Node ParseYamlDocument(const std::string& yaml_text, const std::string& source, const std::string& what) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    // ParserException and every other yaml-cpp error while loading: a syntax error at a mark.
    std::ostringstream s;
    s << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": YAML syntax error: " << e.msg;
    throw InputError(s.str());
  }
  if (!root.IsDefined() || root.IsNull()) throw InputError(source + ": empty " + what);
  return root;
}

std::string ReadTextFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open " + what);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read " + what);
  return text.str();
}

}  // namespace thrustlut
