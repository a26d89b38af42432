// formation.tune: formation_sim tune from Python (src/tune.hpp), the same search and result.
#include <thread>

#include "common.hpp"
#include "budget.hpp"
#include "tune.hpp"

namespace formation::python {

namespace {

py::dict outcomeDict(const sim::TuneSpec& spec, const sim::TuneOutcome& o) {
  py::dict d;
  d["objective"] = o.objective;
  d[py::str(spec.metric + "_mean")] = o.mean;
  d[py::str(spec.metric + "_median")] = o.median;
  d[py::str(spec.metric + "_p95")] = o.p95;
  d[py::str(spec.metric + "_max")] = o.max;
  d["pairs"] = o.pairs;
  d["diverged"] = o.diverged;
  d["saturated_fraction"] = o.saturated_fraction;
  d["feasible"] = o.feasible;
  return d;
}

py::dict valuesDict(const sim::TuneSpec& spec, const std::vector<double>& values) {
  py::dict d;
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) d[py::str(spec.parameters[k].key)] = values[k];
  return d;
}

py::dict evaluationDict(const sim::TuneSpec& spec, const sim::TuneEvaluation& e) {
  py::dict d;
  d["evaluation"] = e.index;
  d["phase"] = e.phase;
  d["values"] = valuesDict(spec, e.values);
  for (auto item : outcomeDict(spec, e.outcome)) d[item.first] = item.second;
  d["wall_time"] = e.wall_time;
  d["replayed"] = e.replayed;
  return d;
}

unsigned jobCount(const py::object& jobs) {
  if (jobs.is_none()) return 0;
  if (py::isinstance<py::bool_>(jobs) || !PyIndex_Check(jobs.ptr()))
    throw py::type_error("jobs: expected an integer from 1 to 1024 or None, got " +
                         py::str(py::type::of(jobs).attr("__name__")).cast<std::string>());
  const long long n = py::int_(jobs).cast<long long>();
  if (n < 1 || n > 1024) throw py::value_error("jobs: expected an integer from 1 to 1024, got " + std::to_string(n));
  return static_cast<unsigned>(n);
}

py::dict tune(const py::object& spec_or_path, const py::object& jobs, const py::object& callback, const py::object& out,
              const py::object& max_steps) {
  if (!sim::tuneAvailable())
    throw std::runtime_error("tune: this module was built without NLopt (Debian's libnlopt-cxx-dev): install it and rebuild");
  if (!callback.is_none() && !PyCallable_Check(callback.ptr()))
    throw py::type_error("callback: expected a callable (evaluation, best) or None");
  const unsigned threads = jobCount(jobs);
  long long budget = sim::ResourceBudget{}.max_steps;
  if (!max_steps.is_none()) {
    budget = py::int_(max_steps).cast<long long>();
    if (budget < 1) throw py::value_error("max_steps: expected an integer >= 1");
  }
  sim::TuneSpec spec;
  std::vector<sim::Warning> warnings;
  if (py::isinstance<py::dict>(spec_or_path)) {
    // A mapping of the tune file's keys: written as JSON, which the YAML loader reads as it reads
    // the file (a relative scenario path is relative to the working folder).
    const std::string text = py::module_::import("json").attr("dumps")(spec_or_path).cast<std::string>();
    spec = sim::loadTuneFromText(text, "<python>", warnings);
  } else {
    py::module_ os = py::module_::import("os");
    if (!py::isinstance<py::str>(spec_or_path) && !py::isinstance<py::bytes>(spec_or_path) &&
        !py::hasattr(spec_or_path, "__fspath__"))
      throw py::type_error("spec_or_path: expected a dict of the tune file's keys or a str, bytes or os.PathLike path");
    spec = sim::loadTune(os.attr("fsdecode")(os.attr("fspath")(spec_or_path)).cast<std::string>(), warnings);
  }
  sim::checkTuneBudget(spec, budget);
  py::module_ w = py::module_::import("warnings");
  for (const auto& x : warnings) w.attr("warn")(x.format());

  sim::TuneOptions options;
  options.jobs = threads;
  std::atomic<bool> stop{false};
  options.stop = &stop;
  options.on_evaluation = [&](const sim::TuneEvaluation& e, const sim::TuneEvaluation& best) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C between evaluations
    if (!callback.is_none()) callback(evaluationDict(spec, e), evaluationDict(spec, best));
  };
  sim::TuneResult result;
  std::string note;
  {
    py::gil_scoped_release release;
    if (out.is_none()) {
      result = sim::runTune(spec, options);
    } else {
      std::string folder;
      {
        py::gil_scoped_acquire gil;
        py::module_ os = py::module_::import("os");
        folder = os.attr("fsdecode")(os.attr("fspath")(out)).cast<std::string>();
      }
      result = sim::tuneIntoFolder(spec, folder, options, note, [](const std::filesystem::path&) {});
    }
  }
  py::dict d;
  d["name"] = spec.name;
  d["controller"] = spec.controller;
  py::list keys;
  for (const auto& p : spec.parameters) keys.append(p.key);
  d["parameters"] = keys;
  const sim::TuneEvaluation& best = result.evaluations[result.best];
  d["best"] = valuesDict(spec, best.values);
  d["best_evaluation"] = best.index;
  d["best_objective"] = best.outcome.objective;
  py::list evaluations;
  for (const auto& e : result.evaluations) evaluations.append(evaluationDict(spec, e));
  d["evaluations"] = evaluations;
  py::dict validation;
  validation["start"] = outcomeDict(spec, result.validation_start);
  validation["best"] = outcomeDict(spec, result.validation_best);
  d["validation"] = validation;
  d["replayed"] = result.replayed;
  d["evaluations_csv"] = sim::evaluationsCsv(spec, result);
  d["validation_csv"] = sim::validationCsv(spec, result);
  d["tuned_yaml"] = sim::tunedYaml(spec, result);
  d["note"] = note.empty() ? py::object(py::none()) : py::object(py::str(note));
  return d;
}

}  // namespace

void bindTune(py::module_& m) {
  m.def("tune", &tune, py::arg("spec_or_path"), py::arg("jobs") = py::none(), py::arg("callback") = py::none(),
        py::arg("out") = py::none(), py::arg("max_steps") = py::none(),
        "Tunes a controller's gains as `formation_sim tune` does (docs/tuning.md): a tune file (str or\n"
        "os.PathLike) or a dict of its keys; each evaluation's Monte Carlo on `jobs` threads (default: all\n"
        "cores; the result does not depend on it). callback(evaluation, best) is called after every\n"
        "evaluation with two dicts (evaluation, phase, values, objective, the statistics, wall_time,\n"
        "replayed), e.g. for a progress bar. With `out` the outputs are written into that folder as the\n"
        "command writes them (tuned.yaml, evaluations.csv, validation.csv, convergence.png), its journal\n"
        "kept in out/.partial/ so that a tune run again resumes. Returns a dict: name, controller,\n"
        "parameters, best (key -> value), best_evaluation, best_objective, evaluations (the dicts),\n"
        "validation ({'start': ..., 'best': ...} on the held-out draws), replayed, evaluations_csv,\n"
        "validation_csv, tuned_yaml (the files' text), note. Raises ScenarioError on a bad tune file or a\n"
        "budget past max_steps (default 1e10 position-loop steps).");
}

}  // namespace formation::python
