// The thin YAML layer between scenario files and the plain option structs.
// Every key a section offers must be read exactly once: Finish() turns any key nobody
// asked for into an error. Errors name file, 1-based line, the full key path and what
// was expected.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <climits>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace semloc::sim {

class YamlSection {
 public:
  // overridden: key paths set from the command line (errors there name the command
  // line instead of a file line).
  YamlSection(YAML::Node node, std::string key_path, std::string file,
              std::shared_ptr<const std::set<std::string>> overridden = nullptr);

  bool Has(const std::string& key) const;
  // Optional scalars keep *value when the key is absent.
  void Get(const std::string& key, double* value, double min_exclusive = -INFINITY);
  void GetNonNegative(const std::string& key, double* value);
  void GetProbability(const std::string& key, double* value);
  void Get(const std::string& key, int* value, int min_inclusive = INT32_MIN);
  void Get(const std::string& key, bool* value);
  void Get(const std::string& key, std::string* value);
  void Get(const std::string& key, uint64_t* value);
  void Get(const std::string& key, Eigen::Vector3d* value);
  // Required keys: a missing key is an error at this section's line.
  double RequireDouble(const std::string& key, double min_exclusive = -INFINITY);
  std::string RequireString(const std::string& key);

  YamlSection Child(const std::string& key);           // a map; absent -> empty section
  std::vector<YamlSection> Sequence(const std::string& key);  // a list of maps
  // A list of numeric tuples, each of length in [min_len, max_len].
  std::vector<std::vector<double>> Tuples(const std::string& key, size_t min_len, size_t max_len);
  std::vector<double> Numbers(const std::string& key, size_t min_len, size_t max_len);

  void Finish() const;

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  [[noreturn]] void FailAt(const YAML::Node& node, const std::string& key, const std::string& what) const;

  const std::string& file() const { return file_; }
  const std::string& key_path() const { return key_path_; }
  const YAML::Node& node() const { return node_; }
  std::string Path(const std::string& key) const;
  YAML::Node Take(const std::string& key);  // marks used; null node when absent

 private:
  double ToDouble(const YAML::Node& n, const std::string& key) const;

  YAML::Node node_;
  std::string key_path_;
  std::string file_;
  std::set<std::string> used_;
  std::shared_ptr<const std::set<std::string>> overridden_;
};

// Applies "--set a.b.c=value" overrides to a loaded document. The value is parsed as
// YAML (so "true", "3", "[1, 2]" keep their types). Throws InputError on a bad spec.
// Returns the key path that was set.
std::string ApplyOverride(YAML::Node root, const std::string& assignment);

// A key that appears twice in one map of the document (YAML forbids it; yaml-cpp keeps
// the first silently) is an InputError naming the file, the second one's line and the
// first one's. So is a document that expands, through its aliases, to more than
// kMaxYamlNodes nodes or kMaxYamlDepth levels: about 400 bytes of aliases nested in
// aliases expand to 10^9 nodes, which no reader could walk.
inline constexpr long kMaxYamlNodes = 1'000'000;
inline constexpr int kMaxYamlDepth = 64;
void CheckNoDuplicateKeys(const YAML::Node& root, const std::string& file);

}  // namespace semloc::sim
