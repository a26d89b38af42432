// The Python module's run_batch: a batch file run in memory (formation_sim batch's runs and
// files), and the controller lists (program.hpp).
#include <yaml-cpp/yaml.h>

#include <cstdint>

#include "batch.hpp"
#include "budget.hpp"
#include "program.hpp"
#include "scenario.hpp"
#include "text.hpp"

namespace formation::python {

namespace {

// ---- batch ------------------------------------------------------------------------------------

py::dict runBatch(const py::object& path_object, const py::object& jobs, const py::object& shard) {
  const std::string path = fsPath(path_object, "run_batch: path");
  long shard_index = 1, shard_count = 1;
  if (!shard.is_none()) {
    std::string text;
    if (py::isinstance<py::str>(shard)) {
      text = shard.cast<std::string>();
    } else {
      const bool pair = py::isinstance<py::tuple>(shard) && py::len(shard) == 2 &&
                        !py::isinstance<py::bool_>(shard[py::int_(0)]) && !py::isinstance<py::bool_>(shard[py::int_(1)]) &&
                        PyIndex_Check(shard[py::int_(0)].ptr()) && PyIndex_Check(shard[py::int_(1)].ptr());
      if (!pair) throw py::type_error("shard: expected 'I/N' or a tuple (I, N) of integers, got a " + typeName(shard));
      text = py::str(shard[py::int_(0)]).cast<std::string>() + "/" + py::str(shard[py::int_(1)]).cast<std::string>();
    }
    const std::size_t slash = text.find('/');
    if (slash == std::string::npos || !sim::parseLong(text.substr(0, slash), shard_index) ||
        !sim::parseLong(text.substr(slash + 1), shard_count) || shard_count < 1 || shard_index < 1 ||
        shard_index > shard_count)
      throw py::value_error("shard: expected 'I/N' or (I, N) with integers 1 <= I <= N, got '" + text + "'");
  }
  sim::BatchSpec spec;
  std::vector<sim::Warning> warnings;
  std::vector<long> ids;
  try {
    try {
      spec = sim::loadBatch(path, warnings);
    } catch (const sim::InputError& e) {
      raiseFileError(path, e);
    }
    for (long id = shard_index - 1; id < spec.totalRuns(); id += shard_count) ids.push_back(id);
    sim::checkDrawnRuns(spec, shard_index - 1, shard_count);  // before anything runs, as the CLI does
  } catch (const sim::InputError& e) {
    raiseInputError(e);
  }
  const unsigned threads = threadCount(jobs, "jobs");
  emitWarnings(warnings, false);
  std::vector<std::string> rows(ids.size());
  std::vector<std::unique_ptr<sim::RunBuilder>> builders(threads);
  try {
    runJobs(ids.size(), threads, [&](std::size_t j, unsigned w) {
      if (!builders[w]) builders[w] = std::make_unique<sim::RunBuilder>(spec);
      const sim::RunInstance run = builders[w]->build(ids[j]);
      sim::RunOptions options;
      options.keep_traces = false;
      options.threads = 1;
      rows[j] = sim::runRows(spec, run, sim::runScenario(run.scenario, options));
    });
  } catch (const sim::InputError& e) {
    raiseInputError(e);
  }
  const std::string header = sim::runsHeader(spec);
  std::string runs_csv = header, body;
  for (const auto& r : rows) body += r;
  runs_csv += body;
  py::dict out;
  out["name"] = spec.name;
  out["hash"] = spec.hash;
  out["runs"] = toDict(csvColumns(runs_csv));
  out["runs_csv"] = runs_csv;
  py::list w;
  for (const auto& x : warnings) w.append(x.format());
  out["warnings"] = w;
  if (shard_count == 1) {
    const std::size_t columns = sim::splitCsvLine(header.substr(0, header.size() - 1)).size();
    sim::BatchLayout layout;
    layout.grid_columns = spec.grid.size();
    layout.controllers = spec.controllers;
    layout.runs_per_point = spec.runs_per_point;
    layout.total_runs = spec.totalRuns();
    const std::string aggregate = sim::aggregateCsv(header, sim::parseRunRows(body, columns, "runs"), layout);
    out["aggregate"] = toDict(csvColumns(aggregate));
    out["aggregate_csv"] = aggregate;
  } else {
    out["aggregate"] = py::none();
    out["aggregate_csv"] = py::none();
  }
  return out;
}

}  // namespace

void bindBatch(py::module_& m) {
  m.def("run_batch", &runBatch, py::arg("path"), py::arg("jobs") = py::none(), py::arg("shard") = py::none(),
        "Runs a batch file (str or os.PathLike; formation_sim batch) in memory on `jobs` threads, or the\n"
        "shard 'I/N' (or (I, N)) of it. Returns a dict: runs (runs.csv as column -> numpy array), aggregate\n"
        "(aggregate.csv likewise; None for a shard), runs_csv and aggregate_csv (the files' text, as\n"
        "formation_sim writes them), name, hash, warnings (also issued through warnings.warn). Raises\n"
        "FileNotFoundError when there is no batch file, ScenarioError on a bad one.");
  m.def("known_controllers", &sim::allControllers,
        "Every controller formation_sim knows: the default set (default_controllers()), then the\n"
        "robust ones (rbf_bsmc_robust, bsmc_dob), then a test build's (test_controllers()).");
  m.def("test_controllers",
        [] {
          std::vector<std::string> names;
          forEachController<double, TestControllers<double>>([&](auto tag) { names.emplace_back(decltype(tag)::type::name); });
          return names;
        },
        "The controllers of a test build (CMake FORMATION_TEST_CONTROLLERS, on with the tests:\n"
        "pd_test, a plain PD law), the last of known_controllers(); empty in a production build.");
  m.def("default_controllers", &sim::knownControllers,
        "The controllers a scenario that names none runs (the paper's four), in order.");
}

}  // namespace formation::python
