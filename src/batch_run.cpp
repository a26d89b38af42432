// `formation_sim batch`: the parallel runner with per-run completion records (resume), progress
// on stderr and sharding (--shard, Slurm arrays); `formation_sim merge` is in batch_merge.cpp.
//
// Output folder of a batch:
//   runs.csv, aggregate.csv         the results (a shard: runs.csv with its rows, and shard.yaml)
//   runs/<run_id>/                  with --traces: the normal outputs of each run
//   .partial/batch.hash             the batch's hash (batch file + base scenario)
//   .partial/<run_id>.csv           each finished run's rows, written atomically when it ends;
//                                   a run whose record is there is skipped when the batch is run
//                                   again, and the final files are assembled from the records.
//   .partial/runs/<run_id>/         with --traces: each run's folder, swapped in when it ends
//                                   (output.hpp's OutputSet); a run traced there is not run again.
// The folder is written as a set (OutputSet with the batch's names): runs.csv, aggregate.csv,
// shard.yaml and runs/ are built in a staging folder beside it (runs/ as hard links of the run
// folders in .partial/runs, no copy), with hard links of everything else the folder holds
// (.partial/, a figures/ folder), and swapped in together at the end, so that a batch killed at
// any point leaves the complete old set or the complete new one.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "batch.hpp"
#include "batch_folder.hpp"
#include "budget.hpp"
#include "options.hpp"
#include "output.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

namespace formation::sim {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void onStopSignal(int sig) { g_signal = sig; }

/// Installs SIGINT/SIGTERM handlers for its lifetime: a signal lets the running runs finish
/// (their records are kept), then the process ends by that signal.
class StopSignals {
 public:
  StopSignals() {
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
    // A signal the parent set to be ignored (e.g. SIGINT for a shell's background job) stays ignored.
    if (old_int_.sa_handler == SIG_IGN) sigaction(SIGINT, &old_int_, nullptr);
    if (old_term_.sa_handler == SIG_IGN) sigaction(SIGTERM, &old_term_, nullptr);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

/// The run ids of a shard, computed rather than listed (a batch of 1e7 runs would otherwise
/// hold an 80 MB list before its first run): first, first + step, ... below total.
class RunIds {
 public:
  RunIds() = default;
  RunIds(long first, long step, long total)
      : first_(first),
        step_(step),
        size_(first < total ? static_cast<std::size_t>((total - first + step - 1) / step) : 0) {}
  std::size_t size() const { return size_; }
  long operator[](std::size_t k) const { return first_ + static_cast<long>(k) * step_; }
  struct iterator {
    const RunIds* ids;
    std::size_t k;
    long operator*() const { return (*ids)[k]; }
    iterator& operator++() {
      ++k;
      return *this;
    }
    bool operator!=(const iterator& o) const { return k != o.k; }
  };
  iterator begin() const { return {this, 0}; }
  iterator end() const { return {this, size_}; }
  operator std::vector<long>() const {  // shard.yaml's list
    std::vector<long> v;
    v.reserve(size_);
    for (long id : *this) v.push_back(id);
    return v;
  }

 private:
  long first_ = 0, step_ = 1;
  std::size_t size_ = 0;
};

struct Shard {
  long index = 1, count = 1;  ///< shard I of N, 1 <= I <= N
  bool sharded = false;       ///< given by --shard or by a Slurm array
  std::string origin;         ///< for messages: "--shard 2/3" or "SLURM_ARRAY_TASK_ID=..."
};

constexpr long kMaxShards = 1000000;

Shard parseShard(const std::string& text) {
  const std::string expected =
      "expected I/N with integers 1 <= I <= N <= " + std::to_string(kMaxShards);
  const std::size_t slash = text.find('/');
  long i = 0, n = 0;
  // A usage error (`formation_sim: error: --shard: ...`), as every bad option value.
  const std::string got = ", got '" + shortened(text, 60) + "'";
  if (slash == std::string::npos || !parseLong(text.substr(0, slash), i) ||
      !parseLong(text.substr(slash + 1), n))
    throw UsageError{"--shard: " + expected + got};
  if (n < 1 || n > kMaxShards) throw UsageError{"--shard: " + expected + got};
  if (i < 1) throw UsageError{"--shard: " + expected + got + " (shards count from 1)"};
  if (i > n) throw UsageError{"--shard: " + expected + got + " (I is above N)"};
  return {i, n, true, "--shard " + text};
}

/// A Slurm array task's shard: N = SLURM_ARRAY_TASK_COUNT and
/// I = (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP + 1
/// (MIN 0 and STEP 1 when unset), so --array=0-9, --array=1-10 and --array=0-18:2 all give
/// shards 1..10. An array given as a list with gaps (--array=1,5,9) does not map onto shards:
/// every task of it is refused, before any work, by SLURM_ARRAY_TASK_MAX != MIN + (COUNT - 1) * STEP
/// (a task whose own id happened to map, such as 1 of 1,5,9, would otherwise run a shard of a
/// split the other tasks refuse).
std::optional<Shard> shardFromSlurm() {
  const char* id_text = std::getenv("SLURM_ARRAY_TASK_ID");
  if (!id_text) return std::nullopt;
  auto get = [](const char* name, long fallback, bool required) {
    const char* v = std::getenv(name);
    if (!v) {
      if (required)
        throw InputError(
            name, 1, 1,
            std::string(name) + ": not set although SLURM_ARRAY_TASK_ID is; give --shard I/N");
      return fallback;
    }
    long x = 0;
    if (!parseLong(v, x))
      throw InputError(name, 1, 1, std::string(name) + ": expected an integer, got '" + v + "'");
    return x;
  };
  const long id = get("SLURM_ARRAY_TASK_ID", 0, true),
             count = get("SLURM_ARRAY_TASK_COUNT", 0, true);
  const long max = get("SLURM_ARRAY_TASK_MAX", 0, true);
  const long min = get("SLURM_ARRAY_TASK_MIN", 0, false),
             step = get("SLURM_ARRAY_TASK_STEP", 1, false);
  const std::string origin = "SLURM_ARRAY_TASK_ID=" + std::to_string(id) + " (MIN " +
                             std::to_string(min) + ", MAX " + std::to_string(max) + ", STEP " +
                             std::to_string(step) + ", COUNT " + std::to_string(count) + ")";
  const std::string advice =
      ": use a plain range such as --array=1-N (resubmit the whole range), or pass --shard I/N";
  const std::string unmapped = origin + " does not map onto a shard I/N" + advice;
  // Slurm's array indices are >= 0: with 0 <= MIN <= ID, ID - MIN cannot overflow.
  if (count < 1 || count > kMaxShards || step < 1 || step > kMaxShards || min < 0)
    throw InputError("SLURM_ARRAY_TASK_ID", 1, 1, unmapped);
  // Evenly spaced, checked first so that every task of a gapped array gives this same error:
  // the last id is MIN + (COUNT - 1) * STEP (the span is at most kMaxShards^2).
  const long span = (count - 1) * step;
  const bool fits = min <= std::numeric_limits<long>::max() - span;
  if (!fits || max != min + span)
    throw InputError(
        "SLURM_ARRAY_TASK_MAX", 1, 1,
        origin +
            ": the array is not one evenly spaced range (MAX is not MIN + (COUNT - 1) * STEP = " +
            (fits ? std::to_string(min + span) : std::string("out of range")) +
            "), so its tasks do not map onto shards" + advice);
  if (id < min || (id - min) % step != 0 || (id - min) / step >= count)
    throw InputError("SLURM_ARRAY_TASK_ID", 1, 1, unmapped);
  return Shard{(id - min) / step + 1, count, true, origin};
}

/// Progress on stderr: a bar updated in place on a terminal, plain lines (every 10 % or 10 s)
/// otherwise, nothing when quiet.
class Progress {
 public:
  Progress(long total, bool quiet) : total_(total), quiet_(quiet), tty_(::isatty(2) != 0) {
    start_ = last_line_ = std::chrono::steady_clock::now();
  }
  void update(long done, bool last) {
    if (quiet_ || total_ == 0) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0;
    const double left = rate > 0 ? static_cast<double>(total_ - done) / rate : 0;
    char line[200];
    if (tty_) {
      const int width = 30, filled = static_cast<int>(width * done / total_);
      std::string bar(static_cast<std::size_t>(filled), '=');
      if (filled < width)
        bar += '>' + std::string(static_cast<std::size_t>(width - filled - 1), ' ');
      std::snprintf(line, sizeof line, "\r[%s] %ld/%ld  %.1f runs/s  %s left\033[K", bar.c_str(),
                    done, total_, rate, clock(left).c_str());
      std::cerr << line;
      if (last) std::cerr << "\n";
      std::cerr.flush();
      return;
    }
    const long decile = 10 * done / total_;
    const bool due =
        decile > last_decile_ || std::chrono::duration<double>(now - last_line_).count() >= 10.0;
    if (!(due && done > last_done_) && !(last && done != last_done_)) return;
    std::snprintf(line, sizeof line,
                  "formation_sim: batch: %ld/%ld runs (%ld%%), %.1f runs/s, %s left\n", done,
                  total_, 100 * done / total_, rate, clock(left).c_str());
    std::cerr << line;
    last_decile_ = decile;
    last_done_ = done;
    last_line_ = now;
  }

 private:
  static std::string clock(double s) {
    const long t = std::lround(s);
    char b[32];
    if (t >= 3600)
      std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    else
      std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
    return b;
  }
  long total_;
  bool quiet_, tty_;
  long last_decile_ = 0, last_done_ = 0;
  std::chrono::steady_clock::time_point start_, last_line_;
};

std::string yamlQuoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string shardYaml(const ShardInfo& s) {
  std::ostringstream o;
  o << "# A shard of a formation_sim batch. Combine the shard folders into the single-machine "
       "outputs\n"
       "# (runs.csv, aggregate.csv) with: formation_sim merge SHARD_DIR... --out DIR\n";
  o << "batch: " << yamlQuoted(s.batch) << "\n";
  o << "name: " << s.name << "\n";
  o << "batch_hash: " << yamlQuoted(s.hash)
    << "   # FNV-1a 64 of the batch file and the base scenario file\n";
  o << "shard: " << s.shard << "\n";
  o << "shards: " << s.shards << "\n";
  o << "total_runs: " << s.total_runs << "\n";
  o << "runs_per_point: " << s.runs_per_point << "\n";
  o << "grid_keys: [";
  for (std::size_t i = 0; i < s.grid_keys.size(); ++i) o << (i ? ", " : "") << s.grid_keys[i];
  o << "]\ncontrollers: [";
  for (std::size_t i = 0; i < s.controllers.size(); ++i) o << (i ? ", " : "") << s.controllers[i];
  o << "]\nuavs: " << s.uavs << "\n";
  o << "runs_done: " << s.run_ids.size() << "\n";
  o << "run_ids: [";
  for (std::size_t i = 0; i < s.run_ids.size(); ++i) o << (i ? ", " : "") << s.run_ids[i];
  o << "]\n";
  return o.str();
}

/// Rows of a finished run's record, or empty when it is missing or not whole.
std::vector<RunRow> readRecord(const fs::path& p, long run_id, std::size_t columns,
                               std::size_t rows_per_run) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return {};
  try {
    std::vector<RunRow> rows = parseRunRows(readFileText(p), columns, p.string());
    if (rows.size() != rows_per_run) return {};
    for (const auto& r : rows)
      if (r.run_id != run_id) return {};
    return rows;
  } catch (const std::exception&) {
    return {};
  }
}

/// The options of `formation_sim batch` (OptionSpec): what its parser accepts and its help lists.
const std::vector<OptionSpec>& batchOptions() {
  static const std::vector<OptionSpec> options = {
      {"--out", "", "DIR", "output folder", "a value"},
      {"--jobs", "-j", "N",
       "runs in parallel on N threads (default: the CPUs this process may use)", "a value"},
      {"--shard", "", "I/N",
       "run only the run ids with run_id % N == I - 1 (1 <= I <= N); without it,\n"
       "a Slurm array task takes I/N from SLURM_ARRAY_TASK_{ID,MIN,STEP,COUNT}",
       "a value"},
      {"--traces", "", "", "also write each run's traces into DIR/runs/<run_id>/", ""},
      {"--format", "", "F",
       "the traces' format with --traces: csv (default) or npy (as formation_sim --format)",
       "a value"},
      {"--quiet", "-q", "", "no progress on stderr, no table on stdout", ""},
      {"--max-steps", "", "N",
       "refuse batches of more than N position-loop steps in all (default 1e10)", "a value"},
      {"--help", "-h", "", "this text", ""},
  };
  return options;
}

void printBatchHelp(std::ostream& out) {
  out << "usage: formation_sim batch BATCH.yaml [--out DIR] [--jobs N] [--shard I/N] [--traces "
         "[--format csv|npy]]\n"
         "                           [--quiet] [--max-steps N]\n"
         "\n"
         "Runs every run of the batch (grid points x Monte Carlo draws) with every listed "
         "controller\n"
         "and writes runs.csv and aggregate.csv into DIR (default results/<batch name>/;\n"
         "a shard: runs.csv and shard.yaml, default results/<batch name>/shard-I-of-N/).\n"
         "A batch run again into the same folder skips the runs it has finished (DIR/.partial/).\n"
         "\n"
         "options:\n";
  writeOptionsHelp(out, batchOptions(), 17);
  out << "\n"
         "exit status: 0 done (diverged runs are results: see divergence_rate), 2 bad input,\n"
         "1 anything else. SIGINT/SIGTERM: the running runs finish and are kept, then it stops.\n";
}

/// The entries of a batch's output folder that one batch run replaces together.
std::vector<std::string> batchSetNames(bool traces) {
  std::vector<std::string> names = {"runs.csv", "aggregate.csv", "shard.yaml"};
  if (traces) names.push_back("runs");
  return names;
}

}  // namespace

namespace {

/// What the batch's command line says (the batch file is `input`).
struct BatchArguments : FolderArguments {
  bool traces = false, have_format = false;
  TraceFormat format = TraceFormat::csv;
  std::optional<std::string> shard_text;
};

/// Reads the batch's arguments into `a` (UsageError on a bad one); false after printing --help.
bool parseBatchArguments(const std::vector<std::string>& args, BatchArguments& a) {
  auto on_other = [&](const OptionSpec& o, const std::string& v) {
    const std::string name = o.name;
    if (name == "--shard") {
      a.shard_text = v;
    } else if (name == "--traces") {
      a.traces = true;
    } else if (name == "--format") {
      a.format = parseFormatOption(v);
      a.have_format = true;
    }
  };
  if (!parseFolderArguments(args, batchOptions(), "batch", "batch file", printBatchHelp, a,
                            on_other))
    return false;
  if (a.have_format && !a.traces)
    throw UsageError{"batch: --format is the format of the traces: give --traces too"};
  return true;
}

/// A batch as it is run: the spec, the shard and its run ids, the folder and its rows' layout.
struct BatchJob {
  BatchArguments args;
  BatchSpec spec;
  Shard shard;
  RunIds shard_ids;
  fs::path out, partial;
  std::string header;
  std::size_t columns = 0, rows_per_run = 0;

  fs::path recordOf(long id) const { return partial / (std::to_string(id) + ".csv"); }
  std::vector<RunRow> record(long id) const {
    return readRecord(recordOf(id), id, columns, rows_per_run);
  }
  /// Whether `run_dir` holds a run's traces in the batch's format.
  bool tracedIn(const fs::path& run_dir) const {
    std::error_code ec;
    return fs::exists(run_dir / "summary.csv", ec) &&
           fs::exists(run_dir / traceFileNames(args.format)[2], ec);
  }
};

/// Loads the batch and its shard and checks them before any run: the budget, then every run
/// with key draws, a wind scale or a jitter is built and checked (its draws within what the
/// scenario accepts); a check that takes more than 2 s says so on stderr, every 10 s.
/// InputError or UsageError on bad input.
void loadBatchJob(BatchJob& job) {
  if (job.args.shard_text) {
    job.shard = parseShard(*job.args.shard_text);
  } else if (auto s = shardFromSlurm()) {
    job.shard = *s;
  }
  std::vector<Warning> warnings;
  job.spec = loadBatch(job.args.input, warnings);
  for (const auto& w : warnings) std::cerr << w.format() << "\n";
  checkBatchBudget(job.spec, job.args.max_steps);  // before any run is checked
  job.shard_ids = RunIds(job.shard.index - 1, job.shard.count, job.spec.totalRuns());
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  bool said = false;
  checkDrawnRuns(job.spec, job.shard.index - 1, job.shard.count, [&](std::size_t k) {
    if (job.args.quiet || (k & 255) != 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - start).count() < 2 ||
        (said && std::chrono::duration<double>(now - last).count() < 10))
      return;
    std::cerr << "formation_sim: batch: checked the draws of " << k << " of "
              << job.shard_ids.size() << " runs\n";
    said = true;
    last = now;
  });
}

/// The folder and the rows' layout, from the loaded batch and the arguments.
void placeBatchJob(BatchJob& job) {
  const Shard& shard = job.shard;
  job.out =
      !job.args.out_arg.empty() ? fs::path(job.args.out_arg)
      : shard.sharded
          ? fs::path("results") / job.spec.name /
                ("shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count))
          : fs::path("results") / job.spec.name;
  job.partial = job.out / ".partial";
  job.header = runsHeader(job.spec);
  job.columns = splitCsvLine(job.header.substr(0, job.header.size() - 1)).size();
  job.rows_per_run = job.spec.controllers.size() * job.spec.uavCount();
}

/// Whether the folder's records (if any) are this batch's; says which batch they are of when not.
bool sameBatchRecords(const BatchJob& job) {
  const fs::path hash_file = job.partial / "batch.hash";
  std::error_code ec;
  if (!fs::exists(hash_file, ec)) return true;
  std::string old = readFileText(hash_file);
  while (!old.empty() && (old.back() == '\n' || old.back() == '\r')) old.pop_back();
  if (old == job.spec.hash) return true;
  std::cerr << InputError(hash_file.string(), 1, 1,
                          "the folder " + job.out.string() +
                              " holds finished runs of another batch (hash " + old +
                              ", this batch " + job.spec.hash + "): remove " +
                              job.partial.string() + " or choose another --out")
                   .format()
            << "\n";
  return false;
}

/// The runs of the shard that are finished (recorded, and traced with --traces), by position
/// in shard_ids (a bit each). A run's traces are in .partial/runs/<id>/ (or, in a folder
/// written without that staging, only in runs/<id>/); a run traced in the other format is run again.
std::vector<bool> finishedRuns(const BatchJob& job, std::size_t& todo_count) {
  std::vector<bool> finished(job.shard_ids.size());
  todo_count = 0;
  for (std::size_t k = 0; k < job.shard_ids.size(); ++k) {
    const long id = job.shard_ids[k];
    const bool recorded = !job.record(id).empty();
    const std::string name = std::to_string(id);
    const bool traced = !job.args.traces || job.tracedIn(job.partial / "runs" / name) ||
                        job.tracedIn(job.out / "runs" / name);
    finished[k] = recorded && traced;
    if (!finished[k]) ++todo_count;
  }
  return finished;
}

/// The batch's first line on stderr: its size, the shard, what is left to run and on how many threads.
void announceBatch(const BatchJob& job, std::size_t todo_count, unsigned threads) {
  const BatchSpec& spec = job.spec;
  const Shard& shard = job.shard;
  const long skipped = static_cast<long>(job.shard_ids.size() - todo_count);
  std::cerr << "formation_sim: batch " << spec.name << ": " << spec.totalRuns() << " runs ("
            << spec.gridPoints() << " grid point(s) x " << spec.runs_per_point << "), "
            << spec.controllers.size() << " controller(s) x " << spec.uavCount() << " UAV(s)";
  if (shard.sharded)
    std::cerr << "; shard " << shard.index << "/" << shard.count << " (" << shard.origin
              << "): " << job.shard_ids.size() << " runs";
  if (todo_count == 0)
    std::cerr << "; all finished already\n";
  else
    std::cerr << "; " << todo_count << " to run on " << threads << " thread(s)\n";
  if (skipped > 0)
    std::cerr << "formation_sim: skipped " << skipped << " finished runs (records in "
              << job.partial.string() << ")\n";
}

/// What the worker threads share: the next run to take, the count done, the first error.
struct WorkerPool {
  std::atomic<std::size_t> next{0};
  std::atomic<long> done{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::condition_variable cv;
  unsigned finished = 0;
  std::string error;
  int error_status = exit_other;

  void fail(const std::string& what, int status = exit_other) {
    std::lock_guard<std::mutex> lock(mutex);
    if (error.empty()) {
      error = what;
      error_status = status;
    }
    failed = true;
  }
};

/// One run: built, flown (its traces streamed into .partial/runs/<id>/ with --traces, swapped
/// in as a set), its rows recorded atomically.
void runOne(const BatchJob& job, RunBuilder& builder, long id) {
  const RunInstance run = builder.build(id);
  RunOptions options;
  options.keep_traces = false;
  options.threads = 1;
  std::vector<UavRun> results;
  if (job.args.traces) {
    OutputSet run_set(job.partial / "runs" / std::to_string(id));
    results = runIntoOutputs(run_set, run.scenario, options, false, job.args.format);
    run_set.commit();
  } else {
    results = runScenario(run.scenario, options);
  }
  writeFileAtomically(job.recordOf(id), runRows(job.spec, run, results));
}

/// A worker thread: takes the unfinished runs in turn until none is left, a signal came or a
/// run failed. Nothing reaches the thread's edge (std::terminate): the first error is kept.
void batchWorker(const BatchJob& job, const std::vector<bool>& finished_runs, WorkerPool& pool) {
  try {
    RunBuilder builder(job.spec);
    for (;;) {
      if (g_signal || pool.failed) break;
      const std::size_t j = pool.next.fetch_add(1);
      if (j >= job.shard_ids.size()) break;
      if (finished_runs[j]) continue;  // recorded (and traced) already
      runOne(job, builder, job.shard_ids[j]);
      ++pool.done;
      pool.cv.notify_one();
    }
  } catch (const InputError& e) {
    pool.fail(e.format(), exit_input);
  } catch (const std::bad_alloc&) {
    pool.fail("formation_sim: error: out of memory");
  } catch (const std::exception& e) {
    pool.fail("formation_sim: error: " + printable(shortened(e.what(), 360)));
  } catch (...) {
    pool.fail("formation_sim: error: an unknown exception in a worker thread");
  }
  std::lock_guard<std::mutex> lock(pool.mutex);
  ++pool.finished;
  pool.cv.notify_one();
}

/// Runs the unfinished runs on `threads` threads, the progress on stderr. Returns exit_ok when
/// all ran; else the first error's status (said on stderr). A signal keeps the records, says so
/// and ends the process by that signal (`set`'s staging folder removed first).
int runPending(const BatchJob& job, const std::vector<bool>& finished_runs, std::size_t todo_count,
               unsigned threads, std::optional<OutputSet>& set) {
  StopSignals stop_signals;
  WorkerPool pool;
  Progress progress(static_cast<long>(todo_count), job.args.quiet);
  std::vector<std::thread> workers;
  for (unsigned k = 0; k < threads; ++k)
    workers.emplace_back([&] { batchWorker(job, finished_runs, pool); });
  {
    std::unique_lock<std::mutex> lock(pool.mutex);
    while (pool.finished < threads) {
      pool.cv.wait_for(lock, std::chrono::milliseconds(200));
      progress.update(pool.done, false);
    }
  }
  for (auto& th : workers) th.join();
  progress.update(pool.done, true);
  if (!pool.error.empty()) {
    std::cerr << pool.error << "\n";
    return pool.error_status;
  }
  if (g_signal) {
    const int sig = g_signal;
    std::cerr << "formation_sim: interrupted (signal " << sig << ") after " << pool.done << " of "
              << todo_count << " runs; their records are kept in " << job.partial.string()
              << ": run the same command again to resume\n";
    set.reset();  // its staging folder goes (raise() ends the process without destructors)
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return exit_other;
  }
  return exit_ok;
}

/// The rows of every run of the shard, from the records in run-id order.
std::vector<RunRow> recordedRows(const BatchJob& job) {
  std::vector<RunRow> rows;
  for (long id : job.shard_ids) {
    std::vector<RunRow> r = job.record(id);
    if (r.empty())
      throw std::runtime_error("the record of run " + std::to_string(id) +
                               " is missing or damaged");
    for (auto& x : r) rows.push_back(std::move(x));
  }
  return rows;
}

/// With --traces, every run's folder staged as hard links (the user's entries in runs/ and
/// runs/<id>/ too).
void stageTraces(const BatchJob& job, const fs::path& staging) {
  std::error_code ec;
  const fs::path staged_runs = staging / "runs";
  for (long id : job.shard_ids) {
    const std::string name = std::to_string(id);
    const fs::path work = job.partial / "runs" / name, published = job.out / "runs" / name;
    linkTree(job.tracedIn(work) ? work : published, staged_runs / name);
    if (fs::is_directory(published, ec)) linkTree(published, staged_runs / name, outputFileNames());
  }
  if (fs::is_directory(job.out / "runs", ec)) linkTree(job.out / "runs", staged_runs);
}

/// What shard.yaml records of the job.
ShardInfo shardInfoOf(const BatchJob& job) {
  ShardInfo info;
  info.batch = job.args.input;
  info.name = job.spec.name;
  info.hash = job.spec.hash;
  info.shard = job.shard.index;
  info.shards = job.shard.count;
  info.total_runs = job.spec.totalRuns();
  info.runs_per_point = job.spec.runs_per_point;
  info.uavs = static_cast<long>(job.spec.uavCount());
  for (const auto& a : job.spec.grid) info.grid_keys.push_back(a.key);
  info.controllers = job.spec.controllers;
  info.run_ids = job.shard_ids;
  return info;
}

/// The table of the aggregate (a whole batch), the count of diverged (run, UAV) pairs and the
/// files written, on stdout.
void printBatchDone(const BatchJob& job, const std::vector<RunRow>& rows,
                    const std::string& aggregate) {
  const bool whole = job.shard.count == 1;
  long diverged = 0;
  const std::size_t c_div = job.columns - 2;  // diverged_at, before min_separation (runsHeader)
  for (const auto& r : rows)
    if (!r.fields[c_div].empty()) ++diverged;
  if (whole) printAggregate(std::cout, aggregate);
  if (diverged)
    std::cout << diverged << " of " << rows.size()
              << " (run, UAV) pairs diverged (counted in divergence_rate)\n";
  std::cout << "wrote " << (job.out / "runs.csv").string();
  if (whole) std::cout << ", " << (job.out / "aggregate.csv").string();
  if (job.shard.sharded) std::cout << ", " << (job.out / "shard.yaml").string();
  if (job.args.traces) std::cout << ", " << (job.out / "runs").string() << "/<run_id>/";
  std::cout << "\n";
}

/// Runs what is left of the loaded batch into its folder and writes the folder's set. One batch
/// at a time in a folder: the set is swapped in at the end, which would take a second batch's
/// .partial/ away from under it. The second waits, then finds the runs done.
int runBatchJob(const BatchJob& job) {
  FileLock writer;
  lockOutputFolder(job.out, writer, [&](const fs::path& lock) {
    std::cerr << "formation_sim: another batch is writing into " << printable(job.out.string())
              << " (it holds " << printable(lock.string()) << "): waiting for it to finish\n";
  });
  if (!sameBatchRecords(job)) return exit_input;  // another batch's records are not touched
  // The output set, prepared before any run: a bad or unwritable --out is reported now, and
  // what a killed writer left beside the folder is cleaned up.
  const std::vector<std::string> names = batchSetNames(job.args.traces);
  std::optional<OutputSet> set;
  set.emplace(job.out, names);
  std::error_code ec;
  fs::create_directories(job.partial, ec);
  if (ec)
    throw std::runtime_error("cannot create the output folder " + job.partial.string() + ": " +
                             ec.message());
  const fs::path hash_file = job.partial / "batch.hash";
  if (!fs::exists(hash_file)) writeFileAtomically(hash_file, job.spec.hash + "\n");

  std::size_t todo_count = 0;
  const std::vector<bool> finished_runs =
      finishedRuns(job, todo_count);  // finished runs are skipped
  const unsigned threads = static_cast<unsigned>(std::max<std::size_t>(
      1, std::min<std::size_t>(job.args.jobs ? job.args.jobs : availableCpus(), todo_count)));
  if (!job.args.quiet) announceBatch(job, todo_count, threads);
  if (todo_count > 0)
    if (const int status = runPending(job, finished_runs, todo_count, threads, set);
        status != exit_ok)
      return status;

  // The new set, staged beside the folder: the traces, the records and the rest of the folder
  // as hard links, then the files.
  const std::vector<RunRow> rows = recordedRows(job);
  if (job.args.traces) stageTraces(job, set->staging());
  stageKept(job.out, set->staging(), names);
  std::string aggregate;
  set->write("runs.csv", runsCsv(job.header, rows));
  if (job.shard.count == 1) {
    BatchLayout layout;
    layout.grid_columns = job.spec.grid.size();
    layout.controllers = job.spec.controllers;
    layout.runs_per_point = job.spec.runs_per_point;
    layout.total_runs = job.spec.totalRuns();
    aggregate = aggregateCsv(job.header, rows, layout);
    set->write("aggregate.csv", aggregate);
  }
  if (job.shard.sharded) set->write("shard.yaml", shardYaml(shardInfoOf(job)));
  set->commit();
  if (!job.args.quiet) printBatchDone(job, rows, aggregate);
  return exit_ok;
}

}  // namespace

int runBatchCommand(const std::vector<std::string>& args) {
  BatchJob job;
  if (const int status = readArguments([&] { return parseBatchArguments(args, job.args); });
      status >= 0)
    return status;
  try {
    loadBatchJob(job);
  } catch (const InputError& e) {
    std::cerr << e.format() << "\n";
    return exit_input;
  } catch (const UsageError& e) {
    std::cerr << "formation_sim: error: " << printable(e.message) << "\n";
    return exit_input;
  }
  placeBatchJob(job);
  try {
    return runBatchJob(job);
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.what(), 360)) << "\n";
    return exit_other;
  }
}

}  // namespace formation::sim
