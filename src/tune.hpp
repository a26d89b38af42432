#pragma once
// Gain tuning (`formation_sim tune`, formation.tune): a controller's numeric gains searched by
// NLopt (a global algorithm, then a local one from the best point) over [0, 1]-scaled
// parameters, each evaluation a Monte Carlo of the batch engine (BatchSpec, RunBuilder: the
// batch file's draws, seeds and checks), the best and the starting values then flown on
// held-out draws. docs/tuning.md gives the tune file and the outputs.
//
// A tune file names a scenario, a controller, the parameters (dotted keys of that controller's
// gains, each a range, linear or log), the objective (a metric of each (run, UAV) pair, a
// statistic over them, a diverged pair counted as a given number of metres), an optional
// saturation constraint, the Monte Carlo of each evaluation (the batch file's monte_carlo
// block, plus its seed), the validation draws (runs, another seed) and the search (algorithms
// and evaluations). The result depends on the file alone: every evaluation's runs are the
// batch's (deriveSeed(seed, run id)), gathered in run-id order, and NLopt's stochastic
// algorithms are seeded (nlopt::srand), so any --jobs gives the same bits.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "batch.hpp"
#include "output.hpp"

namespace formation::sim {

/// Whether this build has NLopt (the tune command and formation.tune need it).
bool tuneAvailable();

/// One searched parameter: a dotted numeric key of the controller's gains and its range.
struct TuneParameter {
  std::string key;
  double min = 0, max = 1;
  bool log = false;  ///< searched on log(value)
  double start = 0;  ///< the scenario's value (NaN when it is derived, "auto")
  Place place, min_place, max_place;
  double fromUnit(double u) const;  ///< [0, 1] -> the value (u clamped)
  double toUnit(double v) const;    ///< the value -> [0, 1] (clamped; NaN -> 0.5)
};

struct TuneSpec {
  std::string file, name, description;
  std::string scenario_path;  ///< resolved against the tune file's folder
  std::string controller;
  std::vector<TuneParameter> parameters;
  std::string metric = "rmse_settled";  ///< rmse_settled | rmse | max_settled
  std::string statistic = "p95";        ///< mean | median | p95 | max
  double diverged = 10.0;               ///< a diverged (run, UAV) pair counts as this many metres
  std::optional<double>
      saturated_fraction;  ///< at most this fraction of steps tilt- or thrust-limited
  long runs = 1;           ///< monte_carlo.runs
  std::uint64_t seed = 1;  ///< monte_carlo.seed
  long validation_runs = 1;
  std::uint64_t validation_seed = 2;
  std::string global = "crs2", local = "bobyqa";  ///< or "none"
  long evaluations = 1;                           ///< in all: the start, the global's, the local's
  long local_evaluations = 0;                     ///< of those, the local algorithm's
  std::uint64_t search_seed = 1;                  ///< nlopt::srand
  std::string hash;  ///< 16 hex digits: the tune file, the scenario and its inputs
  Place evaluations_place, runs_place, validation_runs_place;
  std::string monte_carlo_yaml;  ///< the monte_carlo block without its seed (YAML)
  Scenario scenario;             ///< the base scenario, controllers = {controller}
  BatchSpec search_batch;        ///< the search's Monte Carlo at the starting values (checked)
  BatchSpec validation_batch;    ///< the validation's, at the starting values (checked)
};

/// Loads and checks a tune file: every key, the scenario, each parameter (a numeric key of the
/// controller; min < max; min > 0 on a log scale; both ends accepted by the scenario), the
/// Monte Carlo's draws (the batch loader's checks, reported at the tune file's line). Throws
/// InputError (`FILE:LINE:COLUMN: error: WHAT`); appends warnings.
TuneSpec loadTune(const std::string& path, std::vector<Warning>& warnings);
TuneSpec loadTuneFromText(const std::string& text, const std::string& path,
                          std::vector<Warning>& warnings);

/// The numeric keys a tune of `controller` may search (its gains and the attitude loop's).
std::vector<std::string> tunableKeys(const std::string& controller);

/// The position-loop steps of the whole tune (evaluations x runs + the validation's two
/// Monte Carlos, every UAV), weighted as the batch's budget weighs them; InputError at
/// search.evaluations when above `max_steps`.
long double tuneWork(const TuneSpec& spec);
void checkTuneBudget(const TuneSpec& spec, long long max_steps);

/// A Monte Carlo's statistics of the metric over its (run, UAV) pairs.
struct TuneOutcome {
  double objective = 0;                           ///< the statistic, plus the constraint's penalty
  double mean = 0, median = 0, p95 = 0, max = 0;  ///< of the metric, diverged pairs as `diverged`
  long pairs = 0, diverged = 0;
  double saturated_fraction = 0;  ///< tilt- plus thrust-limited steps over all steps flown
  bool feasible = true;           ///< within constraints.saturated_fraction
};

struct TuneEvaluation {
  long index = 0;              ///< from 1
  std::string phase;           ///< start | global | local
  std::vector<double> values;  ///< one per parameter
  TuneOutcome outcome;
  double wall_time = 0;   ///< [s] (as recorded when replayed)
  bool replayed = false;  ///< read back from the journal, not flown
};

struct TuneResult {
  std::vector<TuneEvaluation> evaluations;
  std::size_t best = 0;  ///< index into evaluations
  TuneOutcome validation_start, validation_best;
  long replayed = 0;     ///< evaluations taken from the journal
  double wall_time = 0;  ///< [s] of this call
};

struct TuneOptions {
  unsigned jobs = 0;  ///< 0: the CPUs this process may use
  /// The journal (evaluations.csv's rows, appended as each evaluation ends); empty: none. A
  /// journal there already (of this tune: `hash_file` holds spec.hash) is replayed to NLopt.
  std::filesystem::path journal, hash_file;
  /// Called after every evaluation (the evaluation, the best so far).
  std::function<void(const TuneEvaluation&, const TuneEvaluation&)> on_evaluation;
  /// When set and it becomes true, the tune stops (std::runtime_error "interrupted").
  const std::atomic<bool>* stop = nullptr;
};

/// Runs the search, then the validation of the best and the starting values.
TuneResult runTune(const TuneSpec& spec, const TuneOptions& options);

/// The output files: evaluations.csv (header + the journal's rows), validation.csv, tuned.yaml.
std::string evaluationsHeader(const TuneSpec& spec);
std::string evaluationRow(const TuneSpec& spec, const TuneEvaluation& e);
std::string evaluationsCsv(const TuneSpec& spec, const TuneResult& r);
std::string validationCsv(const TuneSpec& spec, const TuneResult& r);
std::string tunedYaml(const TuneSpec& spec, const TuneResult& r);

/// Writes evaluations.csv, validation.csv, tuned.yaml and convergence.png (a plot by Debian's
/// python3 and matplotlib; a note in `note` when it cannot be drawn) into the set.
void writeTuneOutputs(OutputSet& set, const TuneSpec& spec, const TuneResult& r, std::string& note);

/// runTune with its journal in `out`/.partial/ (replayed when it is this tune's), then the
/// outputs written into `out` as one set (writeTuneOutputs; the journal kept beside them).
/// `waiting` is called when another writer holds the folder (lockOutputFolder).
TuneResult tuneIntoFolder(const TuneSpec& spec, const std::filesystem::path& out,
                          TuneOptions options, std::string& note,
                          const std::function<void(const std::filesystem::path&)>& waiting);

/// The names of the tune folder's set.
const std::vector<std::string>& tuneSetNames();

/// `formation_sim tune ...` (args without the program name and the subcommand).
int runTuneCommand(const std::vector<std::string>& args);

}  // namespace formation::sim
