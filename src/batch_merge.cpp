// `formation_sim merge`: the shard folders of one batch (each shard.yaml and runs.csv read and
// checked) combined into the single-machine runs.csv and aggregate.csv, written as a set (the
// shard folders beside them linked over, as batch_run.cpp does for a batch's folder).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>

#include "batch.hpp"
#include "batch_folder.hpp"
#include "options.hpp"
#include "output.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

namespace formation::sim {

namespace fs = std::filesystem;

namespace {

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
  static const std::vector<std::string> keys = {
      "batch",          "name",      "batch_hash",  "shard", "shards",    "total_runs",
      "runs_per_point", "grid_keys", "controllers", "uavs",  "runs_done", "run_ids"};
  for (auto it = root.begin(); it != root.end(); ++it)
    if (!it->first.IsScalar() ||
        std::find(keys.begin(), keys.end(), it->first.Scalar()) == keys.end())
      fail(it->first, "unknown key in shard.yaml");
  auto need = [&](const char* k) {
    const YAML::Node n = root[k];
    if (!n) fail(root, std::string("missing key '") + k + "'");
    return n;
  };
  auto integer = [&](const char* k, long min) {
    return reader.checkedInteger<long>(
        need(k), k, min, static_cast<std::uint64_t>(std::numeric_limits<long>::max()));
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
    const long v =
        reader.checkedInteger<long>(x, "run_ids", 0, static_cast<std::uint64_t>(s.total_runs - 1));
    if (v % s.shards != s.shard - 1) fail(x, "run_ids: run id not in this shard");
    s.run_ids.push_back(v);
  }
  if (integer("runs_done", 0) != static_cast<long>(s.run_ids.size()))
    fail(root["runs_done"], "runs_done: disagrees with run_ids");
  return s;
}

ShardInfo readShardYaml(const fs::path& path) {
  const std::string file = fileOf(path);
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError(file, 1, 1,
                     "not a batch shard folder: no shard.yaml (run 'formation_sim batch ... "
                     "--shard I/N' into it)");
  // Within the same limits as every input file (size, regular file).
  return readShardYamlText(
      readInputFile(file, "shard file",
                    [&](const std::string& m) { throw InputError(file, 1, 1, m); }),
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
std::pair<std::string, std::vector<RunRow>> readShardRunsText(const std::string& text,
                                                              const std::string& file,
                                                              const ShardInfo& s) {
  const std::size_t nl = text.find('\n');
  if (nl == std::string::npos) throw InputError(file, 1, 1, "no header line");
  const std::string header = text.substr(0, nl + 1);
  const std::vector<std::string> names = splitCsvLine(header.substr(0, nl));
  static const std::vector<std::string> tail = {
      "controller",        "uav",         "rmse",          "rmse_settled", "max_settled",
      "dhat_rmse_settled", "diverged_at", "min_separation"};
  bool header_ok = names.size() >= 1 + s.grid_keys.size() + tail.size() && names[0] == "run_id";
  for (std::size_t k = 0; header_ok && k < s.grid_keys.size(); ++k)
    header_ok = names[1 + k] == s.grid_keys[k];
  for (std::size_t k = 0; header_ok && k < tail.size(); ++k)
    header_ok = names[names.size() - tail.size() + k] == tail[k];
  if (!header_ok)
    throw InputError(file, 1, 1,
                     "the header is not a batch's runs.csv header for the grid keys of shard.yaml "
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
    if (k % per_run == 0)
      ids.push_back(rows[k].run_id);
    else if (rows[k].run_id != rows[k - 1].run_id)
      throw InputError(file, static_cast<int>(k + 2), 1,
                       "run " + std::to_string(rows[k - 1].run_id) + " has too few rows");
  if (rows.size() % per_run != 0 || ids != s.run_ids)
    throw InputError(
        file, 1, 1,
        "the rows do not match the run ids of shard.yaml (an unfinished or edited shard?)");
  // Every field.
  const std::size_t c_controller = names.size() - tail.size(), first_draw = 1 + s.grid_keys.size();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const RunRow& row = rows[k];
    const int line = static_cast<int>(k + 2);
    const std::vector<std::size_t> starts = fieldStarts(row.line);
    auto bad = [&](std::size_t c, const std::string& what) {
      throw InputError(file, line, static_cast<int>(starts[c] + 1),
                       "row of run " + std::to_string(row.run_id) + ", column '" + names[c] +
                           "': expected " + what + ", got '" +
                           YamlReader::shortText(row.fields[c]) + "'");
    };
    auto number = [&](std::size_t c, bool empty_ok, bool nonnegative) {
      const std::string& f = row.fields[c];
      if (f.empty() && empty_ok) return;
      double v = 0;
      auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size() || !std::isfinite(v) ||
          (nonnegative && v < 0))
        bad(c, std::string(nonnegative ? "a number >= 0" : "a finite number") +
                   (empty_ok ? " or nothing" : ""));
    };
    const std::size_t within = k % per_run;
    const std::string& controller = s.controllers[within / static_cast<std::size_t>(s.uavs)];
    if (row.fields[c_controller] != controller)
      bad(c_controller, "the controller '" + controller + "' (shard.yaml's order)");
    const std::string uav = std::to_string(within % static_cast<std::size_t>(s.uavs) + 1);
    if (row.fields[c_controller + 1] != uav) bad(c_controller + 1, "UAV " + uav);
    for (std::size_t c = first_draw; c < c_controller; ++c)
      number(c, false, false);  // the draws, wind_scale
    for (std::size_t c = c_controller + 2; c < names.size(); ++c)
      number(c, true, true);  // the metrics
    if (within > 0)           // a run's grid values and draws are the same on each of its rows
      for (std::size_t c = 1; c < c_controller; ++c)
        if (row.fields[c] != rows[k - 1].fields[c])
          bad(c, "the value of the run's first row, '" + rows[k - 1].fields[c] + "'");
  }
  return {header, std::move(rows)};
}

void printMergeHelp(std::ostream& out) {
  out << "usage: formation_sim merge SHARD_DIR... [--out DIR] [--quiet]\n"
         "\n"
         "Combines the shard folders of one batch (every shard 1..N exactly once) into runs.csv "
         "and\n"
         "aggregate.csv in DIR (default: the folder that holds the first shard folder), the same\n"
         "bytes as a single-machine run.\n";
}

/// The options of `formation_sim merge` (OptionSpec).
const std::vector<OptionSpec>& mergeOptions() {
  static const std::vector<OptionSpec> options = {
      {"--out", "", "DIR", "output folder (default: the folder that holds the first shard folder)",
       "a folder"},
      {"--quiet", "-q", "", "no table on stdout", ""},
      {"--help", "-h", "", "this text", ""},
  };
  return options;
}

/// What the merge's command line says.
struct MergeArguments {
  std::vector<std::string> dirs;
  std::string out_arg;
  bool quiet = false;
};

/// Reads the merge's arguments into `a` (UsageError on a bad one); false after printing --help.
bool parseMergeArguments(const std::vector<std::string>& args, MergeArguments& a) {
  auto on_option = [&](const OptionSpec& o, const std::string& v) {
    const std::string name = o.name;
    if (name == "--out") {
      if (v.empty()) throw UsageError{"--out needs a folder"};
      a.out_arg = v;
    } else if (name == "--quiet") {
      a.quiet = true;
    }
    return true;
  };
  auto on_argument = [&](const std::string& v) { a.dirs.push_back(v); };
  if (!parseOptions(args, mergeOptions(), "merge", "formation_sim merge --help", printMergeHelp,
                    on_option, on_argument))
    return false;
  if (a.dirs.empty())
    throw UsageError{"merge: no shard folders given (see formation_sim merge --help)"};
  return true;
}

/// The shards read: the first shard.yaml, the runs.csv header and every row in run-id order.
struct MergedShards {
  ShardInfo first;
  std::string header;
  std::vector<RunRow> rows;
};

/// Reads and checks every shard folder: one batch (hash, layout), every shard 1..N exactly once,
/// every run in exactly one. InputError at the file that breaks it.
MergedShards readShards(const std::vector<std::string>& dirs) {
  MergedShards m;
  ShardInfo& first = m.first;
  std::string& header = m.header;
  std::vector<RunRow>& rows = m.rows;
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
      if (s.total_runs != first.total_runs || s.runs_per_point != first.runs_per_point ||
          s.uavs != first.uavs || s.grid_keys != first.grid_keys ||
          s.controllers != first.controllers)
        mismatch("the batch layout");
    }
    if (!seen.emplace(s.shard, dirs[d]).second)
      throw InputError(yaml.string(), 1, 1,
                       "shard " + std::to_string(s.shard) + "/" + std::to_string(s.shards) +
                           " is given twice (" + seen[s.shard] + " and " + dirs[d] + ")");
    std::error_code ec;
    if (!fs::is_regular_file(csv, ec))
      throw InputError(csv.string(), 1, 1, "missing: the shard has no runs.csv");
    // Within the limits of every input file (a regular file; its size bounded by the runs of
    // shard.yaml, itself at most 4 MiB), every field checked.
    auto [h, r] = readShardRunsText(readFileText(csv), csv.string(), s);
    if (d == 0)
      header = h;
    else if (h != header)
      throw InputError(csv.string(), 1, 1, "the header differs from the first shard's");
    for (auto& x : r) rows.push_back(std::move(x));
  }
  for (long k = 1; k <= first.shards; ++k)
    if (!seen.count(k))
      throw InputError((fs::path(dirs[0]) / "shard.yaml").string(), 1, 1,
                       "shard " + std::to_string(k) + "/" + std::to_string(first.shards) +
                           " is missing: give every shard folder");
  std::stable_sort(rows.begin(), rows.end(),
                   [](const RunRow& a, const RunRow& b) { return a.run_id < b.run_id; });
  long expect = 0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (k == 0 || rows[k].run_id != rows[k - 1].run_id) {
      if (rows[k].run_id != expect)
        throw InputError((fs::path(dirs[0]) / "shard.yaml").string(), 1, 1,
                         "run " + std::to_string(expect) + " is in no shard");
      ++expect;
    }
  if (expect != first.total_runs)
    throw InputError((fs::path(dirs[0]) / "shard.yaml").string(), 1, 1,
                     "the shards hold " + std::to_string(expect) + " of " +
                         std::to_string(first.total_runs) + " runs");
  return m;
}

/// Writes the merged runs.csv and aggregate.csv into their folder as a set; the exit status.
int writeMerge(const MergeArguments& a, const MergedShards& m) {
  const std::vector<std::string>& dirs = a.dirs;
  const ShardInfo& first = m.first;
  const std::string& header = m.header;
  const std::vector<RunRow>& rows = m.rows;
  fs::path out;
  if (!a.out_arg.empty()) {
    out = a.out_arg;
  } else {
    fs::path d = fs::absolute(dirs[0]).lexically_normal();
    if (d.filename().empty()) d = d.parent_path();
    out = d.parent_path();
  }
  std::error_code ec;
  for (const auto& d : dirs)
    if (fs::exists(out, ec) && fs::equivalent(out, d, ec)) {
      std::cerr << "formation_sim: error: merge: --out " << out.string()
                << " is one of the shard folders; choose another\n";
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
    std::cerr << "formation_sim: merge: another writer is writing into " << printable(out.string())
              << " (it holds " << printable(lock.string()) << "): waiting for it to finish\n";
  });
  OutputSet set(out, names);
  stageKept(out, set.staging(), names);
  set.write("runs.csv", runsCsv(header, rows));
  set.write("aggregate.csv", aggregate);
  set.commit();
  if (!a.quiet) {
    printAggregate(std::cout, aggregate);
    std::cout << "merged " << dirs.size() << " shard(s), " << first.total_runs << " runs: wrote "
              << (out / "runs.csv").string() << ", " << (out / "aggregate.csv").string() << "\n";
  }
  return exit_ok;
}

}  // namespace

void checkShardInput(const std::string& shard_yaml, const std::string& yaml_file,
                     const std::string& runs_csv, const std::string& csv_file) {
  (void)readShardRunsText(runs_csv, csv_file, readShardYamlText(shard_yaml, yaml_file));
}

int runMergeCommand(const std::vector<std::string>& args) {
  MergeArguments a;
  if (const int status = readArguments([&] { return parseMergeArguments(args, a); }); status >= 0)
    return status;
  MergedShards m;
  try {
    m = readShards(a.dirs);
  } catch (const InputError& e) {
    std::cerr << e.format() << "\n";
    return exit_input;
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.what(), 360)) << "\n";
    return exit_other;
  }
  try {
    return writeMerge(a, m);
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.what(), 360)) << "\n";
    return exit_other;
  }
}

}  // namespace formation::sim
