#pragma once
// What the program level's files of the Python module share (program.cpp binds them): the
// ScenarioError and ScenarioWarning types, the argument helpers, CSV text as numpy arrays and
// YAML trees <-> Python (program_support.cpp), jobs on threads with the GIL released (here),
// and the Scenario object (program_scenario.cpp), whose runs program_results.cpp and batches
// program_batch.cpp make.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common.hpp"
#include "diagnostics.hpp"
#include "scenario.hpp"

namespace formation::python {

namespace sim = formation::sim;

// ---- exceptions, warnings, paths and argument types --------------------------------------------

/// formation.ScenarioError, once bindErrorTypes has made it.
py::object& scenarioErrorType();

/// Makes formation.ScenarioError and formation.ScenarioWarning, and the translator of
/// sim::InputError (a ScenarioError) and of a C++ conversion's cast_error (a TypeError).
void bindErrorTypes(py::module_& m);

/// Sets Python's error to a ScenarioError for `e` (its file, line, column, message; key None).
void setInputError(const sim::InputError& e);

/// setInputError, then throws py::error_already_set.
[[noreturn]] void raiseInputError(const sim::InputError& e);

/// The loader rejected an edit made from Python at `key`: the error names the edit
/// (`<python>:KEY: error: WHAT`), not a place in the file; when the loader's complaint is about
/// a node of the file (another key the edit conflicts with), its place follows in parentheses.
[[noreturn]] void raiseEditError(const sim::InputError& e, const std::string& key);

/// A loader warning as text: its place in the file, or `<python>` for a node set from Python
/// (`edited`: the text has edits made from Python, so a node without a place is one of theirs).
std::string warningText(const sim::Warning& w, bool edited);

/// Sends loader warnings to Python's warnings.warn as formation.ScenarioWarning (with file,
/// line, column, message), attributed to the first caller outside the package.
void emitWarnings(const std::vector<sim::Warning>& list, bool edited);

/// The name of a Python value's type.
std::string typeName(const py::handle& v);

/// A path argument: str, bytes or os.PathLike (TypeError otherwise, naming the argument).
std::string fsPath(const py::object& path, const char* what);

/// After the loader refused `path` at its start: OSError's subclass when the path is missing or
/// not a file (FileNotFoundError, NotADirectoryError, PermissionError, IsADirectoryError, with
/// errno, the loader's message and the path), else the loader's ScenarioError.
[[noreturn]] void raiseFileError(const std::string& path, const sim::InputError& e);

/// A count argument (threads, jobs): None for every core, else an integer (a Python int or
/// anything with __index__, not a bool) from 1 to 1024. TypeError for another type, ValueError
/// out of range (checked as a 64-bit value).
unsigned threadCount(const py::object& threads, const char* what);

// ---- CSV text -> dict of numpy arrays ---------------------------------------------------------

/// Splits CSV text (header + rows, as the program writes it) into named columns of fields.
/// Columns whose fields are all numbers (or empty) become float64 arrays, parsed back exactly
/// (the files hold shortest round-trip decimals); `uav` and `run_id` become int64; the others
/// arrays of str. `skip` names columns to leave out.
std::vector<std::pair<std::string, py::object>> csvColumns(const std::string& text,
                                                           const std::vector<std::string>& skip = {});

/// The columns as a dict, in order.
py::dict toDict(const std::vector<std::pair<std::string, py::object>>& columns);

// ---- jobs on threads, the GIL released, Ctrl-C honoured -------------------------------------

/// Runs body(stop) on a thread of its own with the GIL released. The calling thread checks for
/// Python signals every 50 ms; on one (Ctrl-C) it sets `stop`, waits for body to return and
/// raises the signal's exception (KeyboardInterrupt). body's first C++ exception is rethrown.
template <class Body> void runWatched(const Body& body) {
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable cv;
  bool done = false, interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread th([&] {
      try {
        body(stop);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex);
      done = true;
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(mutex);
    while (!done) {
      cv.wait_for(lock, std::chrono::milliseconds(50));
      if (done || interrupted) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {  // the exception stays set on this thread
          interrupted = true;
          stop = true;
        }
      }
      lock.lock();
    }
    lock.unlock();
    th.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
}

/// job(j, worker) for j in [0, n) on `threads` threads, watched as runWatched: on Ctrl-C no
/// further job starts. A job's exception stops the others from starting; the one rethrown is the
/// lowest failed job's (every lower job has started, so it is what one thread would have met),
/// whatever the threads' timing.
template <class Job> void runJobs(std::size_t n, unsigned threads, const Job& job) {
  threads = static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(threads, n)));
  if (n == 0) return;
  runWatched([&](const std::atomic<bool>& stop) {
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::size_t error_job = n;  // the lowest failed job: the one a single thread would have met
    std::mutex mutex;
    auto worker = [&](unsigned w) {
      for (std::size_t j; !stop && !failed && (j = next.fetch_add(1)) < n;) {
        try {
          job(j, w);
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex);
          if (j < error_job) {
            error = std::current_exception();
            error_job = j;
          }
          failed = true;
        }
      }
    };
    std::vector<std::thread> pool;
    for (unsigned k = 0; k < threads; ++k) pool.emplace_back(worker, k);
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
  });
}

// ---- YAML trees <-> Python --------------------------------------------------------------------

/// A Python value as a YAML node: None, bool, int, float, str, dicts, sequences, numpy arrays
/// (TypeError for anything else).
YAML::Node toYaml(const py::handle& v);

/// A YAML node as Python: int, float, bool, None, str (a quoted scalar stays a str), lists, dicts.
py::object fromYaml(const YAML::Node& n);

/// The node at a dotted key (list items by index, e.g. formation.offsets.1), or an undefined node.
YAML::Node findKey(const YAML::Node& root, const std::string& key);

/// Sets (or with `remove`, deletes) a dotted key of `root`, creating mappings on the way.
void setKey(YAML::Node root, const std::string& key, const YAML::Node& value, bool remove);

// ---- the Scenario object ----------------------------------------------------------------------

/// One edit made from Python: set `key` to `value`, or remove it.
struct Edit {
  std::string key;
  YAML::Node value;
  bool remove = false;
};

/// A scenario: the text it was loaded from, the edits made from Python since, and the scenario
/// the strict loader made of both. Every edit is validated by the same loader as a file, on the
/// text parsed again with the edits replayed, so that every node of the file keeps its place in
/// the loader's messages and warnings; nodes set from Python have none (`<python>`).
struct PyScenario {
  std::string file;    ///< names the text in messages
  std::string origin;  ///< `file` made absolute when it was loaded: what its series files are relative to
  std::string source;  ///< the file's (or the string's) text
  std::vector<Edit> edits;
  YAML::Node tree;  ///< source + edits, as the loader last accepted it
  sim::Scenario scenario;
  std::vector<sim::Warning> warnings;
  mutable YAML::Node echoed;  ///< YAML::Load(echo()), made on first use after each edit
  mutable bool echoed_valid = false;

  /// The source parsed, the edits (then `extra`, if any) applied. KeyError for a key the tree
  /// cannot take (an index past a list's end, a key below a single value).
  YAML::Node build(const Edit* extra) const;

  static void apply(YAML::Node& root, const Edit& e);

  /// Loads `candidate` and, on success, makes it the scenario; returns the warnings that are
  /// new. Throws sim::InputError (nothing changed).
  std::vector<sim::Warning> accept(const YAML::Node& candidate);

  /// An edit from Python: validated as a whole scenario; on an error nothing changes and the
  /// ScenarioError names the edit's key. New warnings go to Python's warnings.
  void edit(Edit e);

  static PyScenario fromText(const std::string& text, const py::object& file_name);

  static PyScenario fromFile(const py::object& path_object);

  std::string echo() const;

  const YAML::Node& echoTree() const;

  py::object get(const std::string& key) const;

  bool contains(const std::string& key) const;

  /// The keys directly below `key` ("" for the top level): a mapping's keys in order, nothing
  /// for a list or a single value.
  std::vector<std::string> keysBelow(const std::string& key) const;

  void set(const std::string& key, const py::handle& value);
  void unset(const std::string& key);

  py::list warningList() const;

  /// `f` absolute against the current folder (as the loader resolves the series files).
  static std::string absolutePath(const std::string& f);

  // pickle: the text and the edits, replayed on load (validated again, no warnings issued),
  // with the file's absolute path (the series files are read where the pickled scenario read
  // them, whatever the current folder when it is loaded) and the digests of the series samples
  // it read: a series file changed since is refused (ValueError), not silently flown.
  py::tuple state() const;

  static PyScenario fromState(const py::tuple& t);
};

/// formation.Scenario, load_scenario and scenario_from_yaml (program_scenario.cpp).
void bindScenario(py::module_& m);

/// formation.Result and run (program_results.cpp).
void bindResults(py::module_& m);

/// run_batch, known_controllers and default_controllers (program_batch.cpp).
void bindBatch(py::module_& m);

}  // namespace formation::python
