// Batch files: strict loader, run construction, runs.csv rows, statistics and aggregate.csv.
// The runner, the progress display and sharding are in batch_run.cpp, merging in batch_merge.cpp.
#include "batch.hpp"
#include "budget.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "output.hpp"

namespace formation::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr long kMaxRuns = 100000000;  // 1e8: far beyond any real campaign; guards against typos
// Every grid point's scenario is built and validated when the batch is loaded (about 0.3 ms
// each): 10,000 points keep that within seconds and a few tens of MB.
constexpr long kMaxGridPoints = 10000;
// And each point (and each value, checked alone first) loads the whole base scenario: the grid
// points x the base's YAML nodes are at most 5e6 (a 1000-value grid over a 3.97 MB base of
// 600,000 nodes, 6e8 nodes, loads for about an hour), which keeps loading a batch within about
// half a minute.
constexpr long long kMaxGridNodes = 5000000;
// The budget's cost of a run beyond its steps, in position-loop steps (measured: see
// checkBatchBudget): setting it up, writing its record and reading it back.
constexpr long double kRunSetupSteps = 500;
// A run with key draws loads its scenario again from the base (once when the runs are checked
// before anything runs, once when it runs): per YAML node of the base, each time.
constexpr long double kRunStepsPerBaseNode = 60;
// And per row of its series files (the leader's, each wind component's), each time: 170 ns of
// CPU to parse a row against 0.32 us for a step (docs/cli.md "What the step budget counts").
constexpr long double kRunStepsPerSeriesRow = 0.5;

/// "3.5e+05": a figure of a message.
std::string shortNumber(long double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3Lg", x);
  return b;
}

/// The nodes of a YAML tree (aliases counted at each use, as the loader walks them).
long long countNodes(const YAML::Node& n, int depth = 0) {
  long long count = 1;
  if (depth > 70) return count;  // parseYamlDocument has refused deeper trees
  if (n.IsSequence())
    for (const auto& x : n) count += countNodes(x, depth + 1);
  else if (n.IsMap())
    for (auto it = n.begin(); it != n.end(); ++it)
      count += countNodes(it->first, depth + 1) + countNodes(it->second, depth + 1);
  return count;
}

Place placeOf(const YAML::Mark& m) {
  return {m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1};
}
Place placeOf(const YAML::Node& n) { return n.IsDefined() ? placeOf(n.Mark()) : Place{}; }

/// Reads the batch file: the scenario loader's strict reader plus batch-only shapes.
class BatchReader : public YamlReader {
 public:
  explicit BatchReader(std::string file) : YamlReader(std::move(file), "the batch file") {}
  using YamlReader::fail;
  [[noreturn]] void fail(const Place& p, const std::string& what) const {
    throw InputError(file(), p.line, p.column, what);
  }

  /// A mapping whose keys are dotted scenario keys: returns (key node, value node) pairs in order.
  std::vector<std::pair<YAML::Node, YAML::Node>> dottedMap(const YAML::Node& node,
                                                           const std::string& path) const {
    if (!node.IsMap() || node.size() == 0)
      fail(node, path + ": expected a mapping of dotted scenario keys (e.g. gains.rbf.a) to " +
                     (path == "grid" ? "lists of values" : "distributions"));
    std::vector<std::pair<YAML::Node, YAML::Node>> out;
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) fail(it->first, path + ": keys must be dotted scenario keys");
      const std::string key = it->first.Scalar();
      if (!isDottedKey(key))
        fail(it->first,
             path + ": '" + shortText(key) +
                 "' is not a dotted scenario key (words joined by '.', e.g. gains.rbf.a)");
      if (!seen.insert(key).second) fail(it->first, "duplicate key '" + path + "." + key + "'");
      out.emplace_back(it->first, it->second);
    }
    return out;
  }

  /// An unsigned integer key through the one checked reader (YamlReader::checkedInteger64).
  std::uint64_t unsignedInteger(const YAML::Node& n, const std::string& key,
                                std::uint64_t min_value, std::uint64_t max_value) const {
    return checkedInteger<std::uint64_t>(n, key, static_cast<long long>(min_value), max_value);
  }
};

/// Numbers in shortest round-trip form, other scalars as written; sequences/maps in flow style.
std::string valueText(const YAML::Node& n) {
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    double v = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (!s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v)) {
      std::string out;
      appendNumber(out, v);
      return out;
    }
    return s;
  }
  if (n.IsSequence()) {
    std::string out = "[";
    for (std::size_t i = 0; i < n.size(); ++i) out += (i ? ", " : "") + valueText(n[i]);
    return out + "]";
  }
  if (n.IsMap()) {
    std::string out = "{";
    bool first = true;
    for (auto it = n.begin(); it != n.end(); ++it) {
      out += (first ? "" : ", ") + valueText(it->first) + ": " + valueText(it->second);
      first = false;
    }
    return out + "}";
  }
  return "";  // null
}

/// A CSV field: quoted (RFC 4180) when it holds a comma, a quote, a line break or edge spaces.
std::string csvField(const std::string& s) {
  const bool quote = s.find_first_of(",\"\r\n") != std::string::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' '));
  if (!quote) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

/// Keys the batch runner sets itself: varying them in the batch would be silently overridden.
std::string reservedKeyMessage(const std::string& key) {
  if (key == "seed")
    return "'seed' cannot be varied: each run's scenario seed is derived from the batch seed and "
           "the run id "
           "(set the batch's 'seed', or 'scenario_seed' for one fixed scenario seed)";
  if (key == "controllers")
    return "'controllers' cannot be varied: list them in the batch's 'controllers'";
  return "";
}

Distribution readDistribution(const BatchReader& r, const YAML::Node& n, const std::string& key) {
  static const std::vector<std::string> kinds = {"uniform", "normal"};
  if (!n.IsMap() || n.size() != 1)
    r.fail(n, key + ": expected one distribution, {uniform: [lo, hi]} or {normal: [mean, stddev]}");
  const auto it = n.begin();
  if (!it->first.IsScalar())
    r.fail(it->first, key + ": expected {uniform: [lo, hi]} or {normal: [mean, stddev]}");
  const std::string kind = it->first.Scalar();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    r.fail(it->first, key + ": unknown distribution '" + kind + "'" + didYouMean(kind, kinds) +
                          "; expected uniform: [lo, hi] or normal: [mean, stddev]");
  const YAML::Node v = it->second;
  const bool uniform = kind == "uniform";
  const std::string what = uniform ? "[lo, hi]" : "[mean, stddev]";
  if (!v.IsSequence() || v.size() != 2)
    r.fail(v, key + "." + kind + ": expected a list of 2 numbers " + what);
  Distribution d;
  d.kind = uniform ? Distribution::Kind::uniform : Distribution::Kind::normal;
  d.a = r.number(v[0], key + "." + kind + "[0]");
  d.b = r.number(v[1], key + "." + kind + "[1]");
  d.place = placeOf(n);
  if (uniform && !(d.a <= d.b))
    r.fail(v, key + ".uniform: expected lo <= hi, got [" + formatDouble(d.a) + ", " +
                  formatDouble(d.b) + "]");
  if (!uniform && !(d.b >= 0))
    r.fail(v[1], key + ".normal: expected a stddev >= 0, got " + v[1].Scalar());
  // Every draw must be a finite number: hi - lo (uniform) and |mean| + 9 stddev (normal: the
  // largest Box-Muller draw is 8.6 stddev) within the largest double.
  if (!std::isfinite(d.largestDraw()))
    r.fail(v, key + "." + kind + ": expected a range whose draws are finite numbers, got " + what +
                  " = [" + formatDouble(d.a) + ", " + formatDouble(d.b) + "] (" +
                  (uniform ? "hi - lo" : "|mean| + 9 stddev") + " overflows)");
  return d;
}

Jitter readJitter(const BatchReader& r, const YAML::Node& n, const std::string& key) {
  static const std::vector<std::string> kinds = {"normal", "uniform"};
  if (!n.IsMap() || n.size() != 1)
    r.fail(n,
           key + ": expected {normal: sigma} or {uniform: half_width} (metres, per UAV and axis)");
  const auto it = n.begin();
  if (!it->first.IsScalar())
    r.fail(it->first, key + ": expected {normal: sigma} or {uniform: half_width}");
  const std::string kind = it->first.Scalar();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    r.fail(it->first, key + ": unknown distribution '" + kind + "'" + didYouMean(kind, kinds) +
                          "; expected normal: sigma or uniform: half_width");
  Jitter j;
  j.kind = kind == "normal" ? Distribution::Kind::normal : Distribution::Kind::uniform;
  j.size = r.number(it->second, key + "." + kind);
  if (!(j.size >= 0))
    r.fail(it->second, key + "." + kind + ": expected a " +
                           (kind == "normal" ? "sigma" : "half width") + " >= 0 in metres, got " +
                           it->second.Scalar());
  if (!std::isfinite(9 * j.size))  // the largest normal draw is 8.6 sigma
    r.fail(it->second, key + "." + kind + ": expected a " +
                           (kind == "normal" ? "sigma" : "half width") +
                           " whose draws are finite (9 sigma within the largest double), got " +
                           it->second.Scalar());
  j.place = placeOf(n);
  return j;
}

std::string readFile(const std::string& path, const std::string& what,
                     const std::function<void(const std::string&)>& fail) {
  return readInputFile(path, what + " '" + path + "'", fail);
}

/// Applies a grid point's values (and nothing else) to a clone of `base`.
YAML::Node gridDocument(const YAML::Node& base, const std::vector<GridAxis>& grid,
                        const std::vector<std::vector<YAML::Node>>& values,
                        const std::vector<std::size_t>& index) {
  YAML::Node doc = YAML::Clone(base);
  for (std::size_t k = 0; k < grid.size(); ++k)
    setDotted(doc, grid[k].key, YAML::Clone(values[k][index[k]]));
  return doc;
}

}  // namespace

// ---- distributions and grid ---------------------------------------------------------------

double Distribution::draw(Random& rng) const {
  return kind == Kind::uniform ? rng.uniform(a, b) : rng.normal(a, b);
}

double Distribution::largestDraw() const {
  // Box-Muller's largest |z|: sqrt(-2 ln 2^-53) = 8.57 (Random::normal).
  if (kind == Kind::uniform)
    return std::isfinite(b - a) ? std::max(std::abs(a), std::abs(b)) : b - a;
  return std::abs(a) + 9 * b;
}

std::vector<std::size_t> BatchSpec::gridIndex(long g) const {
  std::vector<std::size_t> index(grid.size());
  auto rest = static_cast<std::size_t>(g);
  for (std::size_t k = grid.size(); k-- > 0;) {
    index[k] = rest % grid[k].values.size();
    rest /= grid[k].values.size();
  }
  return index;
}

// ---- the loader ---------------------------------------------------------------------------

BatchSpec loadBatch(const std::string& path, std::vector<Warning>& warnings) {
  BatchReader r(path);
  const std::string text =
      readFile(path, "batch file", [&](const std::string& m) { r.fail(Place{}, m); });
  return loadBatchFromText(text, path, warnings);
}

namespace {

/// What the steps of loadBatchFromText share: the reader, the spec they fill, the base
/// scenario (its tree, its loaded form, its warnings) and the keys varied so far.
struct BatchLoad {
  BatchReader& r;
  BatchSpec& spec;
  std::vector<Warning>& warnings;
  YAML::Node base;
  Scenario base_scenario;
  std::set<std::string> base_warnings;
  std::vector<std::string> varied;  ///< every dotted key varied anywhere, to catch overlaps
  std::vector<std::vector<YAML::Node>> grid_nodes;  ///< each axis's values, as nodes

  /// Validates `value` for `key` alone on the base scenario; errors go to the batch file.
  void check(const std::string& batch_key, const std::string& key, const YAML::Node& key_node,
             const YAML::Node& value, const Place& value_place, const std::string& what) const {
    YAML::Node doc = YAML::Clone(base);
    const std::string path_error = setDotted(doc, key, YAML::Clone(value));
    if (!path_error.empty())
      r.fail(key_node, batch_key + ": not a key of the scenario: " + path_error);
    std::vector<Warning> ignored;
    try {
      loadScenarioFromNode(doc, spec.scenario_path, ignored);
    } catch (const InputError& e) {
      const std::string m = e.what();
      if (isKeyError(m, key)) r.fail(key_node, batch_key + ": not a key of the scenario: " + m);
      r.fail(value_place, batch_key + ": " + what + ": " + m);
    }
  }
  /// Refuses a key the batch sets itself (the seed, the wind's scale...).
  void checkKey(const YAML::Node& key_node, const std::string& batch_key) const {
    const std::string reserved = reservedKeyMessage(key_node.Scalar());
    if (!reserved.empty()) r.fail(key_node, batch_key + ": " + reserved);
  }
  /// Refuses a key varied twice, or inside (or around) another varied key.
  void checkOverlap(const YAML::Node& key_node, const std::string& batch_key) {
    const std::string key = key_node.Scalar();
    for (const auto& other : varied) {
      if (other == key)
        r.fail(key_node,
               batch_key + ": '" + key + "' is varied twice (in grid and monte_carlo.draws)");
      if (startsWith(key, other + ".") || startsWith(other, key + "."))
        r.fail(key_node, batch_key + ": '" + key + "' overlaps '" + other + "', also varied");
    }
    varied.push_back(key);
  }
};

/// name, description, seeds.
void readBatchNames(const BatchReader& r, const YAML::Node& root, const std::string& path,
                    BatchSpec& spec) {
  namespace fs = std::filesystem;
  spec.name = fs::path(path).stem().string();
  if (const YAML::Node n = root["name"]) {
    spec.name = r.string(n, "name");
    if (!isPlainName(spec.name))
      r.fail(n, "name: expected letters, digits, '_' or '-' only, got '" +
                    YamlReader::shortText(spec.name) + "'");
    r.checkNameLength(n, "name", spec.name);
  } else if (!isPlainName(spec.name) || spec.name.size() > kMaxNameLength) {
    r.fail(Place{}, "the file name '" + YamlReader::shortText(spec.name) +
                        "' is not a valid batch name (letters, digits, '_', '-', at most " +
                        std::to_string(kMaxNameLength) + "); add a 'name:'");
  }
  if (const YAML::Node n = root["description"]) spec.description = r.string(n, "description");
  if (const YAML::Node n = root["seed"])
    spec.seed = r.unsignedInteger(n, "seed", 0, std::numeric_limits<std::uint64_t>::max());
  if (const YAML::Node n = root["scenario_seed"]) {
    if (!(n.IsScalar() && n.Scalar() == "derived"))
      spec.scenario_seed = r.unsignedInteger(
          n, "scenario_seed", 0, static_cast<std::uint64_t>(std::numeric_limits<long long>::max()));
  }
}

/// The base scenario: read (relative to the batch file), loaded with its warnings, hashed with
/// the batch file's `text`.
void readBaseScenario(BatchLoad& L, const YAML::Node& root, const std::string& text,
                      const std::string& path) {
  namespace fs = std::filesystem;
  BatchReader& r = L.r;
  BatchSpec& spec = L.spec;
  const YAML::Node sc = root["scenario"];
  if (!sc)
    r.fail(root,
           "missing required key 'scenario' (the base scenario file, relative to the batch file)");
  const std::string rel = r.string(sc, "scenario");
  if (rel.empty()) r.fail(sc, "scenario: expected the path of a scenario file");
  const fs::path rel_path(rel);
  spec.scenario_path = rel_path.is_absolute()
                           ? rel
                           : (fs::path(path).parent_path() / rel_path).lexically_normal().string();
  spec.base_text = readFile(spec.scenario_path, "base scenario",
                            [&](const std::string& m) { r.fail(sc, "scenario: " + m); });
  spec.hash = fnv1a64Hex(text + '\0' + spec.base_text);
  L.base_scenario = loadScenarioFromString(spec.base_text, spec.scenario_path, L.warnings);
  for (const auto& w : L.warnings) L.base_warnings.insert(w.message);
  L.base = YAML::Load(spec.base_text);
  spec.base_nodes = countNodes(L.base);
}

/// controllers: the batch's list, or the base scenario's.
void readBatchControllers(const BatchReader& r, const YAML::Node& root, const Scenario& base,
                          BatchSpec& spec) {
  spec.controllers = base.controllers;
  const YAML::Node c = root["controllers"];
  if (!c) return;
  if (!c.IsSequence() || c.size() == 0)
    r.fail(c, "controllers: expected a non-empty list of controller names");
  spec.controllers.clear();
  const auto& known = allControllers();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::string key = "controllers[" + std::to_string(i) + "]";
    const std::string name = r.string(c[i], key);
    if (std::find(known.begin(), known.end(), name) == known.end())
      r.fail(c[i], key + ": unknown controller '" + name + "'" + didYouMean(name, known) +
                       "; expected one of: " + join(known));
    if (std::find(spec.controllers.begin(), spec.controllers.end(), name) != spec.controllers.end())
      r.fail(c[i], key + ": '" + name + "' is listed twice");
    spec.controllers.push_back(name);
  }
}

/// grid's size, checked before any value is (each check loads a scenario).
void checkGridSize(const BatchLoad& L, const YAML::Node& g) {
  const BatchReader& r = L.r;
  long grid_points = 1;
  for (const auto& [key_node, list] : r.dottedMap(g, "grid")) {
    if (!list.IsSequence() || list.size() == 0) continue;  // reported by readGrid
    grid_points *= static_cast<long>(std::min<std::size_t>(list.size(), kMaxGridPoints + 1));
    if (grid_points > kMaxGridPoints)
      r.fail(key_node, "grid: more than " + std::to_string(kMaxGridPoints) +
                           " grid points (at 'grid." + YamlReader::shortText(key_node.Scalar()) +
                           "'), above the limit of " + std::to_string(kMaxGridPoints) +
                           "; split the batch or use monte_carlo");
    grid_points = std::max(1L, grid_points);
  }
  if (static_cast<long long>(grid_points) * L.spec.base_nodes > kMaxGridNodes)
    r.fail(g, "grid: " + std::to_string(grid_points) + " grid points over a base scenario of " +
                  std::to_string(L.spec.base_nodes) + " YAML nodes: loading them reads " +
                  std::to_string(static_cast<long long>(grid_points) * L.spec.base_nodes) +
                  " nodes, above the limit of " + std::to_string(kMaxGridNodes) +
                  "; split the batch, use fewer values, or a smaller base scenario");
}

/// grid: each axis's key and values, every value checked on the base scenario.
void readGrid(BatchLoad& L, const YAML::Node& g) {
  const BatchReader& r = L.r;
  checkGridSize(L, g);
  for (const auto& [key_node, list] : r.dottedMap(g, "grid")) {
    const std::string key = key_node.Scalar(), batch_key = "grid." + key;
    L.checkKey(key_node, batch_key);
    L.checkOverlap(key_node, batch_key);
    if (!list.IsSequence())
      r.fail(list, batch_key + ": expected a list of values, e.g. [0.05, 0.1]");
    if (list.size() == 0) r.fail(list, batch_key + ": expected a non-empty list of values");
    GridAxis axis;
    axis.key = key;
    axis.place = placeOf(key_node);
    std::vector<YAML::Node> nodes;
    std::set<std::string> seen;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node v = list[i];
      GridValue gv;
      gv.place = placeOf(v);
      gv.text = valueText(v);
      // The value is a field of runs.csv and aggregate.csv, one line per row: no line breaks.
      for (char ch : gv.text)
        if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
          r.fail(v, batch_key + ": value " + std::to_string(i + 1) +
                        " holds a line break or another control character; a grid value is a field "
                        "of runs.csv "
                        "and aggregate.csv (one line per row)");
      YAML::Emitter e;
      e << v;
      gv.yaml = e.c_str();
      L.check(batch_key, key, key_node, v, gv.place,
              "value " + std::to_string(i + 1) + " (" + gv.text + ")");
      if (!seen.insert(gv.text).second)
        r.fail(v, batch_key + ": the value " + gv.text + " is listed twice");
      axis.values.push_back(gv);
      nodes.push_back(v);
    }
    L.spec.grid.push_back(axis);
    L.grid_nodes.push_back(nodes);
  }
}

/// monte_carlo.draws: each key's distribution, checked on the base scenario at its ends (a
/// uniform range) or its mean (a normal one); every run's own draw is checked again before
/// anything runs.
void readDraws(BatchLoad& L, const YAML::Node& d) {
  for (const auto& [key_node, dist] : L.r.dottedMap(d, "monte_carlo.draws")) {
    const std::string key = key_node.Scalar(), batch_key = "monte_carlo.draws." + key;
    L.checkKey(key_node, batch_key);
    L.checkOverlap(key_node, batch_key);
    KeyDraw kd;
    kd.key = key;
    kd.place = placeOf(key_node);
    kd.distribution = readDistribution(L.r, dist, batch_key);
    const Distribution& dd = kd.distribution;
    std::vector<double> probes = {dd.a};
    if (dd.kind == Distribution::Kind::uniform) probes.push_back(dd.b);
    for (double x : probes)
      L.check(batch_key, key, key_node, YAML::Node(formatDouble(x)), dd.place,
              "the draws are real numbers, e.g. " + formatDouble(x));
    L.spec.draws.push_back(kd);
  }
}

/// monte_carlo: the runs per grid point, the draws, the wind scale and the start's jitter.
void readMonteCarlo(BatchLoad& L, const YAML::Node& mc) {
  BatchReader& r = L.r;
  BatchSpec& spec = L.spec;
  r.checkMap(mc, "monte_carlo", {"runs", "draws", "wind_scale", "initial_position_jitter"});
  spec.monte_carlo = true;
  const YAML::Node runs = mc["runs"];
  if (!runs) r.fail(mc, "missing required key 'monte_carlo.runs' (runs per grid point)");
  spec.runs_per_point = static_cast<long>(r.unsignedInteger(runs, "monte_carlo.runs", 1, kMaxRuns));
  spec.runs_place = placeOf(runs);
  if (const YAML::Node d = mc["draws"]) readDraws(L, d);
  if (const YAML::Node w = mc["wind_scale"]) {
    spec.wind_scale = readDistribution(r, w, "monte_carlo.wind_scale");
    // A scale multiplies the wind's amplitudes: >= 0 (a normal draw below 0 is refused per run).
    if (spec.wind_scale->kind == Distribution::Kind::uniform && !(spec.wind_scale->a >= 0))
      r.fail(w,
             "monte_carlo.wind_scale.uniform: expected scales >= 0 (the wind's amplitudes are "
             "multiplied by "
             "them), got [" +
                 formatDouble(spec.wind_scale->a) + ", " + formatDouble(spec.wind_scale->b) + "]");
    if (spec.wind_scale->kind == Distribution::Kind::normal && !(spec.wind_scale->a >= 0))
      r.fail(w, "monte_carlo.wind_scale.normal: expected a mean scale >= 0, got " +
                    formatDouble(spec.wind_scale->a));
  }
  if (const YAML::Node j = mc["initial_position_jitter"]) {
    spec.jitter = readJitter(r, j, "monte_carlo.initial_position_jitter");
    if (L.base_scenario.ground.enabled && spec.jitter->size > 0)
      r.warn(j,
             "monte_carlo.initial_position_jitter: the base scenario has plant.ground: true; a "
             "jittered start "
             "below the ground is put on it (z = 0)",
             L.warnings);
  }
}

/// Every grid point's scenario, loaded and checked; the warnings a point adds to the base
/// scenario's are kept once, at the grid.
void loadGridPoints(BatchLoad& L, const YAML::Node& root, const std::string& path) {
  BatchSpec& spec = L.spec;
  long points = 1;
  for (const auto& axis : spec.grid)
    points *= static_cast<long>(axis.values.size());  // <= kMaxGridPoints
  if (!spec.monte_carlo) spec.runs_place = placeOf(root["grid"]);
  if (points * spec.runs_per_point > kMaxRuns)
    L.r.fail(root["monte_carlo"]["runs"], "monte_carlo.runs: more than 1e8 runs in all (" +
                                              std::to_string(points) + " grid points x " +
                                              std::to_string(spec.runs_per_point) + ")");
  std::set<std::string> seen_warnings;
  for (long g = 0; g < points; ++g) {
    const std::vector<std::size_t> index = spec.gridIndex(g);
    std::string label;
    for (std::size_t k = 0; k < spec.grid.size(); ++k)
      label += (k ? ", " : "") + spec.grid[k].key + " = " + spec.grid[k].values[index[k]].text;
    std::vector<Warning> point_warnings;
    try {
      spec.grid_scenarios.push_back(
          loadScenarioFromNode(gridDocument(L.base, spec.grid, L.grid_nodes, index),
                               spec.scenario_path, point_warnings));
    } catch (const InputError& e) {
      L.r.fail(root["grid"], "grid point " + std::to_string(g) + " (" + label + "): " + e.what());
    }
    for (const auto& w : point_warnings)
      if (!L.base_warnings.count(w.message) && seen_warnings.insert(w.message).second) {
        const Place p = placeOf(root["grid"]);
        L.warnings.push_back(
            {path, p.line, p.column,
             "grid point " + std::to_string(g) + " (" + label + "): " + w.message});
      }
    spec.grid_scenarios.back().controllers = spec.controllers;
  }
}

/// The identity covers every file a scenario reads (series files), by the digest of its
/// bytes (not its path: shards may run from other folders): a file changed between shards,
/// or before a resume, is another batch. Each content once, in the order first read; a batch
/// that reads none keeps the hash of its two files.
void hashInputFiles(BatchSpec& spec, const std::string& text) {
  std::string inputs;
  std::set<std::string> hashed;
  for (const auto& point : spec.grid_scenarios)
    for (const auto& f : point.input_files)
      if (hashed.insert(f.digest).second) inputs += '\0' + f.digest;
  if (!inputs.empty()) spec.hash = fnv1a64Hex(text + '\0' + spec.base_text + inputs);
}

}  // namespace

BatchSpec loadBatchFromText(const std::string& text, const std::string& path,
                            std::vector<Warning>& warnings) {
  BatchReader r(path);
  BatchSpec spec;
  spec.file = path;
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    r.fail(Place{}, "the file is empty; expected a batch mapping");
  const YAML::Node loaded =
      parseYamlDocument(text, path, "a batch file");  // so that nothing after '---' goes unread
  const YAML::Node& root = loaded;                    // const: look-ups must not insert keys
  try {
    if (!root || root.IsNull()) r.fail(Place{}, "the file is empty; expected a batch mapping");
    r.indexEmptyValues(root);
    r.checkMap(root, "",
               {"name", "description", "scenario", "seed", "scenario_seed", "controllers", "grid",
                "monte_carlo"});
    readBatchNames(r, root, path, spec);
    BatchLoad L{r, spec, warnings, YAML::Node(), Scenario(), {}, {}, {}};
    readBaseScenario(L, root, text, path);
    readBatchControllers(r, root, L.base_scenario, spec);
    if (const YAML::Node g = root["grid"]) readGrid(L, g);
    if (const YAML::Node mc = root["monte_carlo"]) readMonteCarlo(L, mc);
    if (!root["grid"] && !root["monte_carlo"])
      r.fail(root, "the batch varies nothing: expected 'grid:' and/or 'monte_carlo:'");
    loadGridPoints(L, root, path);
    hashInputFiles(spec, text);
  } catch (const YAML::Exception& e) {  // anything the schema did not foresee
    r.fail(placeOf(e.mark), e.msg);
  }
  return spec;
}

void checkBatchBudget(const BatchSpec& spec, long long max_steps) {
  // In long double: 1e4 grid points x 1e8 runs x 1e8 steps x 4000 runs overflows 64 bits.
  long double steps = 0, work = 0;
  for (const auto& sc : spec.grid_scenarios) {
    steps += static_cast<long double>(sc.steps()) *
             static_cast<long double>(spec.controllers.size() * sc.uavCount());
    work += scenarioWork(sc);  // the mpc's steps at their worst-case cost
  }
  steps *= static_cast<long double>(spec.runs_per_point);
  work *= static_cast<long double>(spec.runs_per_point);
  const char* where = spec.monte_carlo ? "monte_carlo.runs" : "grid";
  char what[1000];
  if (steps > static_cast<long double>(max_steps)) {
    std::snprintf(what, sizeof what,
                  "%s: the batch takes %.3Lg steps (%ld runs of %zu controller(s) x %zu UAV(s)), "
                  "above the budget of "
                  "%lld steps (--max-steps); raise it with --max-steps N",
                  where, steps, spec.totalRuns(), spec.controllers.size(), spec.uavCount(),
                  max_steps);
    throw InputError(spec.file, spec.runs_place.line, spec.runs_place.column, what);
  }
  // Each run's own cost beyond its steps (measured on tests' one-step scenario, 30 YAML nodes:
  // 0.2 ms per run to set up and record, 2 ms with a key draw; a position-loop step 0.4 us).
  // A key draw loads the run's scenario twice, its series files' rows included.
  long double series_rows = 0;  // over the runs
  for (const auto& sc : spec.grid_scenarios)
    series_rows += static_cast<long double>(seriesRows(sc));
  series_rows *= static_cast<long double>(spec.runs_per_point);
  const long double per_run =
      kRunSetupSteps + (spec.draws.empty()
                            ? 0
                            : 2 * kRunStepsPerBaseNode * static_cast<long double>(spec.base_nodes));
  const long double series_load = spec.draws.empty() ? 0 : 2 * kRunStepsPerSeriesRow * series_rows;
  const long double total =
      work + per_run * static_cast<long double>(spec.totalRuns()) + series_load;
  if (total <= static_cast<long double>(max_steps)) return;
  std::snprintf(
      what, sizeof what,
      "%s: the batch takes %.3Lg steps and %ld runs, each costing about %.3Lg steps more to set up "
      "and "
      "record%s%s (%.3Lg in all%s), above the budget of %lld steps (--max-steps); use fewer runs, "
      "or raise it "
      "with --max-steps N",
      where, steps, spec.totalRuns(), per_run,
      spec.draws.empty() || series_load > 0 ? "" : " (its key draws reload the base scenario)",
      series_load > 0
          ? (", and " + shortNumber(series_load / static_cast<long double>(spec.totalRuns())) +
             " to parse its series' " +
             shortNumber(series_rows / static_cast<long double>(spec.totalRuns())) + " rows twice")
                .c_str()
          : "",
      total,
      work > steps ? ", the weighted steps: the mpc's at their worst-case cost, the scene's boxes, "
                     "the downwash's pairs"
                   : "",
      max_steps);
  throw InputError(spec.file, spec.runs_place.line, spec.runs_place.column, what);
}

// ---- runs ---------------------------------------------------------------------------------

struct RunBuilder::Impl {
  YAML::Node base;
  std::vector<std::vector<YAML::Node>> values;  // per axis, per value
};

RunBuilder::RunBuilder(const BatchSpec& spec) : spec_(spec), impl_(nullptr) {
  if (spec.draws.empty()) return;  // runs start from the validated grid scenarios: no YAML needed
  impl_ = new Impl;
  impl_->base = YAML::Load(spec.base_text);
  for (const auto& axis : spec.grid) {
    impl_->values.emplace_back();
    for (const auto& v : axis.values) impl_->values.back().push_back(YAML::Load(v.yaml));
  }
}

RunBuilder::~RunBuilder() { delete impl_; }

void checkDrawnRuns(const BatchSpec& spec, long first, long step,
                    const std::function<void(std::size_t)>& checked) {
  if (!spec.drawsEachRun()) return;
  const RunBuilder builder(spec);
  std::size_t k = 0;
  for (long id = first; id < spec.totalRuns(); id += step) {
    builder.build(id);
    if (checked) checked(++k);
  }
}

RunInstance RunBuilder::build(long run_id) const {
  const BatchSpec& s = spec_;
  RunInstance run;
  run.run_id = run_id;
  const long g = run_id / s.runs_per_point;
  const std::uint64_t run_seed = deriveSeed(s.seed, static_cast<std::uint64_t>(run_id));
  Random rng(run_seed);
  for (const auto& d : s.draws) run.drawn.push_back(d.distribution.draw(rng));
  if (s.draws.empty()) {
    run.scenario = s.grid_scenarios[static_cast<std::size_t>(g)];
  } else {
    YAML::Node doc = gridDocument(impl_->base, s.grid, impl_->values, s.gridIndex(g));
    for (std::size_t k = 0; k < s.draws.size(); ++k)
      setDotted(doc, s.draws[k].key, YAML::Node(formatDouble(run.drawn[k])));
    std::vector<Warning> ignored;
    try {
      run.scenario = loadScenarioFromNode(doc, s.scenario_path, ignored);
    } catch (const InputError& e) {
      const std::string m = e.what();
      std::size_t culprit = 0;
      for (std::size_t k = 0; k < s.draws.size(); ++k)
        if (startsWith(m, s.draws[k].key + ":") ||
            m.find("'" + s.draws[k].key + "'") != std::string::npos)
          culprit = k;
      const KeyDraw& d = s.draws[culprit];
      throw InputError(s.file, d.distribution.place.line, d.distribution.place.column,
                       "monte_carlo.draws." + d.key + ": run " + std::to_string(run_id) +
                           " draws " + formatDouble(run.drawn[culprit]) +
                           ", which the scenario rejects: " + m + " (narrow the distribution)");
    }
    run.scenario.controllers = s.controllers;
  }
  Scenario& sc = run.scenario;
  if (s.wind_scale) {
    run.wind_scale = s.wind_scale->draw(rng);
    const Place& p = s.wind_scale->place;
    if (!(run.wind_scale >= 0))
      throw InputError(
          s.file, p.line, p.column,
          "monte_carlo.wind_scale: run " + std::to_string(run_id) + " draws " +
              formatDouble(run.wind_scale) +
              ", below 0 (a scale multiplies the wind's amplitudes; narrow the distribution)");
    for (auto& w : sc.wind) {
      w.amplitude *= run.wind_scale;
      w.scale *= run.wind_scale;  // a series component's samples
    }
    // The scaled wind is checked as the loader checks a scenario: every library check of it
    // (validateScenarioParams: finite amplitudes, scaled series samples, their drag force, ...).
    const ParamError e = validateScenarioParams(sc);
    if (!e.ok())
      throw InputError(s.file, p.line, p.column,
                       "monte_carlo.wind_scale: run " + std::to_string(run_id) + " draws " +
                           formatDouble(run.wind_scale) + ", which gives " + paramErrorMessage(e) +
                           " (narrow the distribution)");
  }
  if (s.jitter) {
    for (auto& p : sc.initial_positions) {
      for (int k = 0; k < 3; ++k)
        p[k] += s.jitter->kind == Distribution::Kind::normal
                    ? rng.normal(0.0, s.jitter->size)
                    : rng.uniform(-s.jitter->size, s.jitter->size);
      // With plant.ground a start below the ground is put on it (the loader refuses z < 0 there).
      if (sc.ground.enabled && p.z() < 0) p.z() = 0;
      if (!p.allFinite())
        throw InputError(s.file, s.jitter->place.line, s.jitter->place.column,
                         "monte_carlo.initial_position_jitter: run " + std::to_string(run_id) +
                             " gives a start that is not finite (narrow the distribution)");
    }
    // With scene.solid a start touching a box is refused, as the loader refuses it (the run
    // would crash at t = 0 and count as a divergence): the same check, startTouchingBox.
    if (const auto c = startTouchingBox(sc))
      throw InputError(s.file, s.jitter->place.line, s.jitter->place.column,
                       "monte_carlo.initial_position_jitter: run " + std::to_string(run_id) +
                           " gives a start where " + startContactMessage(sc, *c) +
                           " (narrow the distribution, or move the formation clear of it)");
  }
  // 63 bits, so that the run's scenario.yaml (with --traces) loads again as a scenario file.
  sc.seed = s.scenario_seed ? *s.scenario_seed : (run_seed >> 1);
  return run;
}

std::string runsHeader(const BatchSpec& spec) {
  std::string h = "run_id";
  for (const auto& a : spec.grid) h += "," + a.key;
  for (const auto& d : spec.draws) h += "," + d.key;
  if (spec.wind_scale) h += ",wind_scale";
  h += ",controller,uav,rmse,rmse_settled,max_settled,dhat_rmse_settled,diverged_at,min_"
       "separation\n";
  return h;
}

std::string runRows(const BatchSpec& spec, const RunInstance& run,
                    const std::vector<UavRun>& results) {
  std::string prefix = std::to_string(run.run_id);
  const std::vector<std::size_t> index = spec.gridIndex(run.run_id / spec.runs_per_point);
  for (std::size_t k = 0; k < spec.grid.size(); ++k)
    prefix += "," + csvField(spec.grid[k].values[index[k]].text);
  for (double x : run.drawn) {
    prefix += ',';
    appendNumber(prefix, x);
  }
  if (spec.wind_scale) {
    prefix += ',';
    appendNumber(prefix, run.wind_scale);
  }
  prefix += ',';
  // summary.csv's rows (controller,uav,rmse,...), each prefixed: one formatting for both files.
  const std::string summary = summaryCsv(results);
  std::string out;
  std::size_t pos = summary.find('\n') + 1;
  while (pos < summary.size()) {
    const std::size_t end = summary.find('\n', pos);
    out += prefix;
    out.append(summary, pos, end - pos + 1);
    pos = end + 1;
  }
  return out;
}

// ---- CSV rows, statistics, aggregate.csv ---------------------------------------------------

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;  // "" inside quotes toggles twice: stays quoted, keeps both
    if (c == ',' && !quoted) {
      fields.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  fields.push_back(cur);
  return fields;
}

std::vector<RunRow> parseRunRows(const std::string& text, std::size_t columns,
                                 const std::string& origin) {
  std::vector<RunRow> rows;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos)
      throw std::runtime_error(origin + ": the last line is incomplete (no newline)");
    ++line_no;
    RunRow row;
    row.line = text.substr(pos, end - pos);
    pos = end + 1;
    row.fields = splitCsvLine(row.line);
    if (row.fields.size() != columns)
      throw std::runtime_error(origin + ": row " + std::to_string(line_no) + " has " +
                               std::to_string(row.fields.size()) + " fields, expected " +
                               std::to_string(columns));
    const std::string& id = row.fields[0];
    auto r = std::from_chars(id.data(), id.data() + id.size(), row.run_id);
    if (r.ec != std::errc() || r.ptr != id.data() + id.size() || row.run_id < 0)
      throw std::runtime_error(origin + ": row " + std::to_string(line_no) + ": bad run_id '" + id +
                               "'");
    rows.push_back(std::move(row));
  }
  return rows;
}

double quantileType7(const std::vector<double>& sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

SummaryStats summarize(const std::vector<double>& values) {
  SummaryStats st{static_cast<long>(values.size()), kNaN, kNaN, kNaN, kNaN, kNaN};
  if (values.empty()) return st;
  double sum = 0;
  for (double x : values) sum += x;
  st.mean = sum / static_cast<double>(values.size());
  if (values.size() >= 2) {
    double ss = 0;
    for (double x : values) ss += (x - st.mean) * (x - st.mean);
    st.std = std::sqrt(ss / static_cast<double>(values.size() - 1));
  }
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  st.median = quantileType7(sorted, 0.5);
  st.p95 = quantileType7(sorted, 0.95);
  st.max = sorted.back();
  return st;
}

std::string aggregateCsv(const std::string& header, const std::vector<RunRow>& rows,
                         const BatchLayout& layout) {
  const std::vector<std::string> names = splitCsvLine(header.substr(0, header.find('\n')));
  auto column = [&](const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end()) throw std::runtime_error("runs.csv has no column '" + n + "'");
    return static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t c_controller = column("controller"), c_rmse = column("rmse_settled"),
                    c_div = column("diverged_at");
  std::string o;
  for (std::size_t k = 1; k <= layout.grid_columns; ++k) o += names[k] + ",";
  o += "controller,runs,pairs,diverged,rmse_settled_mean,rmse_settled_std,rmse_settled_median,rmse_"
       "settled_p95,"
       "rmse_settled_max,divergence_rate\n";
  std::size_t i = 0;
  while (i < rows.size()) {
    const long g = rows[i].run_id / layout.runs_per_point;
    std::size_t end = i;
    std::set<long> run_ids;
    while (end < rows.size() && rows[end].run_id / layout.runs_per_point == g)
      run_ids.insert(rows[end++].run_id);
    for (const auto& c : layout.controllers) {
      std::vector<double> values;
      long pairs = 0, diverged = 0;
      for (std::size_t j = i; j < end; ++j) {
        const RunRow& row = rows[j];
        if (row.fields[c_controller] != c) continue;
        ++pairs;
        if (!row.fields[c_div].empty()) {
          ++diverged;
          continue;
        }
        const std::string& f = row.fields[c_rmse];
        double v = kNaN;
        std::from_chars(f.data(), f.data() + f.size(), v);
        if (std::isfinite(v)) values.push_back(v);
      }
      const SummaryStats st = summarize(values);
      for (std::size_t k = 1; k <= layout.grid_columns; ++k) o += rows[i].fields[k] + ",";
      o += c + "," + std::to_string(run_ids.size()) + "," + std::to_string(pairs) + "," +
           std::to_string(diverged);
      for (double x : {st.mean, st.std, st.median, st.p95, st.max}) {
        o += ',';
        appendNumber(o, x, true);
      }
      o += ',';
      appendNumber(o, pairs ? static_cast<double>(diverged) / static_cast<double>(pairs) : kNaN,
                   true);
      o += '\n';
    }
    i = end;
  }
  return o;
}

}  // namespace formation::sim
