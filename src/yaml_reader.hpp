#pragma once
// The strict YAML reader shared by the scenario and batch loaders.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include <formation/validate.hpp>

#include "diagnostics.hpp"
#include "text.hpp"

namespace formation::sim {

using V3 = Vec3<double>;  // as scenario.hpp names it

/// Limits on what the loaders read (INTERFACES.md "Limits"). Each is an error naming the file,
/// the place and the limit, never a crash: every file that is read goes through
/// readInputFile() and parseYamlDocument().
struct InputLimits {
  static constexpr std::uintmax_t max_file_bytes = 4u << 20;  ///< 4 MiB per input file
  static constexpr std::size_t max_nodes = 1000000;           ///< nodes with every alias expanded
  static constexpr int max_depth = 64;                        ///< nesting of lists and mappings
  static constexpr std::size_t max_documents = 1000;  ///< '---' documents (all but one empty)
};

/// Reads a whole input file: regular files only (no FIFO, device or socket, so never a block
/// or an endless read), at most InputLimits::max_file_bytes. `what` names it in messages
/// ("scenario file", "batch file 'b.yaml'"). Errors go to `fail` (which must throw).
std::string readInputFile(const std::string& path, const std::string& what,
                          const std::function<void(const std::string&)>& fail);

/// The same with another size limit: at most `max_bytes`, named `limit_name` in messages
/// ("64 MiB", for a series file).
std::string readInputFile(const std::string& path, const std::string& what,
                          std::uintmax_t max_bytes, const std::string& limit_name,
                          const std::function<void(const std::string&)>& fail);

/// Parses YAML text that must hold one document (empty documents after it are allowed) and
/// returns it (a null node for an empty text). Before anything is built, one pass over the
/// parser's events checks the limits: nesting depth, nodes with aliases expanded (refuses
/// "billion laughs" and cyclic aliases), the number of documents, and parser stalls (a lone
/// ',' makes yaml-cpp 0.7's LoadAll loop for ever). Throws InputError naming `file`;
/// `document` names the file's kind in the second-document message ("a scenario file").
YAML::Node parseYamlDocument(const std::string& text, const std::string& file,
                             const std::string& document);

/// Sets `key` (dotted, e.g. gains.rbf.a) of `root` to `value`, creating mappings as needed (the
/// batch runner's grid and draws, formation_sim's --set). Returns an error text when a part of
/// the path exists and is not a mapping, else "".
std::string setDotted(YAML::Node root, const std::string& key, const YAML::Node& value);

/// Sets `key` (dotted) of `root` to `*value`, or with `value` null deletes it, creating mappings
/// as needed (a deletion creates nothing). With `lists`, a part that meets a list is an index
/// into it (formation.offsets.1.0); without, a list on the way is an error as a single value is
/// (setDotted). Returns an error text when the path cannot be walked, else "".
std::string editDotted(YAML::Node root, const std::string& key, const YAML::Node* value,
                       bool lists);

/// The node at the dotted `key` of `root`, list items by index (formation.offsets.1), or an
/// undefined node where the tree has no such key. Reading never inserts keys.
YAML::Node findDotted(const YAML::Node& root, const std::string& key);

/// Whether the loader's message about a scenario with `key` set names the key itself, or a part
/// of its path, rather than its value ("unknown key 'gains.rbf.alpha'", or "unknown key 'gain'"
/// for gain.rbf.a).
bool isKeyError(const std::string& message, const std::string& key);

/// Whether a mark is a place in the parsed text: not the null mark (no node) nor the mark of a
/// node built in memory (yaml-cpp gives those offset 0, line 0, column 0, which in a file only the
/// document's very first node has). InputError::placed and Warning::placed.
inline bool markPlaced(const YAML::Mark& m) {
  return m.line >= 0 && !(m.pos == 0 && m.line == 0 && m.column == 0);
}

/// Reads one YAML document with strict checks and positions for every message: each check
/// throws InputError at the offending node (`FILE:LINE:COLUMN: error: KEY: WHAT`).
/// `document` names the whole file in messages about its top level ("the scenario").
class YamlReader {
 public:
  explicit YamlReader(std::string file, std::string document = "the scenario")
      : file_(std::move(file)), document_(std::move(document)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    fail(placeOf(at), what);
  }
  [[noreturn]] void fail(const YAML::Mark& m, const std::string& what) const {
    InputError e(file_, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1, what);
    e.placed = markPlaced(m);
    throw e;
  }
  void warn(const YAML::Node& at, const std::string& what, std::vector<Warning>& out) const {
    const YAML::Mark m = placeOf(at);
    out.push_back({file_, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1, what,
                   markPlaced(m)});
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
  void checkMap(const YAML::Node& node, const std::string& path,
                const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, (path.empty() ? document_ : path) + ": expected a mapping");
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar())
        fail(it->first, (path.empty() ? document_ : path) + ": keys must be plain words");
      const std::string key = it->first.Scalar();
      const std::string full = path.empty() ? key : path + "." + key;
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        fail(it->first, "unknown key '" + shortText(full) + "'" + didYouMean(key, allowed) +
                            "; expected one of: " + join(allowed));
      if (!seen.insert(key).second) fail(it->first, "duplicate key '" + shortText(full) + "'");
    }
  }

  static std::string keyPath(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  YAML::Node required(const YAML::Node& map, const std::string& path,
                      const std::string& key) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, "missing required key '" + keyPath(path, key) + "'");
    return n;
  }

  /// A number key: parseNumber's rule (text.hpp), the one the series files' fields follow.
  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key + ": expected a number");
    double v = 0;
    const NumberText read = parseNumber(n.Scalar(), v);
    if (read == NumberText::not_a_number)
      fail(n, key + ": expected a number, got '" + shortText(n.Scalar()) + "'");
    if (read == NumberText::not_finite)
      fail(n, key + ": expected a finite number, got '" + shortText(n.Scalar()) + "'");
    return v;
  }

  /// A number key that may also be an infinity (a limit that may be none, NumberRule::infinite):
  /// YAML's spellings of it (.inf, +.inf, -.inf in any case form) or a number (number()).
  double numberOrInfinity(const YAML::Node& n, const std::string& key) const {
    if (n.IsScalar()) {
      static const char* const plus[] = {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"};
      static const char* const minus[] = {"-.inf", "-.Inf", "-.INF"};
      for (const char* w : plus)
        if (n.Scalar() == w) return std::numeric_limits<double>::infinity();
      for (const char* w : minus)
        if (n.Scalar() == w) return -std::numeric_limits<double>::infinity();
    }
    return number(n, key);
  }

  double number(const YAML::Node& map, const std::string& path, const std::string& key,
                double fallback, const char* range = nullptr,
                const std::function<bool(double)>& ok = {}) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    return checked(n, keyPath(path, key), number(n, keyPath(path, key)), range, ok);
  }

  /// map[key] (fallback when absent), finite and within a library rule (formation/validate.hpp).
  double number(const YAML::Node& map, const std::string& path, const std::string& key,
                double fallback, const NumberRule& rule) const {
    return number(map, path, key, fallback, rule.range, [&rule](double v) { return rule(v); });
  }

  double requiredNumber(const YAML::Node& map, const std::string& path, const std::string& key,
                        const NumberRule& rule) const {
    return requiredNumber(map, path, key, rule.range, [&rule](double v) { return rule(v); });
  }

  double requiredNumber(const YAML::Node& map, const std::string& path, const std::string& key,
                        const char* range = nullptr,
                        const std::function<bool(double)>& ok = {}) const {
    const YAML::Node n = required(map, path, key);
    return checked(n, keyPath(path, key), number(n, keyPath(path, key)), range, ok);
  }

  double checked(const YAML::Node& n, const std::string& key, double v, const char* range,
                 const std::function<bool(double)>& ok) const {
    if (ok && !ok(v))
      fail(n, key + ": expected a number " + range + ", got " + shortText(n.Scalar()));
    return v;
  }

  /// The one reader of every integer key (scenario, batch and shard files): the whole scalar
  /// as a decimal integer (an optional '-', digits), range-checked on its 64-bit value before
  /// any narrowing: [min_value, max_value] with min_value >= INT64_MIN and max_value <=
  /// UINT64_MAX, so both the signed and the unsigned 64-bit ranges are expressible. A number
  /// out of range or beyond 64 bits is an error naming the range (`KEY: expected an integer
  /// from MIN to MAX, got TEXT`), never a wrapped value; text that is not an integer is `KEY:
  /// expected an integer from MIN to MAX, got 'TEXT'`. Returns the value as unsigned 64 bits
  /// with `negative` set when it is below zero (the caller narrows it: checkedInteger<Int>).
  struct Integer64 {
    bool negative = false;
    std::uint64_t magnitude = 0;
  };
  Integer64 checkedInteger64(const YAML::Node& n, const std::string& key, long long min_value,
                             std::uint64_t max_value) const {
    const std::string range = integerRange(min_value, max_value);
    if (!n.IsScalar()) fail(n, key + ": expected an integer " + range);
    const std::string& text = n.Scalar();
    Integer64 v;
    const char* p = text.data();
    const char* end = p + text.size();
    if (p != end && *p == '-') {
      v.negative = true;
      ++p;
    }
    const bool digits = p != end && *p >= '0' && *p <= '9';
    auto r = std::from_chars(p, end, v.magnitude);
    if (!digits || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range) || r.ptr != end)
      fail(n, key + ": expected an integer " + range + ", got '" + shortText(text) + "'");
    bool in_range = r.ec == std::errc();
    if (in_range && v.negative) {
      // -magnitude >= min_value, computed without overflow (min_value may be INT64_MIN).
      in_range = v.magnitude == 0 ||
                 (min_value < 0 && v.magnitude <= static_cast<std::uint64_t>(-(min_value + 1)) + 1);
    } else if (in_range) {
      in_range = v.magnitude <= max_value &&
                 (min_value <= 0 || v.magnitude >= static_cast<std::uint64_t>(min_value));
    }
    if (!in_range) fail(n, key + ": expected an integer " + range + ", got " + shortText(text));
    if (v.magnitude == 0) v.negative = false;
    return v;
  }

  /// checkedInteger64 narrowed to `Int`, whose range must hold [min_value, max_value].
  template <class Int> Int checkedInteger(const YAML::Node& n, const std::string& key,
                                          long long min_value, std::uint64_t max_value) const {
    const Integer64 v = checkedInteger64(n, key, min_value, max_value);
    if (v.negative) return static_cast<Int>(-static_cast<long long>(v.magnitude - 1) - 1);
    return static_cast<Int>(v.magnitude);
  }

  /// `map[key]` through the checked reader with a library rule (formation/validate.hpp), narrowed
  /// to int; `fallback` when the key is absent.
  int integer(const YAML::Node& map, const std::string& path, const std::string& key, int fallback,
              const IntegerRule& rule) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    static_assert(sizeof(int) >= 4, "int narrower than 32 bits");
    return checkedInteger<int>(n, keyPath(path, key), rule.min,
                               static_cast<std::uint64_t>(rule.max));
  }

  /// "from MIN to MAX".
  static std::string integerRange(long long min_value, std::uint64_t max_value) {
    return "from " + std::to_string(min_value) + " to " + std::to_string(max_value);
  }

  /// At most 60 characters of `text` for a message (a 30,000-character value stays one short line).
  static std::string shortText(const std::string& text) {
    return text.size() <= 60 ? text : text.substr(0, 57) + "...";
  }

  bool boolean(const YAML::Node& map, const std::string& path, const std::string& key,
               bool fallback) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    if (!n.IsScalar()) fail(n, keyPath(path, key) + ": expected true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, keyPath(path, key) + ": expected true or false, got '" + shortText(n.Scalar()) + "'");
    }
  }

  std::string string(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key + ": expected a string");
    return n.Scalar();
  }

  /// A name of letters, digits, '_' and '-' (a folder or phase name). Checked in linear time:
  /// never std::regex on user text (it recurses per character: a long value overflows the stack).
  std::string plainName(const YAML::Node& n, const std::string& key) const {
    const std::string v = string(n, key);
    if (!isPlainName(v))
      fail(n, key + ": expected letters, digits, '_' or '-' only, got '" + shortText(v) + "'");
    checkNameLength(n, key, v);
    return v;
  }

  /// A name is at most kMaxNameLength characters (it names a folder, with room for the
  /// staging folder's `.NAME.staging-PID` within a file system's 255 bytes).
  void checkNameLength(const YAML::Node& n, const std::string& key, const std::string& v) const {
    if (v.size() > kMaxNameLength)
      fail(n, key + ": at most " + std::to_string(kMaxNameLength) +
                  " characters (it names a folder), got " + std::to_string(v.size()) + " ('" +
                  shortText(v) + "')");
  }

  std::string choice(const YAML::Node& n, const std::string& key,
                     const std::vector<std::string>& options) const {
    const std::string v = string(n, key);
    if (std::find(options.begin(), options.end(), v) == options.end())
      fail(n, key + ": unknown value '" + shortText(v) + "'" + didYouMean(v, options) +
                  "; expected one of: " + join(options));
    return v;
  }

  V3 vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(n, key + ": expected a list of 3 numbers [x, y, z]");
    if (n.size() != 3)
      fail(n, key + ": expected a list of 3 numbers [x, y, z], got " + std::to_string(n.size()) +
                  " values");
    V3 v;
    for (std::size_t i = 0; i < 3; ++i)
      v[static_cast<Eigen::Index>(i)] = number(n[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

  std::vector<V3> vec3List(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(n, key + ": expected a list of [x, y, z] points");
    std::vector<V3> out;
    for (std::size_t i = 0; i < n.size(); ++i)
      out.push_back(vec3(n[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::string document_;
  std::vector<std::pair<YAML::Node, YAML::Mark>> empty_values_;
};

// ---- field tables (formation/fields.hpp) ----------------------------------------------------

/// The keys of the table of `S` (every field, those read by hand too), then `extra` (with
/// `extra_first`, before them: a section's `type`): the key list of checkMap, which suggests
/// the nearest for an unknown key.
template <class S>
std::vector<std::string> fieldKeys(std::vector<std::string> extra = {}, bool extra_first = false) {
  std::vector<std::string> keys;
  keys.reserve(fieldCount<S>() + extra.size());
  forEachField(Tag<S>{}, [&](const auto& f) { keys.emplace_back(f.key); });
  keys.insert(extra_first ? keys.begin() : keys.end(), extra.begin(), extra.end());
  return keys;
}

/// Reads one field of a table from `map` (left as it is when the key is absent): a number
/// or an integer through the reader's checked readers with the field's rule, a 3-vector as
/// [x, y, z] each within the rule (`KEY: expected EXPECTED`), a flag as true or false.
template <class F, class M> void readField(const YamlReader& r, const YAML::Node& map,
                                           const std::string& path, const F& f, M& value) {
  using Rule = typename F::RuleType;
  const YAML::Node n = f.required ? r.required(map, path, f.key) : map[f.key];
  if (!n) return;
  const std::string key = YamlReader::keyPath(path, f.key);
  if constexpr (std::is_same_v<Rule, IntegerRule>) {
    value = r.checkedInteger<M>(n, key, f.rule.min, static_cast<std::uint64_t>(f.rule.max));
  } else if constexpr (std::is_same_v<Rule, NumberRule> && IsFieldVector<M>::value) {
    const V3 v = f.per_axis && !n.IsSequence() ? V3::Constant(r.number(n, key)) : r.vec3(n, key);
    for (int k = 0; k < 3; ++k)
      if (!f.rule(v[k])) r.fail(n, key + ": expected " + f.expectedText());
    value = v.cast<typename M::Scalar>();
  } else if constexpr (std::is_same_v<Rule, NumberRule>) {
    const double x = f.rule.infinite ? r.numberOrInfinity(n, key) : r.number(n, key);
    value =
        static_cast<M>(r.checked(n, key, x, f.rule.range, [&f](double v) { return f.rule(v); }));
  } else if constexpr (std::is_same_v<M, bool>) {
    value = r.boolean(map, path, f.key, value);
  }
  // Any other field without a rule (a choice) is read by hand: its table marks it byHand().
}

/// Reads every field of `s`'s table but those read by hand from the mapping `map` (whose keys
/// the caller has checked, e.g. checkMap(map, path, fieldKeys<S>())).
template <class S>
void readFields(const YamlReader& r, const YAML::Node& map, const std::string& path, S& s) {
  visitFields(s, [&](const auto& f, auto& value) {
    if (!f.by_hand) readField(r, map, path, f, value);
  });
}

/// Reads the one field `key` of `s`'s table (a section whose keys depend on each other reads
/// them one at a time, in its own order).
template <class S> void readNamedField(const YamlReader& r, const YAML::Node& map,
                                       const std::string& path, S& s, const std::string& key) {
  visitFields(s, [&](const auto& f, auto& value) {
    if (key == f.key) readField(r, map, path, f, value);
  });
}

/// One value of a field as the echo writes it: a number in shortest round-trip form, an
/// integer in decimal, a flag as true or false, a 3-vector as [x, y, z]; "" for anything else
/// (a choice, a list or a struct: written by hand).
template <class M> std::string fieldText(const M& value) {
  if constexpr (std::is_same_v<M, bool>) {
    return value ? "true" : "false";
  } else if constexpr (IsFieldVector<M>::value) {
    return "[" + formatDouble(static_cast<double>(value[0])) + ", " +
           formatDouble(static_cast<double>(value[1])) + ", " +
           formatDouble(static_cast<double>(value[2])) + "]";
  } else if constexpr (std::is_integral_v<M>) {
    return std::to_string(value);
  } else if constexpr (!std::is_floating_point_v<M>) {
    return {};  // a choice, a list or a struct: written by hand (its field is byHand())
  } else {
    return formatDouble(static_cast<double>(value));
  }
}

/// What the echo writes for a field written by hand: nothing (the writers below without one).
struct NoHandText {
  std::string operator()(const std::string&) const { return {}; }
};

/// Calls `emit(key, text)` for each field of `s`'s table the echo writes, in the echo's order:
/// table order, an echoAfter(KEY) field right after KEY. The text is the field's (fieldText) or,
/// for one written by hand, `hand(key)`; a field whose text is "" is left out, and so is an
/// echoWhenSet() field whose value is the struct's default.
template <class S, class H, class E> void echoFieldTexts(const S& s, H& hand, E&& emit) {
  const S defaults{};
  const auto one = [&](const auto& f, const auto& value) {
    using M = std::decay_t<decltype(value)>;
    if constexpr (kComparableField<M>)
      if (f.echo_when_set && value == defaults.*f.member) return;
    const std::string text = f.by_hand ? std::string(hand(std::string(f.key))) : fieldText(value);
    if (!text.empty()) emit(f.key, text);
  };
  visitFields(s, [&](const auto& f, const auto& value) {
    if (f.echo_after) return;
    one(f, value);
    visitFields(s, [&](const auto& g, const auto& after) {
      if (g.echo_after && std::string(g.echo_after) == f.key) one(g, after);
    });
  });
}

/// The fields of `s`'s table as a flow mapping's entries (`lambda: 3, gamma: 2`, no braces), in
/// the echo's order (echoFieldTexts); a field written by hand as `hand(key)` gives it.
template <class S, class H = NoHandText> std::string flowFields(const S& s, H&& hand = {}) {
  std::string out;
  echoFieldTexts(s, hand, [&](const char* key, const std::string& text) {
    if (!out.empty()) out += ", ";
    out += key;
    out += ": ";
    out += text;
  });
  return out;
}

/// The same as block mapping lines, each `indent` then `key: value` and a newline. A text
/// written by hand that starts with a newline is a nested block (`key:` then the text: its
/// lines, each with its own indent, the last without a newline).
template <class S, class H = NoHandText>
std::string blockFields(const S& s, const std::string& indent, H&& hand = {}) {
  std::string out;
  echoFieldTexts(s, hand, [&](const char* key, const std::string& text) {
    out += indent;
    out += key;
    out += text[0] == '\n' ? ":" : ": ";
    out += text;
    out += "\n";
  });
  return out;
}

}  // namespace formation::sim
