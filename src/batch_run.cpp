// `formation_sim batch` and `formation_sim merge`: the parallel runner with per-run completion
// records (resume), progress on stderr, sharding (--shard, Slurm arrays) and merging.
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
// any point leaves the complete old set or the complete new one. The merge's runs.csv and
// aggregate.csv are a set in the same way, the shard folders beside them linked over.
#include <sched.h>
#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <limits>
#include <charconv>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "batch.hpp"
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
  struct sigaction old_int_ {}, old_term_ {};
};

unsigned availableCpus() {
#ifdef CPU_COUNT
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return static_cast<unsigned>(n);
  }
#endif
  return std::max(1u, std::thread::hardware_concurrency());
}

/// The run ids of a shard, computed rather than listed (a batch of 1e7 runs would otherwise
/// hold an 80 MB list before its first run): first, first + step, ... below total.
class RunIds {
 public:
  RunIds() = default;
  RunIds(long first, long step, long total)
      : first_(first), step_(step), size_(first < total ? static_cast<std::size_t>((total - first + step - 1) / step) : 0) {}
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
  const std::string expected = "expected I/N with integers 1 <= I <= N <= " + std::to_string(kMaxShards);
  const std::size_t slash = text.find('/');
  long i = 0, n = 0;
  // A usage error (`formation_sim: error: --shard: ...`), as every bad option value.
  const std::string got = ", got '" + shortened(text, 60) + "'";
  if (slash == std::string::npos || !parseLong(text.substr(0, slash), i) || !parseLong(text.substr(slash + 1), n))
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
        throw InputError(name, 1, 1, std::string(name) + ": not set although SLURM_ARRAY_TASK_ID is; give --shard I/N");
      return fallback;
    }
    long x = 0;
    if (!parseLong(v, x)) throw InputError(name, 1, 1, std::string(name) + ": expected an integer, got '" + v + "'");
    return x;
  };
  const long id = get("SLURM_ARRAY_TASK_ID", 0, true), count = get("SLURM_ARRAY_TASK_COUNT", 0, true);
  const long max = get("SLURM_ARRAY_TASK_MAX", 0, true);
  const long min = get("SLURM_ARRAY_TASK_MIN", 0, false), step = get("SLURM_ARRAY_TASK_STEP", 1, false);
  const std::string origin = "SLURM_ARRAY_TASK_ID=" + std::to_string(id) + " (MIN " + std::to_string(min) + ", MAX " +
                             std::to_string(max) + ", STEP " + std::to_string(step) + ", COUNT " + std::to_string(count) + ")";
  const std::string advice = ": use a plain range such as --array=1-N (resubmit the whole range), or pass --shard I/N";
  const std::string unmapped = origin + " does not map onto a shard I/N" + advice;
  // Slurm's array indices are >= 0: with 0 <= MIN <= ID, ID - MIN cannot overflow.
  if (count < 1 || count > kMaxShards || step < 1 || step > kMaxShards || min < 0)
    throw InputError("SLURM_ARRAY_TASK_ID", 1, 1, unmapped);
  // Evenly spaced, checked first so that every task of a gapped array gives this same error:
  // the last id is MIN + (COUNT - 1) * STEP (the span is at most kMaxShards^2).
  const long span = (count - 1) * step;
  const bool fits = min <= std::numeric_limits<long>::max() - span;
  if (!fits || max != min + span)
    throw InputError("SLURM_ARRAY_TASK_MAX", 1, 1,
                     origin + ": the array is not one evenly spaced range (MAX is not MIN + (COUNT - 1) * STEP = " +
                         (fits ? std::to_string(min + span) : std::string("out of range")) +
                         "), so its tasks do not map onto shards" + advice);
  if (id < min || (id - min) % step != 0 || (id - min) / step >= count) throw InputError("SLURM_ARRAY_TASK_ID", 1, 1, unmapped);
  return Shard{(id - min) / step + 1, count, true, origin};
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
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
      if (filled < width) bar += '>' + std::string(static_cast<std::size_t>(width - filled - 1), ' ');
      std::snprintf(line, sizeof line, "\r[%s] %ld/%ld  %.1f runs/s  %s left\033[K", bar.c_str(), done, total_, rate,
                    clock(left).c_str());
      std::cerr << line;
      if (last) std::cerr << "\n";
      std::cerr.flush();
      return;
    }
    const long decile = 10 * done / total_;
    const bool due = decile > last_decile_ || std::chrono::duration<double>(now - last_line_).count() >= 10.0;
    if (!(due && done > last_done_) && !(last && done != last_done_)) return;
    std::snprintf(line, sizeof line, "formation_sim: batch: %ld/%ld runs (%ld%%), %.1f runs/s, %s left\n", done, total_,
                  100 * done / total_, rate, clock(left).c_str());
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

/// What a shard folder records in shard.yaml.
struct ShardInfo {
  std::string batch, name, hash;
  long shard = 1, shards = 1, total_runs = 0, runs_per_point = 1, uavs = 0;
  std::vector<std::string> grid_keys, controllers;
  std::vector<long> run_ids;
};

std::string shardYaml(const ShardInfo& s) {
  std::ostringstream o;
  o << "# A shard of a formation_sim batch. Combine the shard folders into the single-machine outputs\n"
       "# (runs.csv, aggregate.csv) with: formation_sim merge SHARD_DIR... --out DIR\n";
  o << "batch: " << yamlQuoted(s.batch) << "\n";
  o << "name: " << s.name << "\n";
  o << "batch_hash: " << yamlQuoted(s.hash) << "   # FNV-1a 64 of the batch file and the base scenario file\n";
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

std::string fileOf(const fs::path& p) { return p.string(); }

/// Reads and checks a shard.yaml (InputError at its positions).
/// Checks a shard.yaml's text (`file` names it in messages); the integers go through the one
/// checked reader (YamlReader::checkedInteger64).
ShardInfo readShardYamlText(const std::string& text, const std::string& file) {
  // Within the same limits as every input file (depth, aliases, documents).
  const YAML::Node loaded = parseYamlDocument(text, file, "a shard.yaml");
  const YAML::Node& root = loaded;
  const YamlReader reader(file, "the shard.yaml");
  auto fail = [&](const YAML::Node& n, const std::string& what) -> void {
    const YAML::Mark m = n.IsDefined() ? n.Mark() : YAML::Mark::null_mark();
    throw InputError(file, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1, what);
  };
  if (!root.IsMap()) fail(root, "expected a shard.yaml mapping");
  static const std::vector<std::string> keys = {"batch",    "name",      "batch_hash", "shard",     "shards",  "total_runs",
                                                "runs_per_point", "grid_keys", "controllers", "uavs", "runs_done", "run_ids"};
  for (auto it = root.begin(); it != root.end(); ++it)
    if (!it->first.IsScalar() || std::find(keys.begin(), keys.end(), it->first.Scalar()) == keys.end())
      fail(it->first, "unknown key in shard.yaml");
  auto need = [&](const char* k) {
    const YAML::Node n = root[k];
    if (!n) fail(root, std::string("missing key '") + k + "'");
    return n;
  };
  auto integer = [&](const char* k, long min) {
    return reader.checkedInteger<long>(need(k), k, min, static_cast<std::uint64_t>(std::numeric_limits<long>::max()));
  };
  auto words = [&](const char* k) {
    const YAML::Node n = need(k);
    if (!n.IsSequence()) fail(n, std::string(k) + ": expected a list");
    std::vector<std::string> v;
    for (const auto& x : n) {
      if (!x.IsScalar()) fail(x, std::string(k) + ": expected words");
      v.push_back(x.Scalar());
    }
    return v;
  };
  ShardInfo s;
  for (const char* k : {"batch", "name", "batch_hash"})
    if (!need(k).IsScalar()) fail(need(k), std::string(k) + ": expected a string");
  s.batch = root["batch"].Scalar();
  s.name = root["name"].Scalar();
  s.hash = root["batch_hash"].Scalar();
  s.shard = integer("shard", 1);
  s.shards = integer("shards", 1);
  if (s.shard > s.shards) fail(root["shard"], "shard: above shards");
  s.total_runs = integer("total_runs", 1);
  s.runs_per_point = integer("runs_per_point", 1);
  s.uavs = integer("uavs", 1);
  s.grid_keys = words("grid_keys");
  s.controllers = words("controllers");
  const YAML::Node ids = need("run_ids");
  if (!ids.IsSequence()) fail(ids, "run_ids: expected a list");
  for (const auto& x : ids) {
    const long v = reader.checkedInteger<long>(x, "run_ids", 0, static_cast<std::uint64_t>(s.total_runs - 1));
    if (v % s.shards != s.shard - 1) fail(x, "run_ids: run id not in this shard");
    s.run_ids.push_back(v);
  }
  if (integer("runs_done", 0) != static_cast<long>(s.run_ids.size())) fail(root["runs_done"], "runs_done: disagrees with run_ids");
  return s;
}

ShardInfo readShardYaml(const fs::path& path) {
  const std::string file = fileOf(path);
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError(file, 1, 1, "not a batch shard folder: no shard.yaml (run 'formation_sim batch ... --shard I/N' into it)");
  // Within the same limits as every input file (size, regular file).
  return readShardYamlText(readInputFile(file, "shard file", [&](const std::string& m) { throw InputError(file, 1, 1, m); }),
                           file);
}

/// The characters before each field of a CSV line (as splitCsvLine splits it), for columns in messages.
std::vector<std::size_t> fieldStarts(const std::string& line) {
  std::vector<std::size_t> starts = {0};
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') quoted = !quoted;
    if (line[i] == ',' && !quoted) starts.push_back(i + 1);
  }
  return starts;
}

/// A shard's runs.csv (`text`, the header first), checked against its shard.yaml: the header
/// (grid keys, the metric columns), the rows of exactly the runs shard.yaml lists, each run's
/// rows in controller and UAV order, and every field: the controller and UAV expected there,
/// draws finite, each metric empty or a finite number >= 0. InputError at the row (line) and
/// the field's column.
std::pair<std::string, std::vector<RunRow>> readShardRunsText(const std::string& text, const std::string& file,
                                                              const ShardInfo& s) {
  const std::size_t nl = text.find('\n');
  if (nl == std::string::npos) throw InputError(file, 1, 1, "no header line");
  const std::string header = text.substr(0, nl + 1);
  const std::vector<std::string> names = splitCsvLine(header.substr(0, nl));
  static const std::vector<std::string> tail = {"controller", "uav", "rmse", "rmse_settled", "max_settled",
                                                "dhat_rmse_settled", "diverged_at", "min_separation"};
  bool header_ok = names.size() >= 1 + s.grid_keys.size() + tail.size() && names[0] == "run_id";
  for (std::size_t k = 0; header_ok && k < s.grid_keys.size(); ++k) header_ok = names[1 + k] == s.grid_keys[k];
  for (std::size_t k = 0; header_ok && k < tail.size(); ++k) header_ok = names[names.size() - tail.size() + k] == tail[k];
  if (!header_ok)
    throw InputError(file, 1, 1, "the header is not a batch's runs.csv header for the grid keys of shard.yaml "
                                 "(run_id, the grid keys, the draws, controller, uav, rmse, ...)");
  std::vector<RunRow> rows;
  try {
    rows = parseRunRows(text.substr(nl + 1), names.size(), file);
  } catch (const std::runtime_error& e) {
    throw InputError(file, 1, 1, e.what());
  }
  // The rows must be exactly the runs shard.yaml lists, each whole.
  const std::size_t per_run = s.controllers.size() * static_cast<std::size_t>(s.uavs);
  std::vector<long> ids;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (k % per_run == 0) ids.push_back(rows[k].run_id);
    else if (rows[k].run_id != rows[k - 1].run_id)
      throw InputError(file, static_cast<int>(k + 2), 1, "run " + std::to_string(rows[k - 1].run_id) + " has too few rows");
  if (rows.size() % per_run != 0 || ids != s.run_ids)
    throw InputError(file, 1, 1, "the rows do not match the run ids of shard.yaml (an unfinished or edited shard?)");
  // Every field.
  const std::size_t c_controller = names.size() - tail.size(), first_draw = 1 + s.grid_keys.size();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const RunRow& row = rows[k];
    const int line = static_cast<int>(k + 2);
    const std::vector<std::size_t> starts = fieldStarts(row.line);
    auto bad = [&](std::size_t c, const std::string& what) {
      throw InputError(file, line, static_cast<int>(starts[c] + 1),
                       "row of run " + std::to_string(row.run_id) + ", column '" + names[c] + "': expected " + what +
                           ", got '" + YamlReader::shortText(row.fields[c]) + "'");
    };
    auto number = [&](std::size_t c, bool empty_ok, bool nonnegative) {
      const std::string& f = row.fields[c];
      if (f.empty() && empty_ok) return;
      double v = 0;
      auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size() || !std::isfinite(v) || (nonnegative && v < 0))
        bad(c, std::string(nonnegative ? "a number >= 0" : "a finite number") + (empty_ok ? " or nothing" : ""));
    };
    const std::size_t within = k % per_run;
    const std::string& controller = s.controllers[within / static_cast<std::size_t>(s.uavs)];
    if (row.fields[c_controller] != controller) bad(c_controller, "the controller '" + controller + "' (shard.yaml's order)");
    const std::string uav = std::to_string(within % static_cast<std::size_t>(s.uavs) + 1);
    if (row.fields[c_controller + 1] != uav) bad(c_controller + 1, "UAV " + uav);
    for (std::size_t c = first_draw; c < c_controller; ++c) number(c, false, false);  // the draws, wind_scale
    for (std::size_t c = c_controller + 2; c < names.size(); ++c) number(c, true, true);  // the metrics
    if (within > 0)  // a run's grid values and draws are the same on each of its rows
      for (std::size_t c = 1; c < c_controller; ++c)
        if (row.fields[c] != rows[k - 1].fields[c]) bad(c, "the value of the run's first row, '" + rows[k - 1].fields[c] + "'");
  }
  return {header, std::move(rows)};
}

/// Rows of a finished run's record, or empty when it is missing or not whole.
std::vector<RunRow> readRecord(const fs::path& p, long run_id, std::size_t columns, std::size_t rows_per_run) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return {};
  try {
    std::vector<RunRow> rows = parseRunRows(readText(p), columns, p.string());
    if (rows.size() != rows_per_run) return {};
    for (const auto& r : rows)
      if (r.run_id != run_id) return {};
    return rows;
  } catch (const std::exception&) {
    return {};
  }
}

std::string runsCsv(const std::string& header, const std::vector<RunRow>& rows) {
  std::string o = header;
  for (const auto& r : rows) {
    o += r.line;
    o += '\n';
  }
  return o;
}

/// The aggregate as a terminal table (numbers to 4 significant digits).
void printAggregate(std::ostream& out, const std::string& aggregate) {
  std::istringstream in(aggregate);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = splitCsvLine(line);
  const std::size_t first_stat = static_cast<std::size_t>(std::find(names.begin(), names.end(), "controller") - names.begin());
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> head(names.begin(), names.begin() + static_cast<long>(first_stat));
  for (const char* h : {"controller", "runs", "mean[m]", "std[m]", "median[m]", "p95[m]", "max[m]", "diverged"}) head.push_back(h);
  table.push_back(head);
  auto g4 = [](const std::string& f) {
    if (f.empty()) return std::string("-");
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", std::strtod(f.c_str(), nullptr));
    return std::string(b);
  };
  while (std::getline(in, line)) {
    std::vector<std::string> f = splitCsvLine(line);
    for (auto& x : f)  // unquote for display
      if (x.size() >= 2 && x.front() == '"' && x.back() == '"') {
        std::string u;
        for (std::size_t k = 1; k + 1 < x.size(); ++k)
          if (!(x[k] == '"' && x[k + 1] == '"')) u += x[k];
        x = u;
      }
    std::vector<std::string> row(f.begin(), f.begin() + static_cast<long>(first_stat));
    const std::size_t c = first_stat;
    row.push_back(f[c]);
    row.push_back(f[c + 1]);
    for (std::size_t k = c + 4; k <= c + 8; ++k) row.push_back(g4(f[k]));
    char pct[32];
    std::snprintf(pct, sizeof pct, "%.1f%%", 100 * std::strtod(f[c + 9].c_str(), nullptr));
    row.push_back(pct);
    table.push_back(row);
  }
  std::vector<std::size_t> width(head.size(), 0);
  for (const auto& r : table)
    for (std::size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size());
  for (const auto& r : table) {
    std::string l;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const std::string pad(width[k] - r[k].size(), ' ');
      l += (k ? "  " : "") + (k < first_stat + 1 ? r[k] + pad : pad + r[k]);
    }
    out << l << "\n";
  }
}

void printBatchHelp(std::ostream& out) {
  out << "usage: formation_sim batch BATCH.yaml [--out DIR] [--jobs N] [--shard I/N] [--traces [--format csv|npy]]\n"
         "                           [--quiet] [--max-steps N]\n"
         "\n"
         "Runs every run of the batch (grid points x Monte Carlo draws) with every listed controller\n"
         "and writes runs.csv and aggregate.csv into DIR (default results/<batch name>/;\n"
         "a shard: runs.csv and shard.yaml, default results/<batch name>/shard-I-of-N/).\n"
         "A batch run again into the same folder skips the runs it has finished (DIR/.partial/).\n"
         "\n"
         "options:\n"
         "  --out DIR      output folder\n"
         "  --jobs N       runs in parallel on N threads (default: the CPUs this process may use)\n"
         "  --shard I/N    run only the run ids with run_id % N == I - 1 (1 <= I <= N); without it,\n"
         "                 a Slurm array task takes I/N from SLURM_ARRAY_TASK_{ID,MIN,STEP,COUNT}\n"
         "  --traces       also write each run's traces into DIR/runs/<run_id>/\n"
         "  --format F     the traces' format with --traces: csv (default) or npy (as formation_sim --format)\n"
         "  --quiet        no progress on stderr, no table on stdout\n"
         "  --max-steps N  refuse batches of more than N position-loop steps in all (default 1e10)\n"
         "\n"
         "exit status: 0 done (diverged runs are results: see divergence_rate), 2 bad input,\n"
         "1 anything else. SIGINT/SIGTERM: the running runs finish and are kept, then it stops.\n";
}

void printMergeHelp(std::ostream& out) {
  out << "usage: formation_sim merge SHARD_DIR... [--out DIR] [--quiet]\n"
         "\n"
         "Combines the shard folders of one batch (every shard 1..N exactly once) into runs.csv and\n"
         "aggregate.csv in DIR (default: the folder that holds the first shard folder), the same\n"
         "bytes as a single-machine run.\n";
}

/// The entries of a batch's output folder that one batch run replaces together.
std::vector<std::string> batchSetNames(bool traces) {
  std::vector<std::string> names = {"runs.csv", "aggregate.csv", "shard.yaml"};
  if (traces) names.push_back("runs");
  return names;
}

void linkTree(const fs::path& from, const fs::path& to, const std::vector<std::string>& skip = {}, bool hidden = false);

/// A hard link `to` of the file `from` (a copy where the file system has none); a folder is
/// linked entry by entry (linkTree with `hidden`), a symbolic link copied as a link.
void linkPath(const fs::path& from, const fs::path& to, bool hidden) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(from, ec);
  if (fs::is_directory(st)) {
    linkTree(from, to, {}, hidden);
  } else if (fs::is_symlink(st)) {
    fs::copy_symlink(from, to);
  } else if (::link(from.c_str(), to.c_str()) != 0) {
    if (errno != EXDEV && errno != EPERM && errno != EMLINK && errno != ENOTSUP && errno != EOPNOTSUPP)
      throw std::runtime_error("cannot link " + from.string() + " to " + to.string() + ": " + std::strerror(errno));
    fs::copy_file(from, to);
  }
}

/// Hard links of the entries of the folder `from` into `to` (created), folders recursively.
/// Left out: the entries in `skip`, those `to` has already, and those named with a leading '.'
/// (temporaries) unless `hidden`.
void linkTree(const fs::path& from, const fs::path& to, const std::vector<std::string>& skip, bool hidden) {
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec) throw std::runtime_error("cannot create " + to.string() + ": " + ec.message());
  fs::directory_iterator it(from, ec);
  for (const fs::directory_iterator end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || (name[0] == '.' && !hidden) || std::find(skip.begin(), skip.end(), name) != skip.end()) continue;
    std::error_code e2;
    if (fs::exists(fs::symlink_status(to / name, e2))) continue;
    linkPath(it->path(), to / name, hidden);
  }
  if (ec) throw std::runtime_error("cannot read the folder " + from.string() + ": " + ec.message());
}

/// Stages in `staging`, as hard links, the entries of the batch or merge folder `dir` that are
/// not the set's (`names`): `.partial` (the records and run folders, without temporaries) and
/// the rest whole (a figures/ folder, the shard folders a merge reads). The folder so never
/// lacks them, at any instant of the swap (OutputSet would move them in after it).
void stageKept(const fs::path& dir, const fs::path& staging, const std::vector<std::string>& names) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  fs::directory_iterator it(dir, ec);
  for (const fs::directory_iterator end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    std::error_code e2;
    if (fs::exists(fs::symlink_status(staging / name, e2))) continue;
    if (name == ".partial") linkTree(it->path(), staging / name);
    else linkPath(it->path(), staging / name, true);
  }
  if (ec) throw std::runtime_error("cannot read the folder " + dir.string() + ": " + ec.message());
}

}  // namespace

// ---- batch --------------------------------------------------------------------------------

int runBatchCommand(const std::vector<std::string>& args) {
  std::string batch_path, out_arg;
  bool quiet = false, traces = false, have_format = false;
  TraceFormat format = TraceFormat::csv;
  unsigned jobs = 0;
  long long max_steps = ResourceBudget{}.max_steps;
  std::optional<std::string> shard_text;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&](const char* opt) -> std::string {
        if (i + 1 >= args.size()) throw UsageError{std::string(opt) + " needs a value"};
        return args[++i];
      };
      if (a == "--help" || a == "-h") {
        printBatchHelp(std::cout);
        return exit_ok;
      } else if (a == "--out") {
        out_arg = value("--out");
        if (out_arg.empty()) throw UsageError{"--out: expected a folder"};
      } else if (a == "--jobs" || a == "-j") {
        jobs = parseThreadCount("--jobs", value("--jobs"));
      } else if (a == "--shard") {
        shard_text = value("--shard");
      } else if (a == "--max-steps") {
        const std::string v = value("--max-steps");
        long n = 0;
        if (!parseLong(v, n) || n < 1) throw UsageError{"--max-steps: expected an integer >= 1, got '" + v + "'"};
        max_steps = n;
      } else if (a == "--traces") {
        traces = true;
      } else if (a == "--format") {
        format = parseFormatOption(value("--format"));
        have_format = true;
      } else if (a == "--quiet" || a == "-q") {
        quiet = true;
      } else if (!a.empty() && a[0] == '-') {
        throw UsageError{"batch: unknown option '" + a + "' (see formation_sim batch --help)"};
      } else if (batch_path.empty()) {
        batch_path = a;
      } else {
        throw UsageError{"batch: more than one batch file given ('" + batch_path + "', '" + a + "')"};
      }
    }
    if (batch_path.empty()) throw UsageError{"batch: no batch file given (see formation_sim batch --help)"};
    if (have_format && !traces) throw UsageError{"batch: --format is the format of the traces: give --traces too"};
  } catch (const UsageError& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.message, 360)) << "\n";
    return exit_input;
  }

  BatchSpec spec;
  Shard shard;
  RunIds shard_ids;
  try {
    if (shard_text) {
      shard = parseShard(*shard_text);
    } else if (auto s = shardFromSlurm()) {
      shard = *s;
    }
    std::vector<Warning> warnings;
    spec = loadBatch(batch_path, warnings);
    for (const auto& w : warnings) std::cerr << w.format() << "\n";
    checkBatchBudget(spec, max_steps);  // before any run is checked
    shard_ids = RunIds(shard.index - 1, shard.count, spec.totalRuns());
    // Every run with key draws, a wind scale or a jitter is built and checked before anything
    // runs or is written (its draws within what the scenario accepts); a check that takes more
    // than 2 s says so on stderr, every 10 s.
    const auto start = std::chrono::steady_clock::now();
    auto last = start;
    bool said = false;
    checkDrawnRuns(spec, shard.index - 1, shard.count, [&](std::size_t k) {
      if (quiet || (k & 255) != 0) return;
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - start).count() < 2 || (said && std::chrono::duration<double>(now - last).count() < 10))
        return;
      std::cerr << "formation_sim: batch: checked the draws of " << k << " of " << shard_ids.size() << " runs\n";
      said = true;
      last = now;
    });
  } catch (const InputError& e) {
    std::cerr << e.format() << "\n";
    return exit_input;
  } catch (const UsageError& e) {
    std::cerr << "formation_sim: error: " << printable(e.message) << "\n";
    return exit_input;
  }

  const fs::path out = !out_arg.empty() ? fs::path(out_arg)
                       : shard.sharded ? fs::path("results") / spec.name /
                                             ("shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count))
                                       : fs::path("results") / spec.name;
  const fs::path partial = out / ".partial";
  const std::string header = runsHeader(spec);
  const std::size_t columns = splitCsvLine(header.substr(0, header.size() - 1)).size();
  const std::size_t rows_per_run = spec.controllers.size() * spec.uavCount();

  try {
    // One batch at a time in a folder: the set is swapped in at the end, which would take a
    // second batch's .partial/ away from under it. The second waits, then finds the runs done.
    FileLock writer;
    lockOutputFolder(out, writer, [&](const fs::path& lock) {
      std::cerr << "formation_sim: another batch is writing into " << printable(out.string()) << " (it holds "
                << printable(lock.string()) << "): waiting for it to finish\n";
    });
    // A folder that holds another batch's records is not touched.
    const fs::path hash_file = partial / "batch.hash";
    std::error_code ec;
    if (fs::exists(hash_file, ec)) {
      std::string old = readText(hash_file);
      while (!old.empty() && (old.back() == '\n' || old.back() == '\r')) old.pop_back();
      if (old != spec.hash) {
        std::cerr << InputError(hash_file.string(), 1, 1,
                                "the folder " + out.string() + " holds finished runs of another batch (hash " + old +
                                    ", this batch " + spec.hash + "): remove " + partial.string() +
                                    " or choose another --out")
                         .format()
                  << "\n";
        return exit_input;
      }
    }
    // The output set, prepared before any run: a bad or unwritable --out is reported now, and
    // what a killed writer left beside the folder is cleaned up.
    const std::vector<std::string> names = batchSetNames(traces);
    std::optional<OutputSet> set;
    set.emplace(out, names);
    fs::create_directories(partial, ec);
    if (ec) throw std::runtime_error("cannot create the output folder " + partial.string() + ": " + ec.message());
    if (!fs::exists(hash_file)) writeFileAtomically(hash_file, spec.hash + "\n");

    // Finished runs are skipped. A run's traces are in .partial/runs/<id>/ (or, written by an
    // earlier version, only in runs/<id>/); a run traced in the other format is run again.
    auto traced_in = [&](const fs::path& run_dir) {
      return fs::exists(run_dir / "summary.csv", ec) && fs::exists(run_dir / traceFileNames(format)[2], ec);
    };
    std::vector<bool> finished_runs(shard_ids.size());  // by position in shard_ids (a bit each)
    std::size_t todo_count = 0;
    for (std::size_t k = 0; k < shard_ids.size(); ++k) {
      const long id = shard_ids[k];
      const bool recorded = !readRecord(partial / (std::to_string(id) + ".csv"), id, columns, rows_per_run).empty();
      const std::string name = std::to_string(id);
      const bool traced = !traces || traced_in(partial / "runs" / name) || traced_in(out / "runs" / name);
      finished_runs[k] = recorded && traced;
      if (!finished_runs[k]) ++todo_count;
    }
    const long skipped = static_cast<long>(shard_ids.size() - todo_count);
    const unsigned threads =
        static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(jobs ? jobs : availableCpus(), todo_count)));
    if (!quiet) {
      std::cerr << "formation_sim: batch " << spec.name << ": " << spec.totalRuns() << " runs (" << spec.gridPoints()
                << " grid point(s) x " << spec.runs_per_point << "), " << spec.controllers.size() << " controller(s) x "
                << spec.uavCount() << " UAV(s)";
      if (shard.sharded) std::cerr << "; shard " << shard.index << "/" << shard.count << " (" << shard.origin << "): " << shard_ids.size() << " runs";
      if (todo_count == 0) std::cerr << "; all finished already\n";
      else std::cerr << "; " << todo_count << " to run on " << threads << " thread(s)\n";
      if (skipped > 0) std::cerr << "formation_sim: skipped " << skipped << " finished runs (records in " << partial.string() << ")\n";
    }

    // The runs.
    if (todo_count > 0) {
      StopSignals stop_signals;
      std::atomic<std::size_t> next{0};
      std::atomic<long> done{0};
      std::atomic<bool> failed{false};
      std::mutex mutex;
      std::condition_variable cv;
      unsigned finished = 0;
      std::string error;
      int error_status = exit_other;
      auto worker = [&] {
        try {
          RunBuilder builder(spec);
          for (;;) {
            if (g_signal || failed) break;
            const std::size_t j = next.fetch_add(1);
            if (j >= shard_ids.size()) break;
            if (finished_runs[j]) continue;  // recorded (and traced) already
            const long id = shard_ids[j];
            const RunInstance run = builder.build(id);
            RunOptions options;
            options.keep_traces = false;
            options.threads = 1;
            std::vector<UavRun> results;
            if (traces) {  // the traces streamed into .partial/runs/<id>/, swapped in as a set
              OutputSet run_set(partial / "runs" / std::to_string(id));
              results = runIntoOutputs(run_set, run.scenario, options, false, format);
              run_set.commit();
            } else {
              results = runScenario(run.scenario, options);
            }
            writeFileAtomically(partial / (std::to_string(id) + ".csv"), runRows(spec, run, results));
            ++done;
            cv.notify_one();
          }
        } catch (const InputError& e) {
          std::lock_guard<std::mutex> lock(mutex);
          if (error.empty()) {
            error = e.format();
            error_status = exit_input;
          }
          failed = true;
        } catch (const std::bad_alloc&) {
          std::lock_guard<std::mutex> lock(mutex);
          if (error.empty()) error = "formation_sim: error: out of memory";
          failed = true;
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          if (error.empty()) error = "formation_sim: error: " + printable(shortened(e.what(), 360));
          failed = true;
        } catch (...) {  // nothing may reach the thread's edge (std::terminate)
          std::lock_guard<std::mutex> lock(mutex);
          if (error.empty()) error = "formation_sim: error: an unknown exception in a worker thread";
          failed = true;
        }
        std::lock_guard<std::mutex> lock(mutex);
        ++finished;
        cv.notify_one();
      };
      Progress progress(static_cast<long>(todo_count), quiet);
      std::vector<std::thread> pool;
      for (unsigned k = 0; k < threads; ++k) pool.emplace_back(worker);
      {
        std::unique_lock<std::mutex> lock(mutex);
        while (finished < threads) {
          cv.wait_for(lock, std::chrono::milliseconds(200));
          progress.update(done, false);
        }
      }
      for (auto& th : pool) th.join();
      progress.update(done, true);
      if (!error.empty()) {
        std::cerr << error << "\n";
        return error_status;
      }
      if (g_signal) {
        const int sig = g_signal;
        std::cerr << "formation_sim: interrupted (signal " << sig << ") after " << done << " of " << todo_count
                  << " runs; their records are kept in " << partial.string()
                  << ": run the same command again to resume\n";
        set.reset();  // its staging folder goes (raise() ends the process without destructors)
        std::signal(sig, SIG_DFL);
        std::raise(sig);
        return exit_other;
      }
    }

    // The final files, assembled from the records in run-id order.
    std::vector<RunRow> rows;
    for (long id : shard_ids) {
      std::vector<RunRow> r = readRecord(partial / (std::to_string(id) + ".csv"), id, columns, rows_per_run);
      if (r.empty()) throw std::runtime_error("the record of run " + std::to_string(id) + " is missing or damaged");
      for (auto& x : r) rows.push_back(std::move(x));
    }
    BatchLayout layout;
    layout.grid_columns = spec.grid.size();
    layout.controllers = spec.controllers;
    layout.runs_per_point = spec.runs_per_point;
    layout.total_runs = spec.totalRuns();
    const bool whole = shard.count == 1;
    // The new set, staged beside the folder: with --traces every run's folder as hard links
    // (the user's entries in runs/ and runs/<id>/ too), the records and the rest of the folder
    // as hard links, then the files.
    if (traces) {
      const fs::path staged_runs = set->staging() / "runs";
      for (long id : shard_ids) {
        const std::string name = std::to_string(id);
        const fs::path work = partial / "runs" / name, published = out / "runs" / name;
        linkTree(traced_in(work) ? work : published, staged_runs / name);
        if (fs::is_directory(published, ec)) linkTree(published, staged_runs / name, outputFileNames());
      }
      if (fs::is_directory(out / "runs", ec)) linkTree(out / "runs", staged_runs);
    }
    stageKept(out, set->staging(), names);
    std::string aggregate;
    set->write("runs.csv", runsCsv(header, rows));
    if (whole) {
      aggregate = aggregateCsv(header, rows, layout);
      set->write("aggregate.csv", aggregate);
    }
    if (shard.sharded) {
      ShardInfo info;
      info.batch = batch_path;
      info.name = spec.name;
      info.hash = spec.hash;
      info.shard = shard.index;
      info.shards = shard.count;
      info.total_runs = spec.totalRuns();
      info.runs_per_point = spec.runs_per_point;
      info.uavs = static_cast<long>(spec.uavCount());
      for (const auto& a : spec.grid) info.grid_keys.push_back(a.key);
      info.controllers = spec.controllers;
      info.run_ids = shard_ids;
      set->write("shard.yaml", shardYaml(info));
    }
    set->commit();
    long diverged = 0;
    const std::size_t c_div = columns - 2;  // diverged_at, before min_separation (runsHeader)
    for (const auto& r : rows)
      if (!r.fields[c_div].empty()) ++diverged;
    if (!quiet) {
      if (whole) printAggregate(std::cout, aggregate);
      if (diverged)
        std::cout << diverged << " of " << rows.size() << " (run, UAV) pairs diverged (counted in divergence_rate)\n";
      std::cout << "wrote " << (out / "runs.csv").string();
      if (whole) std::cout << ", " << (out / "aggregate.csv").string();
      if (shard.sharded) std::cout << ", " << (out / "shard.yaml").string();
      if (traces) std::cout << ", " << (out / "runs").string() << "/<run_id>/";
      std::cout << "\n";
    }
    return exit_ok;
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.what(), 360)) << "\n";
    return exit_other;
  }
}

// ---- merge --------------------------------------------------------------------------------

void checkShardInput(const std::string& shard_yaml, const std::string& yaml_file, const std::string& runs_csv,
                     const std::string& csv_file) {
  (void)readShardRunsText(runs_csv, csv_file, readShardYamlText(shard_yaml, yaml_file));
}

int runMergeCommand(const std::vector<std::string>& args) {
  std::vector<std::string> dirs;
  std::string out_arg;
  bool quiet = false;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--help" || a == "-h") {
        printMergeHelp(std::cout);
        return exit_ok;
      } else if (a == "--out") {
        if (i + 1 >= args.size() || args[i + 1].empty()) throw UsageError{"--out needs a folder"};
        out_arg = args[++i];
      } else if (a == "--quiet" || a == "-q") {
        quiet = true;
      } else if (!a.empty() && a[0] == '-') {
        throw UsageError{"merge: unknown option '" + a + "' (see formation_sim merge --help)"};
      } else {
        dirs.push_back(a);
      }
    }
    if (dirs.empty()) throw UsageError{"merge: no shard folders given (see formation_sim merge --help)"};
  } catch (const UsageError& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.message, 360)) << "\n";
    return exit_input;
  }

  std::vector<RunRow> rows;
  std::string header;
  ShardInfo first;
  try {
    std::map<long, std::string> seen;  // shard index -> folder
    for (std::size_t d = 0; d < dirs.size(); ++d) {
      const fs::path dir(dirs[d]);
      const fs::path yaml = dir / "shard.yaml", csv = dir / "runs.csv";
      const ShardInfo s = readShardYaml(yaml);
      auto mismatch = [&](const std::string& what) {
        throw InputError(yaml.string(), 1, 1,
                         what + " differs from " + (fs::path(dirs[0]) / "shard.yaml").string() +
                             ": the shards are not of one batch");
      };
      if (d == 0) {
        first = s;
      } else {
        if (s.hash != first.hash) mismatch("batch_hash '" + s.hash + "'");
        if (s.shards != first.shards) mismatch("shards (" + std::to_string(s.shards) + ")");
        if (s.total_runs != first.total_runs || s.runs_per_point != first.runs_per_point || s.uavs != first.uavs ||
            s.grid_keys != first.grid_keys || s.controllers != first.controllers)
          mismatch("the batch layout");
      }
      if (!seen.emplace(s.shard, dirs[d]).second)
        throw InputError(yaml.string(), 1, 1,
                         "shard " + std::to_string(s.shard) + "/" + std::to_string(s.shards) + " is given twice (" +
                             seen[s.shard] + " and " + dirs[d] + ")");
      std::error_code ec;
      if (!fs::is_regular_file(csv, ec)) throw InputError(csv.string(), 1, 1, "missing: the shard has no runs.csv");
      // Within the limits of every input file (a regular file; its size bounded by the runs of
      // shard.yaml, itself at most 4 MiB), every field checked.
      auto [h, r] = readShardRunsText(readText(csv), csv.string(), s);
      if (d == 0) header = h;
      else if (h != header) throw InputError(csv.string(), 1, 1, "the header differs from the first shard's");
      for (auto& x : r) rows.push_back(std::move(x));
    }
    for (long k = 1; k <= first.shards; ++k)
      if (!seen.count(k))
        throw InputError((fs::path(dirs[0]) / "shard.yaml").string(), 1, 1,
                         "shard " + std::to_string(k) + "/" + std::to_string(first.shards) + " is missing: give every shard folder");
    std::stable_sort(rows.begin(), rows.end(), [](const RunRow& a, const RunRow& b) { return a.run_id < b.run_id; });
    long expect = 0;
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (k == 0 || rows[k].run_id != rows[k - 1].run_id) {
        if (rows[k].run_id != expect)
          throw InputError((fs::path(dirs[0]) / "shard.yaml").string(), 1, 1, "run " + std::to_string(expect) + " is in no shard");
        ++expect;
      }
    if (expect != first.total_runs)
      throw InputError((fs::path(dirs[0]) / "shard.yaml").string(), 1, 1,
                       "the shards hold " + std::to_string(expect) + " of " + std::to_string(first.total_runs) + " runs");
  } catch (const InputError& e) {
    std::cerr << e.format() << "\n";
    return exit_input;
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.what(), 360)) << "\n";
    return exit_other;
  }

  try {
    fs::path out;
    if (!out_arg.empty()) {
      out = out_arg;
    } else {
      fs::path d = fs::absolute(dirs[0]).lexically_normal();
      if (d.filename().empty()) d = d.parent_path();
      out = d.parent_path();
    }
    std::error_code ec;
    for (const auto& d : dirs)
      if (fs::exists(out, ec) && fs::equivalent(out, d, ec)) {
        std::cerr << "formation_sim: error: merge: --out " << out.string() << " is one of the shard folders; choose another\n";
        return exit_input;
      }
    BatchLayout layout;
    layout.grid_columns = first.grid_keys.size();
    layout.controllers = first.controllers;
    layout.runs_per_point = first.runs_per_point;
    layout.total_runs = first.total_runs;
    const std::string aggregate = aggregateCsv(header, rows, layout);
    // Swapped in together; the shard folders and anything else in the folder are carried over.
    const std::vector<std::string> names = {"runs.csv", "aggregate.csv"};
    FileLock writer;  // not while a batch writes into the folder
    lockOutputFolder(out, writer, [&](const fs::path& lock) {
      std::cerr << "formation_sim: merge: another writer is writing into " << printable(out.string()) << " (it holds "
                << printable(lock.string()) << "): waiting for it to finish\n";
    });
    OutputSet set(out, names);
    stageKept(out, set.staging(), names);
    set.write("runs.csv", runsCsv(header, rows));
    set.write("aggregate.csv", aggregate);
    set.commit();
    if (!quiet) {
      printAggregate(std::cout, aggregate);
      std::cout << "merged " << dirs.size() << " shard(s), " << first.total_runs << " runs: wrote "
                << (out / "runs.csv").string() << ", " << (out / "aggregate.csv").string() << "\n";
    }
    return exit_ok;
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.what(), 360)) << "\n";
    return exit_other;
  }
}

}  // namespace formation::sim
