#pragma once
// The strict YAML reader shared by the scenario and batch loaders.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "scenario.hpp"
#include "text.hpp"

namespace formation::sim {

/// Reads one YAML document with strict checks and positions for every message: each check
/// throws InputError at the offending node (`FILE:LINE:COLUMN: error: KEY: WHAT`).
/// `document` names the whole file in messages about its top level ("the scenario").
class YamlReader {
 public:
  explicit YamlReader(std::string file, std::string document = "the scenario")
      : file_(std::move(file)), document_(std::move(document)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const { fail(placeOf(at), what); }
  [[noreturn]] void fail(const YAML::Mark& m, const std::string& what) const {
    throw InputError(file_, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1, what);
  }
  void warn(const YAML::Node& at, const std::string& what, std::vector<Warning>& out) const {
    const YAML::Mark m = placeOf(at);
    out.push_back({file_, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1, what});
  }

  /// Remembers the key of every empty value (`key:` with nothing after it) under `node`: the
  /// parser marks an empty value at the next token, often on a later line, so messages about
  /// it point at its key instead.
  void indexEmptyValues(const YAML::Node& node, int depth = 0) {
    if (depth > 64) return;
    if (node.IsMap()) {
      for (auto it = node.begin(); it != node.end(); ++it) {
        if (it->second.IsNull()) empty_values_.emplace_back(it->second, it->first.Mark());
        indexEmptyValues(it->second, depth + 1);
      }
    } else if (node.IsSequence()) {
      for (const auto& item : node) indexEmptyValues(item, depth + 1);
    }
  }

  /// The place to report for `at`: its own mark, its key's for an empty value, 1:1 if absent.
  YAML::Mark placeOf(const YAML::Node& at) const {
    if (!at.IsDefined()) return YAML::Mark::null_mark();
    if (at.IsNull())
      for (const auto& [value, key_mark] : empty_values_)
        if (value.is(at)) return key_mark;
    return at.Mark();
  }

  /// Checks that `node` is a mapping whose keys are all in `allowed`, with no duplicates.
  void checkMap(const YAML::Node& node, const std::string& path, const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, (path.empty() ? document_ : path) + ": expected a mapping");
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar())
        fail(it->first, (path.empty() ? document_ : path) + ": keys must be plain words");
      const std::string key = it->first.Scalar();
      const std::string full = path.empty() ? key : path + "." + key;
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        fail(it->first, "unknown key '" + full + "'" + didYouMean(key, allowed) + "; expected one of: " + join(allowed));
      if (!seen.insert(key).second) fail(it->first, "duplicate key '" + full + "'");
    }
  }

  static std::string keyPath(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  YAML::Node required(const YAML::Node& map, const std::string& path, const std::string& key) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, "missing required key '" + keyPath(path, key) + "'");
    return n;
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key + ": expected a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key + ": expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, key + ": expected a finite number, got '" + n.Scalar() + "'");
    return v;
  }

  double number(const YAML::Node& map, const std::string& path, const std::string& key, double fallback,
                const char* range = nullptr, const std::function<bool(double)>& ok = {}) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    return checked(n, keyPath(path, key), number(n, keyPath(path, key)), range, ok);
  }

  double requiredNumber(const YAML::Node& map, const std::string& path, const std::string& key,
                        const char* range = nullptr, const std::function<bool(double)>& ok = {}) const {
    const YAML::Node n = required(map, path, key);
    return checked(n, keyPath(path, key), number(n, keyPath(path, key)), range, ok);
  }

  double checked(const YAML::Node& n, const std::string& key, double v, const char* range,
                 const std::function<bool(double)>& ok) const {
    if (ok && !ok(v)) fail(n, key + ": expected a number " + range + ", got " + n.Scalar());
    return v;
  }

  long long integer(const YAML::Node& map, const std::string& path, const std::string& key, long long fallback,
                    long long min_value) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    const std::string full = keyPath(path, key);
    if (!n.IsScalar()) fail(n, full + ": expected an integer");
    long long v = 0;
    const std::string& text = n.Scalar();
    auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size())
      fail(n, full + ": expected an integer, got '" + text + "'");
    if (v < min_value) fail(n, full + ": expected an integer >= " + std::to_string(min_value) + ", got " + text);
    return v;
  }

  bool boolean(const YAML::Node& map, const std::string& path, const std::string& key, bool fallback) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    if (!n.IsScalar()) fail(n, keyPath(path, key) + ": expected true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, keyPath(path, key) + ": expected true or false, got '" + n.Scalar() + "'");
    }
  }

  std::string string(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key + ": expected a string");
    return n.Scalar();
  }

  std::string choice(const YAML::Node& n, const std::string& key, const std::vector<std::string>& options) const {
    const std::string v = string(n, key);
    if (std::find(options.begin(), options.end(), v) == options.end())
      fail(n, key + ": unknown value '" + v + "'" + didYouMean(v, options) + "; expected one of: " + join(options));
    return v;
  }

  V3 vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(n, key + ": expected a list of 3 numbers [x, y, z]");
    if (n.size() != 3)
      fail(n, key + ": expected a list of 3 numbers [x, y, z], got " + std::to_string(n.size()) + " values");
    V3 v;
    for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = number(n[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

  std::vector<V3> vec3List(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(n, key + ": expected a list of [x, y, z] points");
    std::vector<V3> out;
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(vec3(n[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::string document_;
  std::vector<std::pair<YAML::Node, YAML::Mark>> empty_values_;
};

}  // namespace formation::sim
