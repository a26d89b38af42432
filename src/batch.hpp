#pragma once
// Batch runs (`formation_sim batch`, `formation_sim merge`): parameter grids and Monte Carlo
// campaigns over a base scenario, run in parallel, shardable across machines, resumable.
//
// A batch file names a base scenario and what varies:
//   grid:         dotted scenario keys -> lists of values, full factorial (last key fastest)
//   monte_carlo:  runs per grid point, plus random draws (per dotted key, wind scale, jitter)
// Run ids count from 0: run_id = grid_point * runs_per_point + draw. Every random choice of a
// run comes from deriveSeed(batch seed, run_id), so results depend neither on --jobs nor on
// the sharding. docs/batch.md "The batch file" gives the file format.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scenario.hpp"
#include "simulation.hpp"

namespace formation::sim {

/// A place in the batch file (1-based), for messages.
struct Place {
  int line = 1, column = 1;
};

/// A probability distribution of a Monte Carlo draw.
struct Distribution {
  enum class Kind { uniform, normal } kind = Kind::uniform;
  double a = 0, b = 0;  ///< uniform: [lo, hi]; normal: mean, stddev
  Place place;          ///< of the distribution's mapping in the batch file
  double draw(Random& rng) const;
  /// A bound on |draw| (inf when a draw could overflow): checked finite at load.
  double largestDraw() const;
};

/// One value of a grid axis.
struct GridValue {
  std::string yaml;  ///< the value as YAML text (YAML::Dump of the batch file's node)
  std::string text;  ///< as written in runs.csv/aggregate.csv (numbers in shortest round-trip form)
  Place place;
};

struct GridAxis {
  std::string key;  ///< dotted scenario key, e.g. gains.rbf.a
  std::vector<GridValue> values;
  Place place;  ///< of the key
};

/// A Monte Carlo draw of one scalar scenario key.
struct KeyDraw {
  std::string key;
  Distribution distribution;
  Place place;  ///< of the key
};

/// Initial-position jitter: per UAV and axis, normal(0, sigma) or uniform(-h, h) metres.
struct Jitter {
  Distribution::Kind kind = Distribution::Kind::normal;
  double size = 0;  ///< sigma or half width
  Place place;
};

struct BatchSpec {
  std::string file;  ///< the batch file as given
  std::string name;  ///< `name:` or the file's stem
  std::string description;
  std::string scenario_path;  ///< resolved against the batch file's folder
  std::string base_text;      ///< the base scenario's text
  long long base_nodes = 0;   ///< its YAML nodes (the cost of loading it, for the limits)
  std::uint64_t seed = 1;     ///< batch seed
  std::optional<std::uint64_t> scenario_seed;  ///< fixed scenario seed; absent: derived per run
  std::string
      hash;  ///< 16 hex digits: FNV-1a 64 of the batch file, the base scenario file and the bytes of every file a scenario reads (series files)
  std::vector<GridAxis> grid;
  bool monte_carlo = false;
  long runs_per_point = 1;  ///< monte_carlo.runs, or 1
  Place runs_place;         ///< of monte_carlo.runs (or of grid), for the budget's message
  std::vector<KeyDraw> draws;
  std::optional<Distribution> wind_scale;
  std::optional<Jitter> jitter;
  std::vector<std::string> controllers;  ///< resolved (batch `controllers:` or the base scenario's)
  std::vector<Scenario>
      grid_scenarios;  ///< one per grid point, validated (seed/wind/jitter not yet applied)

  long gridPoints() const { return static_cast<long>(grid_scenarios.size()); }
  long totalRuns() const { return gridPoints() * runs_per_point; }
  /// Whether a run can be refused by what it draws (key draws, a wind scale, a jitter): every
  /// run is then built and checked, in run-id order, before any runs (the CLI and run_batch).
  bool drawsEachRun() const {
    return !draws.empty() || wind_scale.has_value() || jitter.has_value();
  }
  /// Index of each axis's value at grid point `g` (the last axis varies fastest).
  std::vector<std::size_t> gridIndex(long g) const;
  std::size_t uavCount() const {
    return grid_scenarios.empty() ? 0 : grid_scenarios.front().uavCount();
  }
};

/// Loads and validates a batch file: every key, the base scenario, every grid point's scenario,
/// each draw's range. Throws InputError (`FILE:LINE:COLUMN: error: WHAT`); appends warnings.
BatchSpec loadBatch(const std::string& path, std::vector<Warning>& warnings);

/// loadBatch on the batch file's text (`path` names it and locates its base scenario).
BatchSpec loadBatchFromText(const std::string& text, const std::string& path,
                            std::vector<Warning>& warnings);

/// Checks the position-loop steps of the whole batch (every run, controller and UAV) against
/// `max_steps` (InputError at monte_carlo.runs, or grid).
void checkBatchBudget(const BatchSpec& spec, long long max_steps);

/// One run, ready to fly.
struct RunInstance {
  long run_id = 0;
  Scenario scenario;
  std::vector<double> drawn;  ///< one per BatchSpec::draws
  double wind_scale = 1.0;
};

/// Builds runs. Not thread-safe: one per thread (each owns its copy of the YAML trees).
class RunBuilder {
 public:
  explicit RunBuilder(const BatchSpec& spec);
  ~RunBuilder();
  RunBuilder(const RunBuilder&) = delete;
  RunBuilder& operator=(const RunBuilder&) = delete;
  /// The run's scenario: grid values and key draws applied to the base YAML and validated by the
  /// strict loader (throws InputError at the batch file's draw), then the scenario seed, the wind
  /// scale and the jitter. Draw order: key draws in file order, wind scale, jitter (UAV 1 x y z, ...).
  RunInstance build(long run_id) const;

 private:
  struct Impl;
  const BatchSpec& spec_;
  Impl* impl_;
};

/// Every run first, first + step, ... below spec.totalRuns() built and checked in run-id order,
/// when a run can be refused by what it draws (spec.drawsEachRun()); nothing otherwise. Throws
/// the first refusal (InputError): the lowest bad run, whatever runs them afterwards and on how
/// many threads. `checked(k)` is called after the k-th run checked (progress). The CLI and
/// formation.run_batch call it before anything runs.
void checkDrawnRuns(const BatchSpec& spec, long first, long step,
                    const std::function<void(std::size_t)>& checked = {});

/// runs.csv's header and the rows of one run (the UAV rows of every controller, in order).
std::string runsHeader(const BatchSpec& spec);
std::string runRows(const BatchSpec& spec, const RunInstance& run,
                    const std::vector<UavRun>& results);

/// Statistics of a sample. Empty input: n = 0 and NaN everywhere. `std` is the sample standard
/// deviation (n - 1 in the denominator; NaN for n < 2). `median` and `p95` are quantiles by linear
/// interpolation between order statistics (Hyndman & Fan type 7, R's and NumPy's default):
/// with x sorted ascending and h = (n - 1) p, Q(p) = x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h]).
struct SummaryStats {
  long n = 0;
  double mean, std, median, p95, max;
};
SummaryStats summarize(const std::vector<double>& values);
/// Type-7 quantile of ascending `sorted` (non-empty), 0 <= p <= 1.
double quantileType7(const std::vector<double>& sorted, double p);

/// What aggregation needs to know about a runs table (from the spec, or from shard.yaml).
struct BatchLayout {
  std::size_t grid_columns = 0;  ///< grid keys are columns 1 .. grid_columns of runs.csv
  std::vector<std::string> controllers;
  long runs_per_point = 1;
  long total_runs = 0;
};

/// One row of runs.csv, split.
struct RunRow {
  long run_id = 0;
  std::string line;                 ///< the whole line, without the newline
  std::vector<std::string> fields;  ///< raw fields (CSV quoting kept)
};

/// Splits one CSV line into raw fields (quotes kept; commas inside quotes do not split).
std::vector<std::string> splitCsvLine(const std::string& line);

/// Parses rows (no header); throws std::runtime_error naming `origin` on a malformed row.
std::vector<RunRow> parseRunRows(const std::string& text, std::size_t columns,
                                 const std::string& origin);

/// aggregate.csv from a complete runs table in run-id order: one row per grid point and
/// controller with runs, pairs, diverged, rmse_settled_{mean,std,median,p95,max}, divergence_rate.
/// Diverged (run, UAV) pairs count in divergence_rate only; their rmse_settled is left out.
std::string aggregateCsv(const std::string& header, const std::vector<RunRow>& rows,
                         const BatchLayout& layout);

/// What `formation_sim merge` reads of one shard folder, checked: shard.yaml's text and its
/// runs.csv's (the header, the rows of exactly the listed runs, every field: controller, UAV,
/// draws, metrics). Throws InputError naming the file, the row's line and the field's column.
void checkShardInput(const std::string& shard_yaml, const std::string& yaml_file,
                     const std::string& runs_csv, const std::string& csv_file);

/// `formation_sim batch ...` and `formation_sim merge ...` (args without the program name and
/// without the subcommand). Return the exit status.
int runBatchCommand(const std::vector<std::string>& args);
int runMergeCommand(const std::vector<std::string>& args);

}  // namespace formation::sim
