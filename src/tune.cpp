// `formation_sim tune` and formation.tune: the tune file's loader, the evaluations (a Monte
// Carlo of the batch engine each), the NLopt search with its journal, and the outputs.
//
// Output folder of a tune:
//   tuned.yaml, evaluations.csv, validation.csv, convergence.png   the set (output.hpp's OutputSet)
//   .partial/tune.hash          the tune's hash (tune file, scenario, series files)
//   .partial/evaluations.csv    the journal: evaluations.csv's rows, one appended as each
//                               evaluation ends. A tune run again into the folder replays them to
//                               NLopt in order (the same point asked: the recorded outcome, no
//                               flight), so a killed tune resumes where it stopped, with the same
//                               result.
#include "tune.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <type_traits>

#ifdef FORMATION_HAVE_NLOPT
#include <nlopt.hpp>
#endif

#include "budget.hpp"
#include "options.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

extern char** environ;

namespace formation::sim {

namespace fs = std::filesystem;

bool tuneAvailable() {
#ifdef FORMATION_HAVE_NLOPT
  return true;
#else
  return false;
#endif
}

namespace {

constexpr long kMaxEvaluations = 1000000;
constexpr long kMaxRuns = 100000000;

// ---- the numeric keys of each controller --------------------------------------------------

/// A key a tune may search, from the field tables (include/formation/fields.hpp): a number of
/// one of the controller's parameter structs, and how to read the scenario's value of it.
struct NumericKey {
  std::string key;
  std::function<double(const Scenario&)> get;
};

/// The number fields (a double member with a NumberRule; not an integer, a flag, a choice or a
/// 3-vector) of the struct `S` that `section(scenario)` holds, as `prefix.key`. A number read by
/// hand that is not > 0 holds "auto" (derived): its start is NaN.
template <class S, class Section>
void addNumberFields(std::vector<NumericKey>& out, const std::string& prefix, Section section) {
  forEachField(Tag<S>{}, [&](const auto& f) {
    using F = std::decay_t<decltype(f)>;
    if constexpr (std::is_same_v<typename F::Member, double> &&
                  std::is_same_v<typename F::RuleType, NumberRule>) {
      const auto member = f.member;
      const bool derived_when_not_positive = f.by_hand;
      out.push_back(
          {prefix + "." + f.key, [section, member, derived_when_not_positive](const Scenario& s) {
             const double v = section(s).*member;
             return derived_when_not_positive && !(v > 0) ? std::nan("") : v;
           }});
    }
  });
}

std::vector<NumericKey> controllerKeys(const std::string& controller) {
  std::vector<NumericKey> keys;
  const bool bsmc_family = controller == "bsmc" || controller == "rbf_bsmc" ||
                           controller == "rbf_bsmc_robust" || controller == "bsmc_dob";
  if (bsmc_family)
    addNumberFields<BsmcPositionGains<double>>(
        keys, "gains.position",
        [](const Scenario& s) -> const BsmcPositionGains<double>& { return s.position_gains; });
  if (controller == "rbf_bsmc")
    addNumberFields<RbfParams<double>>(
        keys, "gains.rbf", [](const Scenario& s) -> const RbfParams<double>& { return s.rbf; });
  if (controller == "rbf_bsmc_robust")
    addNumberFields<RobustRbfParams<double>>(
        keys, "gains.rbf_robust",
        [](const Scenario& s) -> const RobustRbfParams<double>& { return s.rbf_robust; });
  if (controller == "bsmc_dob")
    addNumberFields<ObserverParams<double>>(
        keys, "gains.dob",
        [](const Scenario& s) -> const ObserverParams<double>& { return s.dob; });
  if (controller == "smc")
    addNumberFields<SmcPositionController<double>::Params>(
        keys, "gains.smc",
        [](const Scenario& s) -> const SmcPositionController<double>::Params& { return s.smc; });
  if (controller == "mpc")
    addNumberFields<MpcPositionController<double>::Params>(
        keys, "gains.mpc",
        [](const Scenario& s) -> const MpcPositionController<double>::Params& { return s.mpc; });
  // The attitude loop every controller flies with.
  addNumberFields<AttitudeGains<double>>(
      keys, "gains.attitude",
      [](const Scenario& s) -> const AttitudeGains<double>& { return s.attitude_gains; });
  return keys;
}

Place placeOf(const YAML::Mark& m) {
  return {m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1};
}
Place placeOf(const YAML::Node& n) { return n.IsDefined() ? placeOf(n.Mark()) : Place{}; }

std::string number(double x) {
  std::string s;
  appendNumber(s, x);
  return s;
}

/// The places of a synthetic batch file's monte_carlo block and of the tune file's nodes it was
/// written from: an error the batch loader reports there is reported at the tune file's node.
struct PlaceMap {
  std::vector<std::pair<Place, Place>> pairs;  // synthetic -> tune file
  Place fallback;
  void add(const YAML::Node& synthetic, const YAML::Node& original, int depth = 0) {
    if (!synthetic.IsDefined() || !original.IsDefined() || depth > 70) return;
    pairs.emplace_back(placeOf(synthetic), placeOf(original));
    if (synthetic.IsMap() && original.IsMap()) {
      auto a = synthetic.begin();
      auto b = original.begin();
      for (; a != synthetic.end() && b != original.end(); ++a, ++b) {
        pairs.emplace_back(placeOf(a->first), placeOf(b->first));
        add(a->second, b->second, depth + 1);
      }
    } else if (synthetic.IsSequence() && original.IsSequence()) {
      for (std::size_t i = 0; i < synthetic.size() && i < original.size(); ++i)
        add(synthetic[i], original[i], depth + 1);
    }
  }
  Place find(int line, int column) const {
    for (const auto& [s, o] : pairs)
      if (s.line == line && s.column == column) return o;
    return fallback;
  }
};

/// The batch file of one Monte Carlo of the tune: its scenario, seed, controller, the
/// parameters' values as a grid of one point (none: the scenario's own values) and the tune
/// file's monte_carlo block with `runs`.
std::string batchText(const TuneSpec& spec, const std::vector<double>* values, std::uint64_t seed,
                      long runs, const YAML::Node* monte_carlo = nullptr) {
  YAML::Node mc = monte_carlo ? YAML::Clone(*monte_carlo) : YAML::Load(spec.monte_carlo_yaml);
  mc["runs"] = runs;
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << spec.name;
  e << YAML::Key << "scenario" << YAML::Value << YAML::DoubleQuoted
    << fs::absolute(spec.scenario_path).lexically_normal().string();
  e << YAML::Key << "seed" << YAML::Value << seed;
  e << YAML::Key << "controllers" << YAML::Value << YAML::Flow << YAML::BeginSeq << spec.controller
    << YAML::EndSeq;
  if (values) {
    e << YAML::Key << "grid" << YAML::Value << YAML::BeginMap;
    for (std::size_t k = 0; k < spec.parameters.size(); ++k)
      e << YAML::Key << spec.parameters[k].key << YAML::Value << YAML::Flow << YAML::BeginSeq
        << number((*values)[k]) << YAML::EndSeq;
    e << YAML::EndMap;
  }
  e << YAML::Key << "monte_carlo" << YAML::Value << mc;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

BatchSpec batchAt(const TuneSpec& spec, const std::vector<double>* values, std::uint64_t seed,
                  long runs) {
  std::vector<Warning> ignored;
  try {
    return loadBatchFromText(batchText(spec, values, seed, runs), spec.file, ignored);
  } catch (const InputError& e) {
    if (e.file != spec.file || !values) throw;
    // A value inside the range that the scenario refuses (both ends were accepted at load).
    std::string at;
    for (std::size_t k = 0; k < spec.parameters.size(); ++k)
      at += (k ? ", " : "") + spec.parameters[k].key + " = " + number((*values)[k]);
    const Place p = spec.parameters.front().place;
    throw InputError(spec.file, p.line, p.column,
                     "parameters: the search reached " + at +
                         ", which the scenario refuses: " + e.what() + " (narrow the range)");
  }
}

double statisticOf(const TuneOutcome& o, const std::string& statistic) {
  if (statistic == "mean") return o.mean;
  if (statistic == "median") return o.median;
  if (statistic == "max") return o.max;
  return o.p95;
}

/// Flies every run of `batch` (its one grid point) on `jobs` threads; the outcome from the
/// metrics in run-id order (the same bits at any thread count).
[[maybe_unused]] TuneOutcome fly(const TuneSpec& spec, const BatchSpec& batch, unsigned jobs,
                                 const std::atomic<bool>* stop) {
  const long runs = batch.totalRuns();
  std::vector<std::vector<Metrics>> metrics(static_cast<std::size_t>(runs));
  std::atomic<long> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto worker = [&] {
    try {
      RunBuilder builder(batch);
      for (;;) {
        if (error || (stop && *stop)) break;
        const long id = next.fetch_add(1);
        if (id >= runs) break;
        const RunInstance run = builder.build(id);
        RunOptions options;
        options.keep_traces = false;
        options.threads = 1;
        for (const UavRun& r : runScenario(run.scenario, options))
          metrics[static_cast<std::size_t>(id)].push_back(r.metrics);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
    }
  };
  const unsigned threads =
      static_cast<unsigned>(std::max<long>(1, std::min<long>(jobs ? jobs : availableCpus(), runs)));
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (stop && *stop) throw std::runtime_error("interrupted");

  TuneOutcome o;
  std::vector<double> values;
  long double limited = 0, steps = 0;
  const long run_steps = batch.grid_scenarios.front().steps();
  for (const auto& run : metrics)
    for (const Metrics& m : run) {
      ++o.pairs;
      const bool diverged = m.diverged_at == m.diverged_at;
      double v = spec.metric == "rmse"          ? m.rmse
                 : spec.metric == "max_settled" ? m.max_settled
                                                : m.rmse_settled;
      if (diverged) ++o.diverged;
      if (diverged || !std::isfinite(v)) v = spec.diverged;
      values.push_back(v);
      limited += static_cast<long double>(m.tilt_limited_steps + m.thrust_limited_steps);
      steps += static_cast<long double>(run_steps);
    }
  const SummaryStats st = summarize(values);
  o.mean = st.mean;
  o.median = st.median;
  o.p95 = st.p95;
  o.max = st.max;
  o.saturated_fraction =
      steps > 0 ? static_cast<double>(std::min<long double>(1, limited / steps)) : 0;
  o.objective = statisticOf(o, spec.statistic);
  if (spec.saturated_fraction && o.saturated_fraction > *spec.saturated_fraction) {
    // Infeasible: worse by at least `diverged` metres, more the further past the limit.
    o.feasible = false;
    o.objective += spec.diverged * (1 + (o.saturated_fraction - *spec.saturated_fraction));
  }
  return o;
}

std::vector<std::string> splitComma(const std::string& line) {
  std::vector<std::string> f;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t c = line.find(',', pos);
    f.push_back(line.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return f;
}

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

/// The journal's evaluations, up to the first line that is not a whole row of this tune.
[[maybe_unused]] std::vector<TuneEvaluation> readJournal(const TuneSpec& spec, const fs::path& path,
                                                         std::size_t& good_bytes) {
  std::vector<TuneEvaluation> out;
  good_bytes = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) return out;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::size_t n = spec.parameters.size(), columns = 2 + n + 10;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // a line cut short by a kill
    const std::vector<std::string> f = splitComma(text.substr(pos, nl - pos));
    if (f.size() != columns) break;
    TuneEvaluation e;
    double d = 0;
    if (!parseDouble(f[0], d) || d != static_cast<double>(out.size() + 1)) break;
    e.index = static_cast<long>(d);
    e.phase = f[1];
    bool ok = e.phase == "start" || e.phase == "global" || e.phase == "local";
    for (std::size_t k = 0; ok && k < n; ++k) ok = parseDouble(f[2 + k], d), e.values.push_back(d);
    TuneOutcome& o = e.outcome;
    double pairs = 0, diverged = 0, feasible = 0;
    double* fields[] = {&o.objective, &o.mean,     &o.median, &o.p95,
                        &o.max,       &pairs,      &diverged, &o.saturated_fraction,
                        &feasible,    &e.wall_time};
    for (std::size_t k = 0; ok && k < 10; ++k) ok = parseDouble(f[2 + n + k], *fields[k]);
    if (!ok) break;
    o.pairs = static_cast<long>(pairs);
    o.diverged = static_cast<long>(diverged);
    o.feasible = feasible != 0;
    e.replayed = true;
    out.push_back(e);
    pos = nl + 1;
    good_bytes = pos;
  }
  return out;
}

[[maybe_unused]] void appendLine(const fs::path& path, const std::string& line) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out << line;
  out.flush();
  if (!out) throw OutputError("cannot write the journal " + path.string(), errno);
}

[[maybe_unused]] std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* kPlotScript = R"PY(
import csv, sys
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(3)
with open(sys.argv[1], newline="") as f:
    rows = list(csv.DictReader(f))
x = [int(r["evaluation"]) for r in rows]
y = [float(r["objective"]) for r in rows]
best, b = [], float("inf")
for v in y:
    b = min(b, v)
    best.append(b)
colours = {"start": "tab:red", "global": "tab:blue", "local": "tab:green"}
fig, ax = plt.subplots(figsize=(7.5, 4.2))
for phase, colour in colours.items():
    px = [xi for xi, r in zip(x, rows) if r["phase"] == phase]
    py = [yi for yi, r in zip(y, rows) if r["phase"] == phase]
    if px:
        ax.scatter(px, py, s=10, color=colour, label=phase, zorder=2)
ax.step(x, best, where="post", color="k", lw=1.2, label="best so far", zorder=3)
if all(v > 0 for v in y):
    ax.set_yscale("log")
ax.set_xlabel("evaluation")
ax.set_ylabel("objective [m]")
ax.set_title(sys.argv[3])
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
)PY";

/// Runs the plot script under Debian's python3 (else the first python3 on PATH): 0 drawn,
/// 3 matplotlib missing, anything else a failure (-1: no interpreter).
int drawConvergence(const fs::path& csv, const fs::path& png, const std::string& title) {
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args = {python, "-c", kPlotScript, csv.string(), png.string(), title};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (!WIFEXITED(status)) return -2;
  return WEXITSTATUS(status) == 127 ? -1 : WEXITSTATUS(status);
}

#ifdef FORMATION_HAVE_NLOPT
nlopt::algorithm globalAlgorithm(const std::string& name) {
  if (name == "isres") return nlopt::GN_ISRES;
  if (name == "esch") return nlopt::GN_ESCH;
  if (name == "direct") return nlopt::GN_DIRECT_L;
  return nlopt::GN_CRS2_LM;
}
nlopt::algorithm localAlgorithm(const std::string& name) {
  if (name == "neldermead") return nlopt::LN_NELDERMEAD;
  if (name == "sbplx") return nlopt::LN_SBPLX;
  return nlopt::LN_BOBYQA;
}
#endif

}  // namespace

// ---- parameters ---------------------------------------------------------------------------

double TuneParameter::fromUnit(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  if (u == 0) return min;
  if (u == 1) return max;
  if (log) return std::exp(std::log(min) + u * (std::log(max) - std::log(min)));
  return min + u * (max - min);
}

double TuneParameter::toUnit(double v) const {
  if (!std::isfinite(v)) return 0.5;
  if (log)
    return v <= 0 ? 0.0
                  : std::clamp((std::log(v) - std::log(min)) / (std::log(max) - std::log(min)), 0.0,
                               1.0);
  return std::clamp((v - min) / (max - min), 0.0, 1.0);
}

std::vector<std::string> tunableKeys(const std::string& controller) {
  std::vector<std::string> out;
  for (const auto& k : controllerKeys(controller)) out.push_back(k.key);
  return out;
}

// ---- the tune file ------------------------------------------------------------------------

TuneSpec loadTune(const std::string& path, std::vector<Warning>& warnings) {
  const std::string text = readInputFile(
      path, "tune file", [&](const std::string& m) { throw InputError(path, 1, 1, m); });
  return loadTuneFromText(text, path, warnings);
}

namespace {

/// The required key `key` of `map` (at `at`): its node, or the error naming it and what it holds.
YAML::Node need(const YamlReader& r, const YAML::Node& map, const std::string& at, const char* key,
                const std::string& what) {
  const YAML::Node n = map[key];
  if (!n) r.fail(map, "missing required key '" + YamlReader::keyPath(at, key) + "'" + what);
  return n;
}

/// name (default: the file's stem, which must then be a valid name) and description.
void readName(const YamlReader& r, const YAML::Node& root, const std::string& path,
              TuneSpec& spec) {
  spec.name = fs::path(path).stem().string();
  if (const YAML::Node n = root["name"]) {
    spec.name = r.plainName(n, "name");
  } else if (!isPlainName(spec.name) || spec.name.size() > kMaxNameLength) {
    r.fail(root, "the file name '" + YamlReader::shortText(spec.name) +
                     "' is not a valid tune name (letters, digits, "
                     "'_', '-'); add a 'name:'");
  }
  if (const YAML::Node n = root["description"]) spec.description = r.string(n, "description");
}

/// scenario (relative to the tune file) and controller: the scenario loaded, flying the
/// controller alone. Returns the scenario file's text.
std::string readScenario(const YamlReader& r, const YAML::Node& root, const std::string& path,
                         TuneSpec& spec, std::vector<Warning>& warnings) {
  const YAML::Node sc =
      need(r, root, "", "scenario", " (the scenario file, relative to the tune file)");
  const std::string rel = r.string(sc, "scenario");
  if (rel.empty()) r.fail(sc, "scenario: expected the path of a scenario file");
  spec.scenario_path = fs::path(rel).is_absolute()
                           ? rel
                           : (fs::path(path).parent_path() / rel).lexically_normal().string();
  const std::string base_text =
      readInputFile(spec.scenario_path, "scenario file",
                    [&](const std::string& m) { r.fail(sc, "scenario: " + m); });
  spec.scenario = loadScenarioFromString(base_text, spec.scenario_path, warnings);
  const YAML::Node cn = need(r, root, "", "controller", " (the controller whose gains are tuned)");
  spec.controller = r.choice(cn, "controller", allControllers());
  spec.scenario.controllers = {spec.controller};
  return base_text;
}

/// One entry of parameters (`key_node: value`): a numeric key of the controller, its range and
/// scale, both ends values that the scenario `base` accepts (its rules are ranges: so is every
/// value between), its start the scenario's value.
TuneParameter readParameter(const YamlReader& r, const YAML::Node& key_node, const YAML::Node& v,
                            const YAML::Node& base, const TuneSpec& spec) {
  const std::vector<NumericKey> keys = controllerKeys(spec.controller);
  const std::vector<std::string> key_names = tunableKeys(spec.controller);
  if (!key_node.IsScalar()) r.fail(key_node, "parameters: keys must be dotted scenario keys");
  TuneParameter p;
  p.key = key_node.Scalar();
  p.place = placeOf(key_node);
  const std::string at = "parameters." + YamlReader::shortText(p.key);
  const auto k =
      std::find_if(keys.begin(), keys.end(), [&](const NumericKey& x) { return p.key == x.key; });
  if (k == keys.end())
    r.fail(key_node, at + ": not a numeric key of " + spec.controller +
                         didYouMean(p.key, key_names) + "; expected one of: " + join(key_names));
  for (const TuneParameter& q : spec.parameters)
    if (q.key == p.key) r.fail(key_node, "duplicate key '" + at + "'");
  r.checkMap(v, at, {"min", "max", "scale"});
  p.min = r.requiredNumber(v, at, "min");
  p.max = r.requiredNumber(v, at, "max");
  p.min_place = placeOf(v["min"]);
  p.max_place = placeOf(v["max"]);
  if (const YAML::Node s = v["scale"])
    p.log = r.choice(s, at + ".scale", {"linear", "log"}) == "log";
  if (!(p.min < p.max))
    r.fail(v["max"],
           at + ": expected min < max, got min " + number(p.min) + " and max " + number(p.max));
  if (p.log && !(p.min > 0))
    r.fail(v["min"], at + ": a log scale needs min > 0, got " + number(p.min));
  for (const auto& [end, node] :
       {std::pair<double, YAML::Node>{p.min, v["min"]}, {p.max, v["max"]}}) {
    YAML::Node doc = YAML::Clone(base);
    const std::string path_error = setDotted(doc, p.key, YAML::Node(formatDouble(end)));
    if (!path_error.empty()) r.fail(key_node, at + ": not a key of the scenario: " + path_error);
    std::vector<Warning> ignored;
    try {
      loadScenarioFromNode(doc, spec.scenario_path, ignored);
    } catch (const InputError& e) {
      r.fail(node, at + ": the scenario refuses " + number(end) + ": " + e.what());
    }
  }
  p.start = k->get(spec.scenario);
  return p;
}

/// parameters: dotted keys of the controller's gains, each {min, max, scale}.
void readParameters(const YamlReader& r, const YAML::Node& root, const YAML::Node& base,
                    TuneSpec& spec) {
  const YAML::Node ps =
      need(r, root, "", "parameters", " (dotted keys of the controller's gains, each {min, max})");
  if (!ps.IsMap() || ps.size() == 0)
    r.fail(ps,
           "parameters: expected a mapping of dotted keys (e.g. gains.position.c1) to {min: A, "
           "max: B, scale: linear|log}");
  for (auto it = ps.begin(); it != ps.end(); ++it)
    spec.parameters.push_back(readParameter(r, it->first, it->second, base, spec));
}

/// objective {metric, statistic, diverged} and constraints {saturated_fraction}.
void readObjective(const YamlReader& r, const YAML::Node& root, TuneSpec& spec) {
  if (const YAML::Node o = root["objective"]) {
    r.checkMap(o, "objective", {"metric", "statistic", "diverged"});
    if (o["metric"])
      spec.metric =
          r.choice(o["metric"], "objective.metric", {"rmse_settled", "rmse", "max_settled"});
    if (o["statistic"])
      spec.statistic =
          r.choice(o["statistic"], "objective.statistic", {"mean", "median", "p95", "max"});
    spec.diverged =
        r.number(o, "objective", "diverged", spec.diverged, "> 0", [](double x) { return x > 0; });
  }
  if (const YAML::Node c = root["constraints"]) {
    r.checkMap(c, "constraints", {"saturated_fraction"});
    if (c["saturated_fraction"])
      spec.saturated_fraction = r.number(c, "constraints", "saturated_fraction", 0, "from 0 to 1",
                                         [](double x) { return x >= 0 && x <= 1; });
  }
}

/// monte_carlo: its runs and seed; returns the block without its seed (the batch file's
/// monte_carlo of each evaluation), also kept as YAML text in the spec.
YAML::Node readMonteCarlo(const YamlReader& r, const YAML::Node& root, TuneSpec& spec) {
  const YAML::Node mc = need(r, root, "", "monte_carlo",
                             " ({runs: N, seed: S, draws: ...}: the draws of each evaluation)");
  r.checkMap(mc, "monte_carlo", {"runs", "seed", "draws", "wind_scale", "initial_position_jitter"});
  const YAML::Node runs = need(r, mc, "monte_carlo", "runs", " (runs per evaluation)");
  spec.runs = r.checkedInteger<long>(runs, "monte_carlo.runs", 1, kMaxRuns);
  spec.runs_place = placeOf(runs);
  if (mc["seed"])
    spec.seed = r.checkedInteger<std::uint64_t>(mc["seed"], "monte_carlo.seed", 0,
                                                std::numeric_limits<std::uint64_t>::max());
  YAML::Node block(YAML::NodeType::Map);
  for (auto it = mc.begin(); it != mc.end(); ++it)
    if (it->first.Scalar() != "seed") block.force_insert(it->first, it->second);
  YAML::Emitter e;
  e << block;
  spec.monte_carlo_yaml = e.c_str();
  return block;
}

/// validation {runs, seed}: the held-out draws (their seed other than the search's).
void readValidation(const YamlReader& r, const YAML::Node& root, TuneSpec& spec) {
  const YAML::Node va =
      need(r, root, "", "validation", " ({runs: N, seed: S}: the held-out draws)");
  r.checkMap(va, "validation", {"runs", "seed"});
  const YAML::Node vruns = need(r, va, "validation", "runs", "");
  spec.validation_runs = r.checkedInteger<long>(vruns, "validation.runs", 1, kMaxRuns);
  spec.validation_runs_place = placeOf(vruns);
  spec.validation_seed = spec.seed + 1;
  if (va["seed"])
    spec.validation_seed = r.checkedInteger<std::uint64_t>(
        va["seed"], "validation.seed", 0, std::numeric_limits<std::uint64_t>::max());
  if (spec.validation_seed == spec.seed)
    r.fail(va["seed"] ? va["seed"] : va,
           "validation.seed: equal to monte_carlo.seed (" + std::to_string(spec.seed) +
               "): the validation's draws would be the search's; give another seed");
}

/// search {global, local, evaluations, local_evaluations, seed}.
void readSearch(const YamlReader& r, const YAML::Node& root, TuneSpec& spec) {
  const YAML::Node se =
      need(r, root, "", "search", " ({global: crs2, local: bobyqa, evaluations: N})");
  r.checkMap(se, "search", {"global", "local", "evaluations", "local_evaluations", "seed"});
  if (se["global"])
    spec.global =
        r.choice(se["global"], "search.global", {"crs2", "isres", "esch", "direct", "none"});
  if (se["local"])
    spec.local = r.choice(se["local"], "search.local", {"bobyqa", "neldermead", "sbplx", "none"});
  const YAML::Node ev = need(r, se, "search", "evaluations", " (the evaluations in all)");
  spec.evaluations = r.checkedInteger<long>(ev, "search.evaluations", 1, kMaxEvaluations);
  spec.evaluations_place = placeOf(ev);
  if (spec.local == "bobyqa" && spec.parameters.size() < 2)
    r.fail(se["local"],
           "search.local: bobyqa needs at least 2 parameters; use neldermead or sbplx for one");
  const long after_start = spec.evaluations - 1;
  spec.local_evaluations = spec.local == "none"    ? 0
                           : spec.global == "none" ? after_start
                                                   : after_start / 3;
  if (const YAML::Node le = se["local_evaluations"]) {
    if (spec.local == "none") r.fail(le, "search.local_evaluations: search.local is none");
    spec.local_evaluations = r.checkedInteger<long>(le, "search.local_evaluations", 0,
                                                    static_cast<std::uint64_t>(after_start));
    if (spec.global == "none" && spec.local_evaluations != after_start)
      r.fail(le,
             "search.local_evaluations: with global none every evaluation after the start is the "
             "local's (" +
                 std::to_string(after_start) + ")");
  }
  if (se["seed"])
    spec.search_seed = r.checkedInteger<std::uint64_t>(se["seed"], "search.seed", 0, 0xffffffffULL);
  else
    spec.search_seed = static_cast<std::uint64_t>(spec.seed & 0xffffffffULL);
}

/// Every parameter's key must not be drawn by the Monte Carlo too.
void checkNotDrawn(const YamlReader& r, const YAML::Node& root, const TuneSpec& spec) {
  if (const YAML::Node d = root["monte_carlo"]["draws"])
    if (d.IsMap())
      for (auto it = d.begin(); it != d.end(); ++it)
        for (const auto& p : spec.parameters)
          if (it->first.IsScalar() &&
              (it->first.Scalar() == p.key || p.key.rfind(it->first.Scalar() + ".", 0) == 0))
            r.fail(it->first, "monte_carlo.draws." + p.key +
                                  ": also a searched parameter (parameters." + p.key + ")");
}

/// The Monte Carlos (of the search and of the validation), checked by the batch loader (errors
/// at the tune file's nodes) and every drawn run checked, as a batch is, before anything flies.
void loadMonteCarlos(const YAML::Node& root, const YAML::Node& block, TuneSpec& spec) {
  PlaceMap places;
  places.fallback = placeOf(root["monte_carlo"]);
  const std::string synthetic = batchText(spec, nullptr, spec.seed, spec.runs, &block);
  {
    const YAML::Node syn = YAML::Load(synthetic);
    places.add(syn["monte_carlo"], block);
  }
  try {
    std::vector<Warning> batch_warnings;
    spec.search_batch = loadBatchFromText(synthetic, spec.file, batch_warnings);
    checkDrawnRuns(spec.search_batch, 0, 1);
    spec.validation_batch = batchAt(spec, nullptr, spec.validation_seed, spec.validation_runs);
    checkDrawnRuns(spec.validation_batch, 0, 1);
  } catch (const InputError& e) {
    if (e.file != spec.file) throw;
    const Place p = places.find(e.line, e.column);
    throw InputError(spec.file, p.line, p.column, e.what());
  }
}

}  // namespace

TuneSpec loadTuneFromText(const std::string& text, const std::string& path,
                          std::vector<Warning>& warnings) {
  YamlReader r(path, "the tune file");
  TuneSpec spec;
  spec.file = path;
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    r.fail(YAML::Mark::null_mark(), "the file is empty; expected a tune mapping");
  const YAML::Node root = parseYamlDocument(text, path, "a tune file");
  try {
    if (!root || root.IsNull())
      r.fail(YAML::Mark::null_mark(), "the file is empty; expected a tune mapping");
    r.indexEmptyValues(root);
    r.checkMap(root, "",
               {"name", "description", "scenario", "controller", "parameters", "objective",
                "constraints", "monte_carlo", "validation", "search"});
    readName(r, root, path, spec);
    const std::string base_text = readScenario(r, root, path, spec, warnings);
    readParameters(r, root, YAML::Load(base_text), spec);
    readObjective(r, root, spec);
    const YAML::Node block = readMonteCarlo(r, root, spec);
    readValidation(r, root, spec);
    readSearch(r, root, spec);
    checkNotDrawn(r, root, spec);
    loadMonteCarlos(root, block, spec);
    // The identity: the tune file, the scenario file and every file it reads (by content, not
    // by path, so that a moved checkout resumes its journal).
    std::string inputs;
    for (const auto& f : spec.scenario.input_files) inputs += '\0' + f.digest;
    spec.hash = fnv1a64Hex(text + '\0' + base_text + inputs);
  } catch (const YAML::Exception& e) {
    r.fail(e.mark, e.msg);
  }
  return spec;
}

long double tuneWork(const TuneSpec& spec) {
  Scenario s = spec.scenario;
  s.controllers = {spec.controller};
  const long double per_run = scenarioWork(s);
  return per_run *
         (static_cast<long double>(spec.evaluations) * static_cast<long double>(spec.runs) +
          2.0L * static_cast<long double>(spec.validation_runs));
}

void checkTuneBudget(const TuneSpec& spec, long long max_steps) {
  const long double work = tuneWork(spec);
  if (work <= static_cast<long double>(max_steps)) return;
  char what[600];
  std::snprintf(what, sizeof what,
                "search.evaluations: the tune takes %.3Lg steps (%ld evaluations x %ld runs + 2 x "
                "%ld validation runs, "
                "each %ld steps x %zu UAV(s)), above the budget of %lld steps (--max-steps); use "
                "fewer evaluations or "
                "runs, or raise it with --max-steps N",
                work, spec.evaluations, spec.runs, spec.validation_runs, spec.scenario.steps(),
                spec.scenario.uavCount(), max_steps);
  throw InputError(spec.file, spec.evaluations_place.line, spec.evaluations_place.column, what);
}

// ---- the search ---------------------------------------------------------------------------

#ifdef FORMATION_HAVE_NLOPT
namespace {

/// The journal of `options` (none: empty): the folder's hash file checked against the tune's
/// (another tune's folder is refused) or written, and the evaluations the journal holds, a row
/// that a kill cut short cut off so that the next row starts a line.
std::vector<TuneEvaluation> openJournal(const TuneSpec& spec, const TuneOptions& options) {
  if (options.journal.empty()) return {};
  std::error_code ec;
  fs::create_directories(options.journal.parent_path(), ec);
  if (!options.hash_file.empty()) {
    if (fs::exists(options.hash_file, ec)) {
      std::string old = readAll(options.hash_file);
      while (!old.empty() && (old.back() == '\n' || old.back() == '\r')) old.pop_back();
      if (old != spec.hash)
        throw InputError(options.hash_file.string(), 1, 1,
                         "the folder holds the evaluations of another tune (hash " + old +
                             ", this tune " + spec.hash + "): remove " +
                             options.journal.parent_path().string() + " or choose another --out");
    } else {
      writeFileAtomically(options.hash_file, spec.hash + "\n");
    }
  }
  std::size_t good = 0;
  std::vector<TuneEvaluation> journal = readJournal(spec, options.journal, good);
  if (fs::exists(options.journal, ec) && fs::file_size(options.journal, ec) != good)
    fs::resize_file(options.journal, good, ec);
  return journal;
}

/// The search's evaluations in the unit cube of the parameters: each point NLopt asks is
/// replayed from the journal, taken from an earlier evaluation of the same point, or flown,
/// and recorded in `result` (its best kept).
class Search {
 public:
  Search(const TuneSpec& spec, const TuneOptions& options, TuneResult& result)
      : spec_(spec),
        options_(options),
        result_(result),
        journal_(openJournal(spec, options)),
        x0_(spec.parameters.size()) {
    for (std::size_t k = 0; k < x0_.size(); ++k)
      x0_[k] = spec.parameters[k].toUnit(spec.parameters[k].start);
  }

  /// The start point's coordinates (the scenario's values).
  const std::vector<double>& start() const { return x0_; }

  /// The coordinates of the best evaluation so far.
  std::vector<double> best() const {
    std::vector<double> xb(x0_.size());
    for (std::size_t k = 0; k < xb.size(); ++k)
      xb[k] = spec_.parameters[k].toUnit(result_.evaluations[result_.best].values[k]);
    return xb;
  }

  /// The evaluations from here on are of `phase` (start, global, local).
  void setPhase(const char* phase) { phase_ = phase; }

  /// The objective at `x`.
  double evaluate(const std::vector<double>& x) {
    TuneEvaluation e;
    e.index = static_cast<long>(result_.evaluations.size()) + 1;
    e.phase = phase_;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const TuneParameter& p = spec_.parameters[k];
      // The start's own coordinate is its value itself (exp(log(v)) may differ from v in its last bit).
      const bool at_start = x[k] == x0_[k] && p.start >= p.min && p.start <= p.max;
      e.values.push_back(at_start ? p.start : p.fromUnit(x[k]));
    }
    const std::size_t k = result_.evaluations.size();
    // A point asked again (CRS2 starts from the start point, a local search may return to its
    // best) has the same outcome: taken from its first evaluation, not flown again.
    const auto same = std::find_if(result_.evaluations.begin(), result_.evaluations.end(),
                                   [&](const TuneEvaluation& o) { return o.values == e.values; });
    if (k < journal_.size() && journal_[k].values == e.values && journal_[k].phase == e.phase) {
      e = journal_[k];
      ++result_.replayed;
    } else if (same != result_.evaluations.end()) {
      e.outcome = same->outcome;
      if (!options_.journal.empty()) appendLine(options_.journal, evaluationRow(spec_, e));
    } else {
      if (k < journal_.size())
        cutJournal(k);  // the journal parts from here: its rest is not this search's
      const auto start = std::chrono::steady_clock::now();
      const BatchSpec batch = batchAt(spec_, &e.values, spec_.seed, spec_.runs);
      e.outcome = fly(spec_, batch, options_.jobs, options_.stop);
      e.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!options_.journal.empty()) appendLine(options_.journal, evaluationRow(spec_, e));
    }
    result_.evaluations.push_back(e);
    const TuneEvaluation& best = result_.evaluations[result_.best];
    if (e.outcome.objective < best.outcome.objective) result_.best = result_.evaluations.size() - 1;
    if (options_.on_evaluation)
      options_.on_evaluation(result_.evaluations.back(), result_.evaluations[result_.best]);
    return e.outcome.objective;
  }

  /// One phase: `algorithm` from `x` for at most `evaluations` evaluations. The cap is kept
  /// here: NLopt's maxeval is not a hard bound for every algorithm (CRS2 may ask for one more).
  void run(nlopt::algorithm algorithm, long evaluations, std::vector<double> x) {
    if (evaluations <= 0) return;
    left_ = evaluations;
    const std::size_t n = x.size();
    nlopt::srand(static_cast<unsigned long>(spec_.search_seed));
    nlopt::opt opt(algorithm, static_cast<unsigned>(n));
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_min_objective(objective, this);
    opt.set_maxeval(static_cast<int>(evaluations));
    if (phase_ == "local") {
      opt.set_initial_step(std::vector<double>(n, 0.1));
      opt.set_xtol_abs(1e-4);
    }
    double f = 0;
    try {
      opt.optimize(x, f);
    } catch (const nlopt::forced_stop&) {
      if (error_) std::rethrow_exception(error_);
    } catch (const nlopt::roundoff_limited&) {  // converged as far as the objective resolves
    }
    if (error_) std::rethrow_exception(error_);
  }

 private:
  /// NLopt's objective: evaluate(), an exception kept for run() to rethrow.
  static double objective(const std::vector<double>& x, std::vector<double>&, void* data) {
    auto* s = static_cast<Search*>(data);
    if (s->left_ <= 0) throw nlopt::forced_stop();  // the phase's budget is spent (not an error)
    --s->left_;
    try {
      return s->evaluate(x);
    } catch (...) {
      s->error_ = std::current_exception();
      throw nlopt::forced_stop();
    }
  }

  /// The journal cut to its first `k` rows.
  void cutJournal(std::size_t k) {
    journal_.resize(k);
    const std::string text = readAll(options_.journal);
    std::size_t pos = 0;
    for (std::size_t line = 0; line < k; ++line) pos = text.find('\n', pos) + 1;
    std::error_code ec;
    fs::resize_file(options_.journal, pos, ec);
  }

  const TuneSpec& spec_;
  const TuneOptions& options_;
  TuneResult& result_;
  std::vector<TuneEvaluation> journal_;
  std::vector<double> x0_;
  std::string phase_ = "start";
  long left_ = 0;
  std::exception_ptr error_;
};

}  // namespace
#endif

TuneResult runTune(const TuneSpec& spec, const TuneOptions& options) {
#ifndef FORMATION_HAVE_NLOPT
  (void)spec;
  (void)options;
  throw std::runtime_error(
      "tune: this build has no NLopt (Debian's libnlopt-cxx-dev): install it and rebuild");
#else
  const auto t0 = std::chrono::steady_clock::now();
  TuneResult result;
  Search search(spec, options, result);
  search.evaluate(search.start());
  const long global_evaluations =
      spec.global == "none" ? 0 : spec.evaluations - 1 - spec.local_evaluations;
  search.setPhase("global");
  if (spec.global != "none")
    search.run(globalAlgorithm(spec.global), global_evaluations, search.start());
  search.setPhase("local");
  if (spec.local != "none")
    search.run(localAlgorithm(spec.local), spec.local_evaluations, search.best());

  // The validation on the held-out draws: the starting values (the scenario as it is) and the best.
  result.validation_start = fly(spec, spec.validation_batch, options.jobs, options.stop);
  const BatchSpec best = batchAt(spec, &result.evaluations[result.best].values,
                                 spec.validation_seed, spec.validation_runs);
  result.validation_best = fly(spec, best, options.jobs, options.stop);
  result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
#endif
}

// ---- outputs ------------------------------------------------------------------------------

std::string evaluationsHeader(const TuneSpec& spec) {
  std::string h = "evaluation,phase";
  for (const auto& p : spec.parameters) h += "," + p.key;
  h += ",objective," + spec.metric + "_mean," + spec.metric + "_median," + spec.metric + "_p95," +
       spec.metric + "_max,pairs,diverged,saturated_fraction,feasible,wall_time\n";
  return h;
}

std::string evaluationRow(const TuneSpec& spec, const TuneEvaluation& e) {
  (void)spec;
  std::string l = std::to_string(e.index) + "," + e.phase;
  for (double v : e.values) l += "," + number(v);
  const TuneOutcome& o = e.outcome;
  for (double v : {o.objective, o.mean, o.median, o.p95, o.max}) l += "," + number(v);
  l += "," + std::to_string(o.pairs) + "," + std::to_string(o.diverged) + "," +
       number(o.saturated_fraction) + "," + (o.feasible ? "1" : "0");
  char wall[32];
  std::snprintf(wall, sizeof wall, ",%.3f\n", e.wall_time);
  return l + wall;
}

std::string evaluationsCsv(const TuneSpec& spec, const TuneResult& r) {
  std::string out = evaluationsHeader(spec);
  for (const auto& e : r.evaluations) out += evaluationRow(spec, e);
  return out;
}

std::string validationCsv(const TuneSpec& spec, const TuneResult& r) {
  std::string out = "quantity,start,best\n";
  const TuneEvaluation& best = r.evaluations[r.best];
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const double start = spec.parameters[k].start;
    out += spec.parameters[k].key + "," + (std::isfinite(start) ? number(start) : "auto") + "," +
           number(best.values[k]) + "\n";
  }
  const TuneOutcome &a = r.validation_start, &b = r.validation_best;
  auto row = [&](const std::string& name, double x, double y) {
    out += name + "," + number(x) + "," + number(y) + "\n";
  };
  row("objective", a.objective, b.objective);
  row(spec.metric + "_mean", a.mean, b.mean);
  row(spec.metric + "_median", a.median, b.median);
  row(spec.metric + "_p95", a.p95, b.p95);
  row(spec.metric + "_max", a.max, b.max);
  out += "pairs," + std::to_string(a.pairs) + "," + std::to_string(b.pairs) + "\n";
  out += "diverged," + std::to_string(a.diverged) + "," + std::to_string(b.diverged) + "\n";
  row("saturated_fraction", a.saturated_fraction, b.saturated_fraction);
  out +=
      std::string("feasible,") + (a.feasible ? "1" : "0") + "," + (b.feasible ? "1" : "0") + "\n";
  return out;
}

std::string tunedYaml(const TuneSpec& spec, const TuneResult& r) {
  const TuneEvaluation& best = r.evaluations[r.best];
  const BatchSpec b = batchAt(spec, &best.values, spec.validation_seed, 1);
  Scenario s = b.grid_scenarios.front();
  s.controllers = {spec.controller};
  if (spec.name.size() + 6 <= kMaxNameLength) s.name = spec.name + "_tuned";
  std::string head = "# Tuned by formation_sim tune " + printable(spec.file) + ": " +
                     spec.controller + " on " + printable(spec.scenario_path) + "\n";
  for (std::size_t k = 0; k < spec.parameters.size(); ++k)
    head += "#   " + spec.parameters[k].key + ": " + number(best.values[k]) + "\n";
  head += "# objective (" + spec.statistic + " of " + spec.metric +
          "): " + number(best.outcome.objective) +
          " on the search's draws; validation.csv has the held-out draws\n";
  return head + scenarioToYaml(s);
}

const std::vector<std::string>& tuneSetNames() {
  static const std::vector<std::string> names = {"tuned.yaml", "evaluations.csv", "validation.csv",
                                                 "convergence.png"};
  return names;
}

void writeTuneOutputs(OutputSet& set, const TuneSpec& spec, const TuneResult& r,
                      std::string& note) {
  set.write("tuned.yaml", tunedYaml(spec, r));
  set.write("evaluations.csv", evaluationsCsv(spec, r));
  set.write("validation.csv", validationCsv(spec, r));
  const int drawn = drawConvergence(
      set.staging() / "evaluations.csv", set.staging() / "convergence.png",
      spec.name + ": " + spec.statistic + " of " + spec.metric + " (" + spec.controller + ")");
  std::error_code ec;
  if (drawn == 0 && fs::exists(set.staging() / "convergence.png", ec)) return;
  fs::remove(set.staging() / "convergence.png", ec);
  note = drawn == 3 ? "convergence.png not drawn: matplotlib is missing (Debian: apt-get install "
                      "python3-matplotlib)"
         : drawn == -1 ? "convergence.png not drawn: no python3 (Debian: apt-get install python3 "
                         "python3-matplotlib)"
                       : "convergence.png not drawn: the plot script failed (exit " +
                             std::to_string(drawn) + ")";
}

TuneResult tuneIntoFolder(const TuneSpec& spec, const fs::path& out, TuneOptions options,
                          std::string& note, const std::function<void(const fs::path&)>& waiting) {
  FileLock writer;  // one tune at a time in a folder (the journal is in it)
  lockOutputFolder(out, writer, waiting);
  OutputSet set(out, tuneSetNames());  // an unwritable folder is reported here, before any flight
  options.journal = out / ".partial" / "evaluations.csv";
  options.hash_file = out / ".partial" / "tune.hash";
  const TuneResult result = runTune(spec, options);
  writeTuneOutputs(set, spec, result, note);
  // The journal stays with the set (the same tune run again replays it: the same files).
  std::error_code ec;
  fs::create_directories(set.staging() / ".partial", ec);
  for (const fs::path& f : {options.journal, options.hash_file})
    fs::copy_file(f, set.staging() / ".partial" / f.filename(),
                  fs::copy_options::overwrite_existing);
  set.commit();
  return result;
}

// ---- the command --------------------------------------------------------------------------

namespace {

/// The options of `formation_sim tune` (OptionSpec): what its parser accepts and its help lists.
const std::vector<OptionSpec>& tuneOptions() {
  static const std::vector<OptionSpec> options = {
      {"--out", "", "DIR", "output folder", "a value"},
      {"--jobs", "-j", "N",
       "each evaluation's runs on N threads (default: the CPUs this process may use;\n"
       "the result does not depend on it)",
       "a value"},
      {"--quiet", "-q", "", "no progress lines on stderr, no table on stdout", ""},
      {"--max-steps", "", "N",
       "refuse tunes of more than N position-loop steps in all (default 1e10)", "a value"},
      {"--help", "-h", "", "this text", ""},
  };
  return options;
}

void printTuneHelp(std::ostream& out) {
  out << "usage: formation_sim tune TUNE.yaml [--out DIR] [--jobs N] [--quiet] [--max-steps N]\n"
         "\n"
         "Searches the gains of one controller (NLopt: a global algorithm, then a local one from "
         "the\n"
         "best point) for the least objective over a Monte Carlo per evaluation, then flies the "
         "best\n"
         "and the starting values on held-out draws. Writes tuned.yaml, evaluations.csv,\n"
         "validation.csv and convergence.png into DIR (default results/<tune name>/), as one set.\n"
         "A tune run again into its folder replays the evaluations it finished (DIR/.partial/).\n"
         "\n"
         "options:\n";
  writeOptionsHelp(out, tuneOptions(), 17);
  out << "\n"
         "exit status: 0 done, 2 bad input, 1 anything else. See docs/tuning.md.\n";
}

/// Reads the tune's arguments into `a` (UsageError on a bad one); false after printing --help.
bool parseTuneArguments(const std::vector<std::string>& args, FolderArguments& a) {
  if (!parseFolderArguments(args, tuneOptions(), "tune", "tune file", printTuneHelp, a,
                            [](const OptionSpec&, const std::string&) {}))
    return false;
  if (!tuneAvailable())
    throw UsageError{
        "tune: this formation_sim was built without NLopt (Debian's libnlopt-cxx-dev): install it "
        "and "
        "rebuild"};
  return true;
}

std::string g4(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

}  // namespace

int runTuneCommand(const std::vector<std::string>& args) {
  FolderArguments a;
  if (const int status = readArguments([&] { return parseTuneArguments(args, a); }); status >= 0)
    return status;

  TuneSpec spec;
  try {
    std::vector<Warning> warnings;
    spec = loadTune(a.input, warnings);
    for (const auto& w : warnings) std::cerr << w.format() << "\n";
    checkTuneBudget(spec, a.max_steps);
  } catch (const InputError& e) {
    std::cerr << e.format() << "\n";
    return exit_input;
  } catch (const UsageError& e) {
    std::cerr << "formation_sim: error: " << printable(e.message) << "\n";
    return exit_input;
  }

  const fs::path out = !a.out_arg.empty() ? fs::path(a.out_arg) : fs::path("results") / spec.name;
  const unsigned threads = a.jobs ? a.jobs : availableCpus();
  if (!a.quiet) {
    char line[600];
    std::snprintf(line, sizeof line,
                  "formation_sim: tune %s: %s of %zu parameter(s), %ld evaluations x %ld runs x "
                  "%ld steps x %zu UAV(s), "
                  "then 2 x %ld validation runs: %.3Lg steps on %u thread(s)\n",
                  spec.name.c_str(), spec.controller.c_str(), spec.parameters.size(),
                  spec.evaluations, spec.runs, spec.scenario.steps(), spec.scenario.uavCount(),
                  spec.validation_runs, tuneWork(spec), threads);
    std::cerr << line;
  }
  try {
    TuneOptions options;
    options.jobs = a.jobs;
    // A test's stand-in for a kill -9 after K evaluations flown (the journal is what survives).
    long stop_after = -1;
    if (const char* k = std::getenv("FORMATION_TUNE_KILL_AFTER")) parseLong(k, stop_after);
    long flown = 0;
    options.on_evaluation = [&](const TuneEvaluation& e, const TuneEvaluation& best) {
      if (!e.replayed && ++flown == stop_after) std::raise(SIGKILL);
      if (a.quiet) return;
      std::cerr << "formation_sim: tune " << spec.name << ": " << e.index << "/" << spec.evaluations
                << " (" << e.phase << "): objective " << g4(e.outcome.objective) << " m"
                << (e.outcome.diverged ? ", " + std::to_string(e.outcome.diverged) + " diverged"
                                       : "")
                << (e.outcome.feasible ? "" : ", saturated") << "; best "
                << g4(best.outcome.objective) << " m (evaluation " << best.index << ")"
                << (e.replayed ? " [replayed]" : "") << "\n";
    };
    std::string note;
    const TuneResult result = tuneIntoFolder(spec, out, options, note, [&](const fs::path& lock) {
      std::cerr << "formation_sim: another tune is writing into " << printable(out.string())
                << " (it holds " << printable(lock.string()) << "): waiting for it to finish\n";
    });
    if (!note.empty() && !a.quiet) std::cerr << "formation_sim: note: " << note << "\n";
    if (!a.quiet) {
      const TuneEvaluation& best = result.evaluations[result.best];
      if (result.replayed)
        std::cerr << "formation_sim: replayed " << result.replayed << " evaluations from "
                  << (out / ".partial" / "evaluations.csv").string() << "\n";
      std::cout << "best of " << result.evaluations.size() << " evaluations (evaluation "
                << best.index << ", " << best.phase << "):\n";
      for (std::size_t k = 0; k < spec.parameters.size(); ++k)
        std::cout << "  " << spec.parameters[k].key << ": " << number(best.values[k]) << "\n";
      std::cout << "validation (" << spec.validation_runs << " held-out runs, " << spec.statistic
                << " of " << spec.metric << "): start " << g4(result.validation_start.objective)
                << " m (" << result.validation_start.diverged << " of "
                << result.validation_start.pairs << " diverged), best "
                << g4(result.validation_best.objective) << " m (" << result.validation_best.diverged
                << " of " << result.validation_best.pairs << " diverged)\n";
      std::cout << "wrote " << (out / "tuned.yaml").string() << ", evaluations.csv, validation.csv"
                << (note.empty() ? ", convergence.png" : "") << "\n";
    }
    return exit_ok;
  } catch (const InputError& e) {
    std::cerr << e.format() << "\n";
    return exit_input;
  } catch (...) {
    return reportException();
  }
}

}  // namespace formation::sim
