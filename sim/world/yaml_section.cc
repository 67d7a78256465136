#include "sim/world/yaml_section.h"

#include <cmath>
#include <map>
#include <sstream>

#include "core/error.h"

namespace semloc::sim {
namespace {
constexpr const char* kCommandLine = "<command line --set>";

std::string Describe(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

YamlSection::YamlSection(YAML::Node node, std::string key_path, std::string file,
                         std::shared_ptr<const std::set<std::string>> overridden)
    : node_(std::move(node)), key_path_(std::move(key_path)), file_(std::move(file)),
      overridden_(std::move(overridden)) {}

std::string YamlSection::Path(const std::string& key) const {
  return key_path_.empty() ? key : key_path_ + "." + key;
}

void YamlSection::FailAt(const YAML::Node& node, const std::string& key, const std::string& what) const {
  const YAML::Mark mark = node.Mark();
  bool from_command_line = mark.line < 0;
  if (overridden_) {
    const std::string full = Path(key);
    for (const std::string& o : *overridden_) {
      if (full == o || full.rfind(o + ".", 0) == 0 || full.rfind(o + "[", 0) == 0) from_command_line = true;
    }
  }
  if (from_command_line) throw InputError(kCommandLine, 0, "key '" + Path(key) + "': " + what);
  throw InputError(file_, mark.line + 1, "key '" + Path(key) + "': " + what);
}

void YamlSection::Fail(const std::string& key, const std::string& what) const {
  if (node_.IsMap() && node_[key]) FailAt(node_[key], key, what);
  FailAt(node_, key, what);
}

bool YamlSection::Has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YAML::Node YamlSection::Take(const std::string& key) {
  used_.insert(key);
  if (!node_.IsMap()) return YAML::Node();
  return node_[key];
}

double YamlSection::ToDouble(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) FailAt(n, key, "expected a number");
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    FailAt(n, key, "expected a number, found '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) FailAt(n, key, "expected a finite number");
  return v;
}

void YamlSection::Get(const std::string& key, double* value, double min_exclusive) {
  const YAML::Node n = Take(key);
  if (!n) return;
  *value = ToDouble(n, key);
  if (!(*value > min_exclusive)) {
    FailAt(n, key, "expected a value > " + Describe(min_exclusive) + ", found " + Describe(*value));
  }
}

void YamlSection::GetNonNegative(const std::string& key, double* value) {
  const YAML::Node n = Take(key);
  if (!n) return;
  *value = ToDouble(n, key);
  if (*value < 0) FailAt(n, key, "expected a value >= 0, found " + Describe(*value));
}

void YamlSection::GetProbability(const std::string& key, double* value) {
  const YAML::Node n = Take(key);
  if (!n) return;
  *value = ToDouble(n, key);
  if (*value < 0 || *value > 1) FailAt(n, key, "expected a probability in [0, 1], found " + Describe(*value));
}

void YamlSection::Get(const std::string& key, int* value, int min_inclusive) {
  const YAML::Node n = Take(key);
  if (!n) return;
  if (!n.IsScalar()) FailAt(n, key, "expected an integer");
  try {
    *value = n.as<int>();
  } catch (const YAML::Exception&) {
    FailAt(n, key, "expected an integer, found '" + n.Scalar() + "'");
  }
  if (*value < min_inclusive) {
    FailAt(n, key, "expected an integer >= " + std::to_string(min_inclusive) + ", found " + std::to_string(*value));
  }
}

void YamlSection::Get(const std::string& key, uint64_t* value) {
  const YAML::Node n = Take(key);
  if (!n) return;
  if (!n.IsScalar()) FailAt(n, key, "expected a non-negative integer");
  try {
    *value = n.as<uint64_t>();
  } catch (const YAML::Exception&) {
    FailAt(n, key, "expected a non-negative integer, found '" + n.Scalar() + "'");
  }
}

void YamlSection::Get(const std::string& key, bool* value) {
  const YAML::Node n = Take(key);
  if (!n) return;
  if (!n.IsScalar()) FailAt(n, key, "expected true or false");
  try {
    *value = n.as<bool>();
  } catch (const YAML::Exception&) {
    FailAt(n, key, "expected true or false, found '" + n.Scalar() + "'");
  }
}

void YamlSection::Get(const std::string& key, std::string* value) {
  const YAML::Node n = Take(key);
  if (!n) return;
  if (!n.IsScalar()) FailAt(n, key, "expected a string");
  *value = n.Scalar();
}

void YamlSection::Get(const std::string& key, Eigen::Vector3d* value) {
  if (!Has(key)) {
    Take(key);
    return;
  }
  const std::vector<double> v = Numbers(key, 3, 3);
  *value = {v[0], v[1], v[2]};
}

double YamlSection::RequireDouble(const std::string& key, double min_exclusive) {
  if (!Has(key)) Fail(key, "missing required key (expected a number)");
  double v = 0;
  Get(key, &v, min_exclusive);
  return v;
}

std::string YamlSection::RequireString(const std::string& key) {
  if (!Has(key)) Fail(key, "missing required key (expected a string)");
  std::string v;
  Get(key, &v);
  if (v.empty()) Fail(key, "expected a non-empty string");
  return v;
}

YamlSection YamlSection::Child(const std::string& key) {
  const YAML::Node n = Take(key);
  if (!n || n.IsNull()) return YamlSection(YAML::Node(YAML::NodeType::Map), Path(key), file_, overridden_);
  if (!n.IsMap()) FailAt(n, key, "expected a map of keys");
  return YamlSection(n, Path(key), file_, overridden_);
}

std::vector<YamlSection> YamlSection::Sequence(const std::string& key) {
  const YAML::Node n = Take(key);
  std::vector<YamlSection> out;
  if (!n || n.IsNull()) return out;
  if (!n.IsSequence()) FailAt(n, key, "expected a list");
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) FailAt(n[i], item, "expected a map of keys");
    out.emplace_back(n[i], Path(item), file_, overridden_);
  }
  return out;
}

std::vector<double> YamlSection::Numbers(const std::string& key, size_t min_len, size_t max_len) {
  const YAML::Node n = Take(key);
  if (!n) Fail(key, "missing required key (expected a list of numbers)");
  if (!n.IsSequence() || n.size() < min_len || n.size() > max_len) {
    FailAt(n, key, min_len == max_len ? "expected a list of " + std::to_string(min_len) + " numbers"
                                      : "expected a list of " + std::to_string(min_len) + " to " +
                                            std::to_string(max_len) + " numbers");
  }
  std::vector<double> v;
  for (size_t i = 0; i < n.size(); ++i) v.push_back(ToDouble(n[i], key + "[" + std::to_string(i) + "]"));
  return v;
}

std::vector<std::vector<double>> YamlSection::Tuples(const std::string& key, size_t min_len, size_t max_len) {
  const YAML::Node n = Take(key);
  if (!n) Fail(key, "missing required key (expected a list of points)");
  if (!n.IsSequence()) FailAt(n, key, "expected a list of points");
  std::vector<std::vector<double>> out;
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    const YAML::Node& p = n[i];
    if (!p.IsSequence() || p.size() < min_len || p.size() > max_len) {
      FailAt(p, item, "expected a point of " + std::to_string(min_len) +
                          (min_len == max_len ? "" : " or " + std::to_string(max_len)) + " numbers");
    }
    std::vector<double> v;
    for (size_t j = 0; j < p.size(); ++j) v.push_back(ToDouble(p[j], item + "[" + std::to_string(j) + "]"));
    out.push_back(std::move(v));
  }
  return out;
}

void YamlSection::Finish() const {
  if (!node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (!used_.count(key)) FailAt(it->first, key, "unknown key");
  }
}

std::string ApplyOverride(YAML::Node root, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(kCommandLine, 0, "'" + assignment + "': expected key.path=value");
  }
  const std::string path = assignment.substr(0, eq);
  if (path.back() == '.') throw InputError(kCommandLine, 0, "'" + assignment + "': empty key in path");
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError(kCommandLine, 0, "'" + assignment + "': bad value: " + e.msg);
  }
  try {
    CheckNoDuplicateKeys(value, kCommandLine);  // a value is a document too
  } catch (const InputError& e) {
    // e names the value's own line: keep its message only.
    const std::string what = e.what();
    const size_t at = what.find(": ", std::string(kCommandLine).size());
    throw InputError(kCommandLine, 0, "'" + path + "': " + (at == std::string::npos ? what : what.substr(at + 2)));
  }
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) throw InputError(kCommandLine, 0, "'" + assignment + "': empty key in path");
    keys.push_back(k);
  }
  if (!root.IsMap()) throw InputError(kCommandLine, 0, "'" + assignment + "': the document is not a map");
  YAML::Node node = root;
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    {
      const YAML::Node child = node[keys[i]];
      if (!child.IsDefined() || child.IsNull()) {
        node[keys[i]] = YAML::Node(YAML::NodeType::Map);
      } else if (!child.IsMap()) {
        throw InputError(kCommandLine, 0, "'" + assignment + "': '" + keys[i] + "' is not a section");
      }
    }
    const YAML::Node next = node[keys[i]];
    node.reset(next);
  }
  node[keys.back()] = value;
  return path;
}

namespace {
// nodes: those visited so far, an alias's target counted each time it is reached, so
// that a document whose aliases expand it (a "billion laughs") is refused in bounded time.
void CheckNode(const YAML::Node& n, const std::string& file, const std::string& path, int depth, long* nodes) {
  if (++*nodes > kMaxYamlNodes || depth > kMaxYamlDepth) {
    throw InputError(file, n.Mark().line + 1,
                     "the document expands to more than " + std::to_string(kMaxYamlNodes) + " nodes or " +
                         std::to_string(kMaxYamlDepth) + " levels (aliases nested in aliases?) at '" + path + "'");
  }
  if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) CheckNode(n[i], file, path + "[" + std::to_string(i) + "]", depth + 1, nodes);
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& kv : n) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
    const std::string full = path.empty() ? key : path + "." + key;
    const int line = kv.first.Mark().line + 1;
    const auto [it, inserted] = first_line.emplace(key, line);
    if (!inserted) {
      throw InputError(file, line, "key '" + full + "' appears twice (first at line " + std::to_string(it->second) + ")");
    }
    CheckNode(kv.second, file, full, depth + 1, nodes);
  }
}
}  // namespace

void CheckNoDuplicateKeys(const YAML::Node& root, const std::string& file) {
  long nodes = 0;
  CheckNode(root, file, "", 0, &nodes);
}

}  // namespace semloc::sim
