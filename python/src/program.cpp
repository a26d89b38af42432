// The program's level: scenario files (the strict loader of src/scenario.hpp), runs with the
// same numbers as formation_sim (src/simulation.hpp), its CSV columns (src/output.hpp) and
// batch campaigns (src/batch.hpp). Column names and numbers come from the same code that
// writes formation_sim's files, so a column added there appears here with no change.
#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdint>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "batch.hpp"
#include "budget.hpp"
#include "common.hpp"
#include "output.hpp"
#include "scenario.hpp"
#include "separation.hpp"
#include "simulation.hpp"
#include "text.hpp"
#include "traces.hpp"
#include "yaml_reader.hpp"

namespace formation::python {

namespace sim = formation::sim;
using V3 = Vec3<double>;

namespace {

// ---- exceptions, warnings, paths and argument types --------------------------------------------

// Created once by bindProgram; live as long as the module (never freed: interpreter shutdown).
py::object* g_error_type = nullptr;
py::object* g_warning_type = nullptr;

py::object& scenarioErrorType() {
  if (!g_error_type) throw std::logic_error("formation._core: ScenarioError used before the module was set up");
  return *g_error_type;
}

/// Where a message from an edit made from Python says it comes from (as a file name would).
constexpr const char* kPythonOrigin = "<python>";

void setInputError(const sim::InputError& e) {
  py::object err = scenarioErrorType()(e.format());
  err.attr("file") = e.file;
  err.attr("line") = e.line;
  err.attr("column") = e.column;
  err.attr("message") = std::string(e.what());
  err.attr("key") = py::none();
  PyErr_SetObject(scenarioErrorType().ptr(), err.ptr());
}

[[noreturn]] void raiseInputError(const sim::InputError& e) {
  setInputError(e);
  throw py::error_already_set();
}

/// The loader rejected an edit made from Python at `key`: the error names the edit
/// (`<python>:KEY: error: WHAT`), not a place in the file; when the loader's complaint is about
/// a node of the file (another key the edit conflicts with), its place follows in parentheses.
[[noreturn]] void raiseEditError(const sim::InputError& e, const std::string& key) {
  std::string text = std::string(kPythonOrigin) + ":" + key + ": error: " + e.what();
  if (e.placed && e.file != kPythonOrigin)
    text += " (" + e.file + ":" + std::to_string(e.line) + ":" + std::to_string(e.column) + ")";
  py::object err = scenarioErrorType()(text);
  err.attr("file") = kPythonOrigin;
  err.attr("line") = py::none();
  err.attr("column") = py::none();
  err.attr("message") = std::string(e.what());
  err.attr("key") = key;
  PyErr_SetObject(scenarioErrorType().ptr(), err.ptr());
  throw py::error_already_set();
}

/// A loader warning as text: its place in the file, or `<python>` for a node set from Python
/// (`edited`: the text has edits made from Python, so a node without a place is one of theirs).
std::string warningText(const sim::Warning& w, bool edited) {
  if (edited && !w.placed) return std::string(kPythonOrigin) + ": warning: " + w.message;
  return w.format();
}

/// Sends loader warnings to Python's warnings.warn as formation.ScenarioWarning (with file,
/// line, column, message), attributed to the first caller outside the package.
void emitWarnings(const std::vector<sim::Warning>& list, bool edited) {
  if (list.empty() || !g_warning_type) return;
  py::module_ warnings = py::module_::import("warnings");
  int level = 1;
  {
    const std::string package = py::module_::import("os.path")
                                    .attr("dirname")(py::module_::import("formation._core").attr("__file__"))
                                    .cast<std::string>();
    py::object frame = py::module_::import("sys").attr("_getframe")(0);
    while (!frame.is_none() && frame.attr("f_code").attr("co_filename").cast<std::string>().rfind(package, 0) == 0) {
      frame = frame.attr("f_back");
      ++level;
    }
  }
  for (const auto& w : list) {
    const bool placed = w.placed || !edited;
    py::object warning = (*g_warning_type)(warningText(w, edited));
    warning.attr("file") = placed ? py::cast(w.file) : py::cast(kPythonOrigin);
    warning.attr("line") = placed ? py::cast(w.line) : py::none();
    warning.attr("column") = placed ? py::cast(w.column) : py::none();
    warning.attr("message") = w.message;
    warnings.attr("warn")(warning, py::arg("stacklevel") = level);
  }
}

std::string typeName(const py::handle& v) { return py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>(); }

/// A path argument: str, bytes or os.PathLike (TypeError otherwise, naming the argument).
std::string fsPath(const py::object& path, const char* what) {
  py::module_ os = py::module_::import("os");
  if (!py::isinstance<py::str>(path) && !py::isinstance<py::bytes>(path) && !py::hasattr(path, "__fspath__"))
    throw py::type_error(std::string(what) + ": expected a str, bytes or os.PathLike path, got " + typeName(path));
  return os.attr("fsdecode")(os.attr("fspath")(path)).cast<std::string>();
}

/// After the loader refused `path` at its start: OSError's subclass when the path is missing or
/// not a file (FileNotFoundError, NotADirectoryError, PermissionError, IsADirectoryError, with
/// errno, the loader's message and the path), else the loader's ScenarioError.
[[noreturn]] void raiseFileError(const std::string& path, const sim::InputError& e) {
  struct stat st {};
  int err = 0;
  if (::stat(path.c_str(), &st) != 0) {
    err = errno;
  } else if (S_ISDIR(st.st_mode)) {
    err = EISDIR;
  }
  if (err != 0 && e.file == path && e.line == 1 && e.column == 1) {
    py::object error = py::reinterpret_borrow<py::object>(PyExc_OSError)(err, std::string(e.what()), path);
    PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
    throw py::error_already_set();
  }
  raiseInputError(e);
}

// ---- CSV text -> dict of numpy arrays ---------------------------------------------------------

std::string unquote(const std::string& f) {
  if (f.size() < 2 || f.front() != '"' || f.back() != '"') return f;
  std::string out;
  for (std::size_t i = 1; i + 1 < f.size(); ++i) {
    out += f[i];
    if (f[i] == '"' && f[i + 1] == '"') ++i;
  }
  return out;
}

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) {
    v = std::numeric_limits<double>::quiet_NaN();  // summary.csv's empty field: no value
    return true;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Splits CSV text (header + rows, as the program writes it) into named columns of fields.
/// Columns whose fields are all numbers (or empty) become float64 arrays, parsed back exactly
/// (the files hold shortest round-trip decimals); `uav` and `run_id` become int64; the others
/// arrays of str. `skip` names columns to leave out.
std::vector<std::pair<std::string, py::object>> csvColumns(const std::string& text,
                                                           const std::vector<std::string>& skip = {}) {
  std::vector<std::pair<std::string, py::object>> out;
  const std::size_t header_end = text.find('\n');
  if (header_end == std::string::npos) return out;
  const std::vector<std::string> names = sim::splitCsvLine(text.substr(0, header_end));
  std::vector<std::vector<std::string>> fields(names.size());
  std::size_t pos = header_end + 1;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::vector<std::string> row = sim::splitCsvLine(text.substr(pos, end - pos));
    if (row.size() != names.size()) throw std::runtime_error("formation: malformed CSV row: " + text.substr(pos, end - pos));
    for (std::size_t c = 0; c < row.size(); ++c) fields[c].push_back(unquote(row[c]));
    pos = end + 1;
  }
  py::module_ np = py::module_::import("numpy");
  for (std::size_t c = 0; c < names.size(); ++c) {
    const std::string name = unquote(names[c]);
    if (std::find(skip.begin(), skip.end(), name) != skip.end()) continue;
    const auto& col = fields[c];
    const std::size_t n = col.size();
    if (name == "uav" || name == "run_id") {
      py::array_t<long long> a(static_cast<py::ssize_t>(n));
      auto w = a.mutable_unchecked<1>();
      bool ok = true;
      for (std::size_t i = 0; i < n && ok; ++i) {
        long v = 0;
        ok = sim::parseLong(col[i], v);
        w(static_cast<py::ssize_t>(i)) = v;
      }
      if (ok) {
        out.emplace_back(name, std::move(a));
        continue;
      }
    }
    py::array_t<double> a(static_cast<py::ssize_t>(n));
    auto w = a.mutable_unchecked<1>();
    bool numeric = true;
    for (std::size_t i = 0; i < n && numeric; ++i) numeric = parseDouble(col[i], w(static_cast<py::ssize_t>(i)));
    if (numeric) {
      out.emplace_back(name, std::move(a));
    } else {
      py::list items;
      for (const auto& s : col) items.append(s);
      out.emplace_back(name, np.attr("array")(items, py::arg("dtype") = "str"));
    }
  }
  return out;
}

py::dict toDict(const std::vector<std::pair<std::string, py::object>>& columns) {
  py::dict d;
  for (const auto& [k, v] : columns) d[py::str(k)] = v;
  return d;
}

// ---- jobs on threads, the GIL released, Ctrl-C honoured ---------------------------------------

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

/// A count argument (threads, jobs): None for every core, else an integer (a Python int or
/// anything with __index__, not a bool) from 1 to 1024. TypeError for another type, ValueError
/// out of range (checked as a 64-bit value).
unsigned threadCount(const py::object& threads, const char* what) {
  if (threads.is_none()) return std::max(1u, std::thread::hardware_concurrency());
  if (py::isinstance<py::bool_>(threads) || !PyIndex_Check(threads.ptr()))
    throw py::type_error(std::string(what) + ": expected an integer from 1 to 1024 or None, got " + typeName(threads));
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(threads.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long n = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || n < 1 || n > 1024)
    throw py::value_error(std::string(what) + ": expected an integer from 1 to 1024, got " + py::str(index).cast<std::string>());
  return static_cast<unsigned>(n);
}

// ---- YAML trees <-> Python --------------------------------------------------------------------

YAML::Node toYaml(const py::handle& v) {
  if (v.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (py::isinstance<py::bool_>(v)) return YAML::Node(v.cast<bool>() ? "true" : "false");
  if (py::isinstance<py::int_>(v)) return YAML::Node(py::str(v).cast<std::string>());
  if (py::isinstance<py::float_>(v)) return YAML::Node(sim::formatDouble(v.cast<double>()));
  if (py::isinstance<py::str>(v)) return YAML::Node(v.cast<std::string>());
  if (py::isinstance<py::dict>(v)) {
    YAML::Node m(YAML::NodeType::Map);
    for (auto item : v.cast<py::dict>()) m[py::str(item.first).cast<std::string>()] = toYaml(item.second);
    return m;
  }
  if (py::hasattr(v, "tolist")) return toYaml(v.attr("tolist")());  // numpy arrays and scalars
  if (py::isinstance<py::sequence>(v)) {
    YAML::Node s(YAML::NodeType::Sequence);
    for (auto item : v.cast<py::sequence>()) s.push_back(toYaml(item));
    return s;
  }
  throw py::type_error("formation: cannot put a " + py::str(v.get_type()).cast<std::string>() +
                       " into a scenario (numbers, str, bool, lists and dicts only)");
}

py::object fromYaml(const YAML::Node& n) {
  if (!n || n.IsNull()) return py::none();
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (n.Tag() == "!") return py::str(s);  // quoted in the file: a string
    long l = 0;
    if (sim::parseLong(s, l)) return py::int_(l);
    double d = 0;
    if (!s.empty() && parseDouble(s, d)) return py::float_(d);
    if (s == ".nan" || s == ".NaN") return py::float_(std::numeric_limits<double>::quiet_NaN());
    if (s == ".inf" || s == "+.inf") return py::float_(std::numeric_limits<double>::infinity());
    if (s == "-.inf") return py::float_(-std::numeric_limits<double>::infinity());
    if (s == "true" || s == "True") return py::bool_(true);
    if (s == "false" || s == "False") return py::bool_(false);
    return py::str(s);
  }
  if (n.IsSequence()) {
    py::list l;
    for (const auto& item : n) l.append(fromYaml(item));
    return l;
  }
  py::dict d;
  for (auto it = n.begin(); it != n.end(); ++it) d[py::str(it->first.Scalar())] = fromYaml(it->second);
  return d;
}

std::vector<std::string> splitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t dot = key.find('.', pos);
    parts.push_back(key.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos));
    if (dot == std::string::npos) break;
    pos = dot + 1;
  }
  for (const auto& p : parts)
    if (p.empty()) throw py::key_error("'" + key + "' is not a dotted scenario key (e.g. gains.rbf.a)");
  return parts;
}

bool isIndex(const std::string& part, std::size_t& i) {
  long v = 0;
  if (!sim::parseLong(part, v) || v < 0) return false;
  i = static_cast<std::size_t>(v);
  return true;
}

/// The node at a dotted key (list items by index, e.g. formation.offsets.1), or an undefined node.
YAML::Node findKey(const YAML::Node& root, const std::string& key) {
  YAML::Node cur;
  cur.reset(root);
  for (const auto& part : splitKey(key)) {
    const YAML::Node& ccur = cur;  // const access: reading never inserts keys
    std::size_t i = 0;
    if (ccur.IsSequence() && isIndex(part, i)) {
      if (i >= ccur.size()) return YAML::Node(YAML::NodeType::Undefined);
      cur.reset(ccur[i]);
    } else if (ccur.IsMap() && ccur[part]) {
      cur.reset(ccur[part]);
    } else {
      return YAML::Node(YAML::NodeType::Undefined);
    }
  }
  return cur;
}

/// Sets (or with `remove`, deletes) a dotted key of `root`, creating mappings on the way.
void setKey(YAML::Node root, const std::string& key, const YAML::Node& value, bool remove) {
  const std::vector<std::string> parts = splitKey(key);
  YAML::Node cur;
  cur.reset(root);
  std::string path;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    const std::string& part = parts[k];
    path += (k ? "." : "") + part;
    std::size_t i = 0;
    YAML::Node next;
    if (cur.IsSequence()) {
      if (!isIndex(part, i) || i >= cur.size())
        throw py::key_error("'" + path + "': '" + path.substr(0, path.size() - part.size()) + "' is a list of " +
                            std::to_string(cur.size()) + " items; use an index from 0");
      next.reset(cur[i]);
    } else {
      const YAML::Node& ccur = cur;
      const YAML::Node child = ccur[part];
      if (!child || child.IsNull()) {
        if (remove) return;
        cur[part] = YAML::Node(YAML::NodeType::Map);
      } else if (!child.IsMap() && !child.IsSequence()) {
        throw py::key_error("'" + path + "' is a single value in the scenario, so '" + key + "' cannot be set");
      }
      next.reset(cur[part]);
    }
    cur.reset(next);
  }
  std::size_t i = 0;
  if (cur.IsSequence()) {
    if (!isIndex(parts.back(), i) || i >= cur.size())
      throw py::key_error("'" + key + "': a list of " + std::to_string(cur.size()) + " items; use an index from 0");
    if (remove) {
      cur.remove(i);
    } else {
      cur[i] = value;
    }
  } else if (remove) {
    cur.remove(parts.back());
  } else {
    cur[parts.back()] = value;
  }
}

// ---- the Scenario object ----------------------------------------------------------------------

/// The samples a scenario read from its series files (the leader's spline, every series wind
/// component's samples), one (file, 64-bit FNV-1a of the numbers' bytes) per file read: what a
/// pickle compares when it is loaded again, so that a file changed in between is refused.
std::vector<std::pair<std::string, std::uint64_t>> seriesDigests(const sim::Scenario& s) {
  const auto fnv = [](const void* data, std::size_t bytes, std::uint64_t h) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ULL;
    return h;
  };
  constexpr std::uint64_t kBasis = 14695981039346656037ULL;
  std::vector<std::pair<std::string, std::uint64_t>> out;
  if (s.leader.type == sim::LeaderType::series && s.leader.series.spline) {
    const auto& sp = *s.leader.series.spline;
    std::uint64_t h = fnv(sp.t.data(), sp.t.size() * sizeof(double), kBasis);
    h = fnv(sp.coef.data(), sp.coef.size() * sizeof(double), h);
    out.emplace_back(s.leader.series_file, h);
  }
  for (const auto& w : s.wind) {
    if (!w.series) continue;
    std::uint64_t h = fnv(w.series->t.data(), w.series->t.size() * sizeof(double), kBasis);
    h = fnv(w.series->value.data(), w.series->value.size() * sizeof(V3), h);
    out.emplace_back(w.series->source, h);
  }
  return out;
}

/// One edit made from Python: set `key` to `value`, or remove it.
struct Edit {
  std::string key;
  YAML::Node value;
  bool remove = false;
};

bool isBelow(const std::string& key, const std::string& prefix) {
  return key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0 && key[prefix.size()] == '.';
}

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
  YAML::Node build(const Edit* extra) const {
    YAML::Node t = sim::parseYamlDocument(source, file, "a scenario file");
    for (const auto& e : edits) apply(t, e);
    if (extra) apply(t, *extra);
    return t;
  }

  static void apply(YAML::Node& root, const Edit& e) {
    if (!root.IsMap()) {
      if (e.remove) return;
      root.reset(YAML::Node(YAML::NodeType::Map));
    }
    setKey(root, e.key, e.remove ? YAML::Node() : YAML::Clone(e.value), e.remove);
  }

  /// Loads `candidate` and, on success, makes it the scenario; returns the warnings that are
  /// new. Throws sim::InputError (nothing changed).
  std::vector<sim::Warning> accept(const YAML::Node& candidate) {
    std::vector<sim::Warning> w;
    sim::Scenario s = sim::loadScenarioFromNode(candidate, file, w);
    std::vector<sim::Warning> fresh;
    for (const auto& x : w) {
      bool seen = false;
      for (const auto& y : warnings) seen = seen || (y.format() == x.format());
      if (!seen) fresh.push_back(x);
    }
    scenario = std::move(s);
    warnings = std::move(w);
    tree.reset(candidate);
    echoed_valid = false;
    return fresh;
  }

  /// An edit from Python: validated as a whole scenario; on an error nothing changes and the
  /// ScenarioError names the edit's key. New warnings go to Python's warnings.
  void edit(Edit e) {
    const YAML::Node candidate = build(&e);
    std::vector<sim::Warning> fresh;
    try {
      fresh = accept(candidate);
    } catch (const sim::InputError& err) {
      raiseEditError(err, e.key);
    }
    // The earlier edits the new one overwrites are dropped (replaying them would change
    // nothing): the same key set again, or any key below it. A removal at the same key is kept,
    // since removing a list item moves the ones after it.
    std::vector<Edit> kept;
    for (auto& x : edits)
      if (!(isBelow(x.key, e.key) || (x.key == e.key && !x.remove))) kept.push_back(std::move(x));
    edits = std::move(kept);
    edits.push_back(std::move(e));
    emitWarnings(fresh, true);
  }

  static PyScenario fromText(const std::string& text, const py::object& file_name) {
    PyScenario p;
    p.file = fsPath(file_name, "scenario_from_yaml: file");
    p.origin = absolutePath(p.file);
    p.source = text;
    try {
      p.accept(sim::parseYamlDocument(text, p.file, "a scenario file"));
    } catch (const sim::InputError& e) {
      raiseInputError(e);
    }
    emitWarnings(p.warnings, false);
    return p;
  }

  static PyScenario fromFile(const py::object& path_object) {
    PyScenario p;
    p.file = fsPath(path_object, "load_scenario: path");
    p.origin = absolutePath(p.file);
    try {
      sim::loadScenario(p.file, p.warnings);  // the command line's checks and messages, as they are
      p.source = sim::readInputFile(p.file, "scenario file",
                                    [&](const std::string& m) { throw sim::InputError(p.file, 1, 1, m); });
      p.warnings.clear();
      p.accept(sim::parseYamlDocument(p.source, p.file, "a scenario file"));
    } catch (const sim::InputError& e) {
      raiseFileError(p.file, e);
    }
    emitWarnings(p.warnings, false);
    return p;
  }

  std::string echo() const { return sim::scenarioToYaml(scenario); }

  const YAML::Node& echoTree() const {
    if (!echoed_valid) {
      echoed.reset(YAML::Load(echo()));
      // Defaults the echo leaves out to keep older scenarios' scenario.yaml as it was.
      YAML::Node rbf = echoed["gains"]["rbf"];
      if (rbf.IsMap() && !rbf["update"]) rbf["update"] = "per_step";
      echoed_valid = true;
    }
    return echoed;
  }

  py::object get(const std::string& key) const {
    const YAML::Node found = findKey(echoTree(), key);  // every default filled in
    if (found.IsDefined()) return fromYaml(found);
    const YAML::Node given = findKey(tree, key);
    if (given.IsDefined()) return fromYaml(given);
    throw py::key_error("no key '" + key + "' in the scenario " + scenario.name);
  }

  bool contains(const std::string& key) const {
    return findKey(echoTree(), key).IsDefined() || findKey(tree, key).IsDefined();
  }

  /// The keys directly below `key` ("" for the top level): a mapping's keys in order, nothing
  /// for a list or a single value.
  std::vector<std::string> keysBelow(const std::string& key) const {
    std::vector<std::string> out;
    for (const YAML::Node& root : {echoTree(), tree}) {
      const YAML::Node n = key.empty() ? root : findKey(root, key);
      if (!n.IsDefined() || !n.IsMap()) continue;
      for (auto it = n.begin(); it != n.end(); ++it)
        if (it->first.IsScalar() && std::find(out.begin(), out.end(), it->first.Scalar()) == out.end())
          out.push_back(it->first.Scalar());
    }
    return out;
  }

  void set(const std::string& key, const py::handle& value) { edit(Edit{key, toYaml(value), false}); }
  void unset(const std::string& key) { edit(Edit{key, YAML::Node(), true}); }

  py::list warningList() const {
    py::list l;
    for (const auto& w : warnings) l.append(warningText(w, !edits.empty()));
    return l;
  }

  /// `f` absolute against the current folder (as the loader resolves the series files now).
  static std::string absolutePath(const std::string& f) {
    std::error_code ec;
    const std::filesystem::path a = std::filesystem::absolute(f, ec);
    return ec ? f : a.lexically_normal().string();
  }

  // pickle: the text and the edits, replayed on load (validated again, no warnings issued),
  // with the file's absolute path (the series files are read where the pickled scenario read
  // them, whatever the current folder when it is loaded) and the digests of the series samples
  // it read: a series file changed since is refused (ValueError), not silently flown.
  py::tuple state() const {
    py::list e;
    for (const auto& x : edits) e.append(py::make_tuple(x.key, x.remove, x.remove ? std::string() : YAML::Dump(x.value)));
    py::list digests;
    for (const auto& [f, h] : seriesDigests(scenario)) digests.append(py::make_tuple(f, h));
    return py::make_tuple(2, origin.empty() ? file : origin, py::bytes(source), e, digests);
  }

  static PyScenario fromState(const py::tuple& t) {
    const int version = t.size() > 0 && py::isinstance<py::int_>(t[0]) ? t[0].cast<int>() : 0;
    if (!((version == 1 && t.size() == 4) || (version == 2 && t.size() == 5)))
      throw py::value_error("formation.Scenario: not a pickle of this version");
    PyScenario p;
    p.file = t[1].cast<std::string>();
    p.origin = absolutePath(p.file);
    p.source = t[2].cast<std::string>();
    for (auto item : t[3].cast<py::list>()) {
      const auto x = item.cast<py::tuple>();
      Edit e;
      e.key = x[0].cast<std::string>();
      e.remove = x[1].cast<bool>();
      if (!e.remove) e.value = YAML::Load(x[2].cast<std::string>());
      p.edits.push_back(std::move(e));
    }
    try {
      p.accept(p.build(nullptr));
    } catch (const sim::InputError& e) {
      raiseInputError(e);
    }
    if (version == 2) {
      std::vector<std::pair<std::string, std::uint64_t>> pickled;
      for (auto item : t[4].cast<py::list>()) {
        const auto x = item.cast<py::tuple>();
        pickled.emplace_back(x[0].cast<std::string>(), x[1].cast<std::uint64_t>());
      }
      const auto now = seriesDigests(p.scenario);
      for (std::size_t k = 0; k < std::max(now.size(), pickled.size()); ++k) {
        if (k < now.size() && k < pickled.size() && now[k] == pickled[k]) continue;
        const std::string& f = k < pickled.size() ? pickled[k].first : now[k].first;
        throw py::value_error("formation.Scenario: the series file " + sim::printable(f) +
                              " changed since the scenario was pickled (its samples differ); load the scenario "
                              "again to fly the file as it is now");
      }
    }
    return p;
  }
};

// ---- results --------------------------------------------------------------------------------

/// The columns of Result.traces: the trace files' numeric columns (t once), in the files' order.
struct TraceColumn {
  std::string name;
  int file, index;  ///< traceRowNumbers(file, ...)[index]
};
const std::vector<TraceColumn>& traceColumns() {
  static const std::vector<TraceColumn> columns = [] {
    std::vector<TraceColumn> c;
    for (int k = 0; k < 3; ++k) {
      const auto fields = sim::npyTraceFields(k, 1);  // controller, uav, then the numbers
      for (std::size_t j = 2; j < fields.size(); ++j) {
        const std::string& name = fields[j].name;
        bool seen = false;
        for (const auto& x : c) seen = seen || x.name == name;
        if (!seen) c.push_back({name, k, static_cast<int>(j - 2)});
      }
    }
    return c;
  }();
  return columns;
}

/// The (N, 3) arrays of Result.traces beside the per-axis columns: name, first column's name.
const std::vector<std::pair<const char*, const char*>>& traceGroups() {
  static const std::vector<std::pair<const char*, const char*>> groups = {
      {"error", "ex"},       {"disturbance", "dx"}, {"dhat", "dhat_x"},     {"position", "x"},
      {"velocity", "vx"},    {"euler", "phi"},      {"reference", "x_ref"}, {"torque", "tau_phi"}};
  return groups;
}

}  // namespace

TraceBuilder::TraceBuilder(std::size_t capacity)
    : block_({static_cast<py::ssize_t>(traceColumns().size()), static_cast<py::ssize_t>(capacity)}),
      out_(block_.mutable_data()), capacity_(capacity) {}

std::size_t TraceBuilder::columnCount() { return traceColumns().size(); }

void TraceBuilder::sample(const sim::Sample& s) {
  if (n_ == capacity_) throw std::logic_error("formation: more trace samples than room for them");
  const auto& columns = traceColumns();
  double row[3][18];
  for (int k = 0; k < 3; ++k) sim::traceRowNumbers(k, s, row[k]);
  for (std::size_t j = 0; j < columns.size(); ++j) out_[j * capacity_ + n_] = row[columns[j].file][columns[j].index];
  ++n_;
}

py::dict TraceBuilder::finish() {
  const auto& columns = traceColumns();
  const auto c = static_cast<py::ssize_t>(columns.size());
  const auto n = static_cast<py::ssize_t>(n_);
  py::array_t<double> block = block_;
  if (n_ < capacity_) {  // fewer samples than room (a run that stopped early): a compact copy
    block = py::array_t<double>({c, n});
    double* out = block.mutable_data();
    for (py::ssize_t j = 0; j < c; ++j)
      std::memcpy(out + j * n, out_ + static_cast<std::size_t>(j) * capacity_, n_ * sizeof(double));
  }
  py::dict d;
  for (py::ssize_t j = 0; j < c; ++j) d[py::str(columns[static_cast<std::size_t>(j)].name)] = block[py::int_(j)];
  for (const auto& [group, first] : traceGroups()) {
    py::ssize_t j = 0;
    while (j < c && columns[static_cast<std::size_t>(j)].name != first) ++j;
    if (j + 3 > c) throw std::logic_error(std::string("formation: no trace column ") + first);
    d[py::str(group)] = block[py::slice(j, j + 3, 1)].attr("T");
  }
  return d;
}

py::dict tracesOf(const sim::UavRun& run) {
  TraceBuilder b(run.samples.size());
  for (const auto& s : run.samples) b.sample(s);
  return b.finish();
}

namespace {

// A pickled run: the samples and positions as little-endian doubles, field by field.
static_assert(sizeof(sim::Sample) == 30 * sizeof(double),
              "a field was added to sim::Sample: add it to samplesToDoubles/samplesFromDoubles");
constexpr std::size_t kSampleDoubles = 30;

void putV3(double*& p, const V3& v) {
  *p++ = v[0];
  *p++ = v[1];
  *p++ = v[2];
}
V3 getV3(const double*& p) {
  const V3 v(p[0], p[1], p[2]);
  p += 3;
  return v;
}

py::bytes samplesToBytes(const std::vector<sim::Sample>& samples) {
  std::vector<double> v(samples.size() * kSampleDoubles);
  double* p = v.data();
  for (const auto& s : samples) {
    *p++ = s.t;
    putV3(p, s.error);
    putV3(p, s.disturbance);
    putV3(p, s.estimate);
    putV3(p, s.state.position);
    putV3(p, s.state.velocity);
    putV3(p, s.state.euler);
    putV3(p, s.state.euler_rate);
    putV3(p, s.reference);
    *p++ = s.yaw_reference;
    *p++ = s.thrust;
    putV3(p, s.torque);
  }
  return py::bytes(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

std::vector<double> doublesOf(const py::handle& b, std::size_t multiple) {
  const std::string bytes = b.cast<std::string>();
  if (bytes.size() % (multiple * sizeof(double)) != 0) throw py::value_error("formation.Result: a corrupt pickle");
  std::vector<double> v(bytes.size() / sizeof(double));
  std::memcpy(v.data(), bytes.data(), bytes.size());
  return v;
}

std::vector<sim::Sample> samplesFromBytes(const py::handle& b) {
  const std::vector<double> v = doublesOf(b, kSampleDoubles);
  std::vector<sim::Sample> out(v.size() / kSampleDoubles);
  const double* p = v.data();
  for (auto& s : out) {
    s.t = *p++;
    s.error = getV3(p);
    s.disturbance = getV3(p);
    s.estimate = getV3(p);
    s.state.position = getV3(p);
    s.state.velocity = getV3(p);
    s.state.euler = getV3(p);
    s.state.euler_rate = getV3(p);
    s.reference = getV3(p);
    s.yaw_reference = *p++;
    s.thrust = *p++;
    s.torque = getV3(p);
  }
  return out;
}

py::tuple metricsState(const sim::Metrics& m) {
  py::list phases;
  for (const auto& ph : m.phases)
    phases.append(py::make_tuple(ph.samples, ph.sum_e2, ph.sum_e, ph.max_e, ph.e2.sum, ph.e2.scale, ph.e2.ssq));
  return py::make_tuple(m.rmse, m.rmse_settled, m.max_settled, m.dhat_rmse_settled, m.diverged_at, m.samples,
                        m.settled_samples, m.converter_singular_steps, m.thrust_limited_steps, m.solver_warning_steps,
                        m.divergence_reason, m.min_separation, phases, m.tilt_limited_steps, m.rotor_saturated_steps,
                        m.wake_time, m.wake_peak_force, m.safety_active_time, m.safety_max_correction,
                        m.safety_infeasible_steps);
}

sim::Metrics metricsFromState(const py::tuple& t) {
  if (t.size() != 20) throw py::value_error("formation.Result: a corrupt pickle");
  sim::Metrics m;
  m.rmse = t[0].cast<double>();
  m.rmse_settled = t[1].cast<double>();
  m.max_settled = t[2].cast<double>();
  m.dhat_rmse_settled = t[3].cast<double>();
  m.diverged_at = t[4].cast<double>();
  m.samples = t[5].cast<long>();
  m.settled_samples = t[6].cast<long>();
  m.converter_singular_steps = t[7].cast<long>();
  m.thrust_limited_steps = t[8].cast<long>();
  m.solver_warning_steps = t[9].cast<long>();
  m.divergence_reason = t[10].cast<std::string>();
  m.min_separation = t[11].cast<double>();
  for (auto ph : t[12].cast<py::list>()) {
    const auto x = ph.cast<py::tuple>();
    sim::PhaseMetrics pm;
    pm.samples = x[0].cast<long>();
    pm.sum_e2 = x[1].cast<double>();
    pm.sum_e = x[2].cast<double>();
    pm.max_e = x[3].cast<double>();
    pm.e2.sum = x[4].cast<double>();
    pm.e2.scale = x[5].cast<double>();
    pm.e2.ssq = x[6].cast<double>();
    m.phases.push_back(pm);
  }
  m.tilt_limited_steps = t[13].cast<long>();
  m.rotor_saturated_steps = t[14].cast<long>();
  m.wake_time = t[15].cast<double>();
  m.wake_peak_force = t[16].cast<double>();
  m.safety_active_time = t[17].cast<double>();
  m.safety_max_correction = t[18].cast<double>();
  m.safety_infeasible_steps = t[19].cast<long>();
  return m;
}

// A run's clearance to the scene's boxes: the minima per box, the warning and the contact.
py::tuple eventState(const sim::ClearanceEvent& e) { return py::make_tuple(e.box, e.t, e.clearance, e.speed); }
sim::ClearanceEvent eventFromState(const py::tuple& t) {
  if (t.size() != 4) throw py::value_error("formation.Result: a corrupt pickle");
  sim::ClearanceEvent e;
  e.box = t[0].cast<int>();
  e.t = t[1].cast<double>();
  e.clearance = t[2].cast<double>();
  e.speed = t[3].cast<double>();
  return e;
}
py::tuple clearanceState(const sim::UavRun& r) {
  py::list minima;
  for (const auto& c : r.clearance) minima.append(py::make_tuple(c.min_clearance, c.t_min));
  return py::make_tuple(minima, eventState(r.clearance_warning), eventState(r.contact));
}
void clearanceFromState(const py::tuple& t, sim::UavRun& r) {
  if (t.size() != 3) throw py::value_error("formation.Result: a corrupt pickle");
  for (auto item : t[0].cast<py::list>()) {
    const auto x = item.cast<py::tuple>();
    if (x.size() != 2) throw py::value_error("formation.Result: a corrupt pickle");
    r.clearance.push_back({x[0].cast<double>(), x[1].cast<double>()});
  }
  r.clearance_warning = eventFromState(t[1].cast<py::tuple>());
  r.contact = eventFromState(t[2].cast<py::tuple>());
}

struct PyResult {
  sim::Scenario scenario;
  std::shared_ptr<const std::vector<sim::UavRun>> runs;
  bool traces_kept = true;

  const sim::UavRun& find(const std::string& controller, int uav) const {
    for (const auto& r : *runs)
      if (r.controller == controller && r.uav == uav) return r;
    std::string known;
    for (const auto& r : *runs) known += (known.empty() ? "" : ", ") + r.controller + "/" + std::to_string(r.uav);
    throw py::key_error("no run of controller '" + controller + "' on UAV " + std::to_string(uav) +
                        " (UAVs count from 1; runs: " + known + ")");
  }

  py::dict summary() const { return toDict(csvColumns(sim::summaryCsv(*runs))); }

  py::dict traces(const std::string& controller, int uav) const {
    if (!traces_kept) throw py::value_error("formation.run(..., traces=False) kept no traces");
    return tracesOf(find(controller, uav));
  }

  /// The traces through the CSV text (the implementation before traces() read the doubles; kept
  /// for scripts/bench_python.py and the equality test).
  py::dict tracesViaCsv(const std::string& controller, int uav) const {
    if (!traces_kept) throw py::value_error("formation.run(..., traces=False) kept no traces");
    const std::vector<sim::UavRun> one{find(controller, uav)};
    py::dict d;
    for (const auto& [name, text] : sim::traceCsvs(one))
      for (const auto& [column, values] : csvColumns(text, {"controller", "uav"}))
        if (!d.contains(column)) d[py::str(column)] = values;  // t is in every file: kept once
    return d;
  }

  std::string csv(const std::string& name) const {
    if (name == "summary.csv") return sim::summaryCsv(*runs);
    if (name == "phases.csv") return sim::phasesCsv(scenario, *runs);
    if (name == "separation.csv") return sim::separationCsv(scenario, *runs);
    if (name == "clearance.csv" && !scenario.scene.empty()) return sim::clearanceCsv(scenario, *runs);
    if (name == "downwash.csv" && scenario.has_downwash) return sim::downwashCsv(*runs);
    if (name == "safety.csv" && scenario.has_safety_filter) return sim::safetyCsv(*runs);
    if (name == "scenario.yaml") return sim::scenarioToYaml(scenario);
    for (auto& [n, text] : sim::traceCsvs(*runs))
      if (n == name) return text;
    throw py::key_error("no output file '" + name + "'");
  }

  py::dict metrics(const std::string& controller, int uav) const {
    const sim::Metrics& m = find(controller, uav).metrics;
    py::dict d;
    d["rmse"] = m.rmse;
    d["rmse_settled"] = m.rmse_settled;
    d["max_settled"] = m.max_settled;
    d["dhat_rmse_settled"] = m.dhat_rmse_settled;
    d["diverged_at"] = m.diverged_at;
    d["samples"] = m.samples;
    d["settled_samples"] = m.settled_samples;
    d["converter_singular_steps"] = m.converter_singular_steps;
    d["thrust_limited_steps"] = m.thrust_limited_steps;
    d["solver_warning_steps"] = m.solver_warning_steps;
    if (scenario.has_safety_filter) {  // safety.csv's numbers
      d["safety_active_time"] = m.safety_active_time;
      d["safety_max_correction"] = m.safety_max_correction;
      d["safety_infeasible_steps"] = m.safety_infeasible_steps;
    }
    return d;
  }

  // pickle: the scenario as its echo (which reloads to the same run) and every run's doubles
  py::tuple state() const {
    if (!sim::npy::hostIsLittleEndian()) throw py::value_error("formation.Result: pickling needs a little-endian host");
    py::list l;
    for (const auto& r : *runs)
      l.append(py::make_tuple(r.controller, r.uav, samplesToBytes(r.samples),
                              py::bytes(reinterpret_cast<const char*>(r.positions.data()), r.positions.size() * sizeof(V3)),
                              metricsState(r.metrics), clearanceState(r)));
    return py::make_tuple(2, scenario.file, sim::scenarioToYaml(scenario), traces_kept, l);
  }

  static PyResult fromState(const py::tuple& t) {
    if (t.size() != 5 || t[0].cast<int>() != 2) throw py::value_error("formation.Result: not a pickle of this version");
    if (!sim::npy::hostIsLittleEndian()) throw py::value_error("formation.Result: unpickling needs a little-endian host");
    PyResult r;
    std::vector<sim::Warning> ignored;
    const std::string file = t[1].cast<std::string>();
    try {
      r.scenario = sim::loadScenarioFromString(t[2].cast<std::string>(), file, ignored);
    } catch (const sim::InputError& e) {
      raiseInputError(e);
    }
    r.scenario.file = file;
    r.traces_kept = t[3].cast<bool>();
    auto runs = std::make_shared<std::vector<sim::UavRun>>();
    for (auto item : t[4].cast<py::list>()) {
      const auto x = item.cast<py::tuple>();
      if (x.size() != 6) throw py::value_error("formation.Result: a corrupt pickle");
      sim::UavRun u;
      u.controller = x[0].cast<std::string>();
      u.uav = x[1].cast<int>();
      u.samples = samplesFromBytes(x[2]);
      const std::vector<double> p = doublesOf(x[3], 3);
      for (std::size_t i = 0; i + 2 < p.size(); i += 3) u.positions.emplace_back(p[i], p[i + 1], p[i + 2]);
      u.metrics = metricsFromState(x[4].cast<py::tuple>());
      clearanceFromState(x[5].cast<py::tuple>(), u);
      runs->push_back(std::move(u));
    }
    r.runs = std::move(runs);
    return r;
  }
};

PyResult runScenario(const PyScenario& ps, const py::object& controllers, const py::object& threads, bool traces) {
  PyResult res;
  res.scenario = ps.scenario;
  if (!controllers.is_none()) {
    std::string list;
    const auto refuse = [&](const std::string& got) {
      throw py::type_error("controllers: expected a str (comma-separated names), a list of str or None, got " + got);
    };
    if (py::isinstance<py::str>(controllers)) {
      list = controllers.cast<std::string>();
    } else if (py::isinstance<py::iterable>(controllers) && !py::isinstance<py::bytes>(controllers) &&
               !py::isinstance<py::dict>(controllers)) {
      std::vector<std::string> names;
      for (auto item : controllers) {
        if (!py::isinstance<py::str>(item)) refuse("a " + typeName(controllers) + " holding a " + typeName(item));
        names.push_back(item.cast<std::string>());
      }
      list = sim::join(names, ",");
    } else {
      refuse("a " + typeName(controllers));
    }
    if (list.find('\0') != std::string::npos)  // C strings would cut the name (and the message) there
      throw py::value_error("controllers: a controller name holds a NUL byte: '" + sim::printable(list) + "'");
    try {
      res.scenario.controllers = sim::parseControllerList(list, "controllers");
    } catch (const sim::UsageError& e) {  // an argument, not a place in a file: no line or column
      py::object err = scenarioErrorType()(e.message);
      err.attr("file") = py::none();
      err.attr("line") = py::none();
      err.attr("column") = py::none();
      err.attr("message") = e.message;
      err.attr("key") = std::string("controllers");
      PyErr_SetObject(scenarioErrorType().ptr(), err.ptr());
      throw py::error_already_set();
    }
  }
  res.traces_kept = traces;
  // formation_sim's default budget (--max-steps) on the steps, and fly's on the traces held in
  // memory (traces=True), before anything is flown: npy's estimate, exact and without pilot flights.
  const sim::ResourceBudget budget;
  const sim::ResourceEstimate e = sim::estimateResources(res.scenario, sim::TraceFormat::npy);
  const std::string shape = std::to_string(e.runs) + " runs x " + std::to_string(e.runs ? e.steps / e.runs : 0);
  if (e.steps > budget.max_steps)
    throw py::value_error("run: the runs take " + std::to_string(e.steps) + " steps (" + shape + "), above the budget of " +
                          std::to_string(budget.max_steps) + " steps (give a shorter duration or fewer controllers)");
  if (e.work > static_cast<long double>(budget.max_steps)) {  // the mpc's worst case, the boxes, the pairs
    char work[64];
    std::snprintf(work, sizeof work, "about %.3Lg with", e.work);
    std::string advice;
    if (e.mpc_weight > 1) advice += "lower gains.mpc.horizon or max_iterations, ";
    if (e.box_work > 0) advice += "use fewer scene.boxes or attitude_substeps, ";
    if (e.pair_work > 0) advice += "fly fewer UAVs with plant.downwash, ";
    if (e.safety_work > 0) advice += "fly fewer UAVs with safety.filter, ";
    throw py::value_error("run: the runs take " + std::to_string(e.steps) + " steps (" + shape + "), " + work + " " +
                          sim::workParts(res.scenario, e) + ", above the budget of " +
                          std::to_string(budget.max_steps) + " steps (" + advice + "or give a shorter duration)");
  }
  if (traces && e.trace_memory > budget.max_output_bytes)
    throw py::value_error("run: the traces would take " + sim::byteText(e.trace_memory) + " of memory (" +
                          std::to_string(e.runs) + " runs x " + std::to_string(e.runs ? e.samples / e.runs : 0) +
                          " samples), above the budget of " + sim::byteText(budget.max_output_bytes) +
                          " (give a larger output_dt or a shorter duration, or run with traces=False)");
  auto runs = std::make_shared<std::vector<sim::UavRun>>();
  sim::RunOptions options;
  options.keep_traces = traces;
  options.threads = threadCount(threads, "threads");
  runWatched([&](const std::atomic<bool>& stop) {
    options.stop = &stop;
    *runs = sim::runScenario(res.scenario, options);  // formation_sim's runner, as it is
  });
  res.runs = std::move(runs);
  return res;
}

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

const sim::Scenario& scenarioOf(py::handle scenario, const char* what) {
  if (!py::isinstance<PyScenario>(scenario))
    throw py::type_error(std::string(what) + ": expected a formation.Scenario (formation.load_scenario), got a " +
                         typeName(scenario));
  return scenario.cast<const PyScenario&>().scenario;
}

// Library hooks of a scenario (controllers.cpp): the model, leader and wind formation_sim flies.
py::object scenarioUavModel(const sim::Scenario& s, const std::string& controller);

void bindProgram(py::module_& m) {
  g_error_type = new py::object(py::reinterpret_borrow<py::object>(
      py::exception<sim::InputError>(m, "ScenarioError", PyExc_ValueError)));
  g_error_type->attr("__module__") = "formation";  // shown as formation.ScenarioError in tracebacks
  g_error_type->attr("__doc__") =
      "A bad scenario or batch file, or a rejected edit (a ValueError). From a file: str(e) is\n"
      "`FILE:LINE:COLUMN: error: WHAT`, as formation_sim prints it; the attributes file, line, column\n"
      "(1-based), message (WHAT) give the parts and key is None. From an edit made in Python\n"
      "(set, unset, item or attribute assignment): str(e) is `<python>:KEY: error: WHAT`, file is\n"
      "'<python>', key the dotted key of the edit, line and column None; when WHAT is about another\n"
      "node of the file (a key the edit conflicts with), its FILE:LINE:COLUMN follows in parentheses.";
  for (const char* a : {"file", "line", "column", "message", "key"}) g_error_type->attr(a) = py::none();
  g_warning_type = new py::object(py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("formation.ScenarioWarning",
                                "A loader warning (a valid but physically questionable scenario or batch), issued\n"
                                "through warnings.warn: str(w) is `FILE:LINE:COLUMN: warning: WHAT` (`<python>: warning:\n"
                                "WHAT` for a value set from Python); attributes file, line, column (None for `<python>`),\n"
                                "message.",
                                PyExc_UserWarning, nullptr)));
  for (const char* a : {"file", "line", "column", "message"}) g_warning_type->attr(a) = py::none();
  m.attr("ScenarioWarning") = *g_warning_type;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const sim::InputError& e) {
      setInputError(e);
    } catch (const py::cast_error& e) {  // a value of the wrong type reached a C++ conversion
      PyErr_SetString(PyExc_TypeError, e.what());
    }
  });

  const auto copyOf = [](const PyScenario& p) { return PyScenario(p); };
  py::class_<PyScenario>(m, "Scenario",
                         "A scenario (INTERFACES.md \"Scenario file\"), loaded and validated by formation_sim's strict\n"
                         "loader. Keys are dotted paths of the file (`gains.rbf.a`, `formation.offsets.1`): read them with\n"
                         "get(key) or scenario[key] (every default filled in, as scenario.yaml echoes them), change them\n"
                         "with set(key, value), scenario[key] = value or attribute style (scenario.gains.rbf.a = 0.1;\n"
                         "attribute reads give numeric lists as numpy arrays). Every change is validated again by the\n"
                         "same loader; a rejected one raises ScenarioError naming the key (`<python>:KEY: ...`) and leaves\n"
                         "the scenario as it was. Any key the loader knows can be set, including keys added after this\n"
                         "module was written. Scenarios pickle (multiprocessing) and copy.")
      .def("get", &PyScenario::get, py::arg("key"),
           "The value of a dotted key: numbers, str, bool, lists and dicts. Keys the file leaves out read as\n"
           "their defaults. KeyError if the scenario has no such key.")
      .def("set", &PyScenario::set, py::arg("key"), py::arg("value"),
           "Sets a dotted key (creating mappings on the way; list items by index) and validates the\n"
           "scenario again. Raises ScenarioError (nothing changed) if the loader rejects it, TypeError for\n"
           "a value that is not a number, str, bool, None, list, dict or numpy array.")
      .def("unset", &PyScenario::unset, py::arg("key"),
           "Removes a key from the scenario (it takes its default again) and validates it.")
      .def("keys", [](const PyScenario& p, const std::string& key) { return p.keysBelow(key); }, py::arg("key") = "",
           "The keys directly below a dotted key (the top level by default): the echo's (every default)\n"
           "and the file's, in order; empty for a list or a single value.")
      .def("__getitem__", &PyScenario::get, py::arg("key"))
      .def("__setitem__", &PyScenario::set, py::arg("key"), py::arg("value"))
      .def("__delitem__", &PyScenario::unset, py::arg("key"))
      .def("__contains__", &PyScenario::contains, py::arg("key"))
      .def("copy", copyOf, "An independent copy (edits of one do not change the other).")
      .def("__copy__", copyOf)
      .def("__deepcopy__", [](const PyScenario& p, const py::object&) { return PyScenario(p); }, py::arg("memo"))
      .def(py::pickle([](const PyScenario& p) { return p.state(); },
                      [](const py::tuple& t) { return PyScenario::fromState(t); }))
      .def("to_dict", [](const PyScenario& p) { return fromYaml(p.echoTree()); },
           "The whole scenario as nested dicts, every default filled in.")
      .def_property_readonly("yaml", &PyScenario::echo,
                             "The scenario as YAML, every default filled in: the scenario.yaml formation_sim writes.")
      .def_property_readonly("source_yaml", [](const PyScenario& p) { return YAML::Dump(p.tree); },
                             "The YAML tree as loaded plus the edits (what the loader validates).")
      .def_property_readonly("file", [](const PyScenario& p) { return p.file; }, "Where it was loaded from.")
      .def_property_readonly("name", [](const PyScenario& p) { return p.scenario.name; }, "The key name.")
      .def_property_readonly("controllers", [](const PyScenario& p) { return p.scenario.controllers; },
                             "The key controllers: what run() flies by default.")
      .def_property_readonly("uav_count", [](const PyScenario& p) { return p.scenario.uavCount(); })
      .def_property_readonly("steps", [](const PyScenario& p) { return p.scenario.steps(); },
                             "Number of position-loop steps, duration / dt.")
      .def_property_readonly("output_stride", [](const PyScenario& p) { return p.scenario.outputStride(); },
                             "output_dt / dt: a sample every output_stride steps.")
      .def_property_readonly("warnings", &PyScenario::warningList,
                             "The loader's warnings (`FILE:LINE:COLUMN: warning: ...`): valid but questionable. Each\n"
                             "was also issued once through warnings.warn as a formation.ScenarioWarning.")
      // Library hooks: what formation_sim flies, for loops written in Python.
      .def("uav_model", [](const PyScenario& p, const std::string& c) { return scenarioUavModel(p.scenario, c); },
           py::arg("controller"),
           "The closed-loop model (vehicle, plant, gains, dt) formation_sim flies with `controller`, its\n"
           "defaults derived.")
      .def("leader_trajectory", [](const PyScenario& p) { return p.scenario.leader.build(); },
           "The virtual leader's trajectory (a SpiralTrajectory, HarmonicTrajectory, WaypointTrajectory or\n"
           "HoverTrajectory): leader_trajectory()(t) is the LeaderSample at t.")
      .def("wind_model", [](const PyScenario& p) { return Wind<double>{p.scenario.wind}; },
           "The wind (a Wind): wind_model()(t) is the force at t [N].")
      .def("offset", [](const PyScenario& p, std::size_t i) {
        if (i >= p.scenario.uavCount()) throw py::index_error("UAV index out of range (0-based)");
        return p.scenario.offsets[i];
      }, py::arg("uav"), "Delta_i of UAV `uav` (0-based), leader frame [m] (eq. 3).")
      .def("initial_state", [](const PyScenario& p, std::size_t i) {
        if (i >= p.scenario.uavCount()) throw py::index_error("UAV index out of range (0-based)");
        QuadrotorState<double> x0;
        x0.position = p.scenario.initial_positions[i];
        x0.euler.z() = p.scenario.initial_yaws[i];
        return x0;
      }, py::arg("uav"), "UAV `uav`'s (0-based) initial state: position and yaw from the file, at rest.")
      .def("formation_schedule", [](const PyScenario& p) { return p.scenario.formationSchedule(); },
           "The offsets over time (formation.offsets and formation.schedule), a FormationSchedule:\n"
           "follower_reference(leader(t), schedule.offset(i, t)) is the reference formation_sim flies.")
      .def("uav_seed", [](const PyScenario& p, std::size_t i) { return deriveSeed(p.scenario.seed, i); }, py::arg("uav"),
           "The seed of UAV `uav`'s (0-based) controller: derive_seed(seed, uav).")
      .def("__repr__", [](const PyScenario& p) {
        return "<formation.Scenario " + p.scenario.name + ": " + std::to_string(p.scenario.uavCount()) + " UAV(s), " +
               sim::formatDouble(p.scenario.duration) + " s, controllers " + sim::join(p.scenario.controllers) + ">";
      });

  m.def("load_scenario", &PyScenario::fromFile, py::arg("path"),
        "Loads a scenario file (str or os.PathLike) with formation_sim's strict loader. Raises\n"
        "FileNotFoundError (or another OSError: IsADirectoryError, NotADirectoryError) when there is no\n"
        "file to read, ScenarioError (`FILE:LINE:COLUMN: error: WHAT`, with file, line, column\n"
        "attributes) on bad input; the loader's warnings go to warnings.warn (formation.ScenarioWarning).");
  m.def("scenario_from_yaml", &PyScenario::fromText, py::arg("text"), py::arg("file") = "<string>",
        "A scenario from YAML text; `file` names it in error messages.");

  py::class_<PyResult>(m, "Result",
                       "What formation.run returns: the runs of every controller on every UAV, with the numbers\n"
                       "formation_sim writes, bit for bit. Results pickle (multiprocessing).")
      .def_property_readonly("summary", &PyResult::summary,
                             "summary.csv as a dict: column name -> numpy array, rows in summary.csv's order\n"
                             "(controller, then UAV). Empty fields of the file (no estimator, no divergence) are NaN.")
      .def("traces", &PyResult::traces, py::arg("controller"), py::arg("uav"),
           "The traces of one run (`uav` counts from 1, as in the files) as a dict of numpy arrays, the\n"
           "doubles formation_sim writes (bit for bit the numbers of its files): the columns of errors.csv,\n"
           "disturbance.csv and states.csv without controller and uav (t once): t [s]; ex, ey, ez, norm [m];\n"
           "dx, dy, dz, dhat_x, dhat_y, dhat_z [N]; x, y, z [m], vx, vy, vz [m/s], phi, theta, psi [rad],\n"
           "x_ref, y_ref, z_ref [m], psi_ref [rad], ft [N], tau_phi, tau_theta, tau_psi [N m]; and beside\n"
           "them (N, 3) arrays of the same numbers (views, no copy): error (ex, ey, ez), disturbance\n"
           "(dx, dy, dz), dhat (dhat_x, dhat_y, dhat_z), position (x, y, z), velocity (vx, vy, vz), euler\n"
           "(phi, theta, psi), reference (x_ref, y_ref, z_ref), torque (tau_phi, tau_theta, tau_psi).")
      .def("_traces_via_csv", &PyResult::tracesViaCsv, py::arg("controller"), py::arg("uav"),
           "traces() as it was made before: the CSV text written and parsed back (per-axis columns only;\n"
           "for the benchmark and the tests).")
      .def("metrics", &PyResult::metrics, py::arg("controller"), py::arg("uav"),
           "One run's metrics, with the step counts formation_sim notes (thrust clamped, converter\n"
           "singular, solver at its cap).")
      .def("csv", &PyResult::csv, py::arg("name"),
           "The text of one output file as formation_sim writes it: errors.csv, disturbance.csv,\n"
           "states.csv, summary.csv, phases.csv, separation.csv, scenario.yaml, downwash.csv (with\n"
           "plant.downwash), safety.csv (with safety.filter), or clearance.csv (a scene with boxes).")
      .def_property_readonly("phases", [](const PyResult& r) { return toDict(csvColumns(sim::phasesCsv(r.scenario, *r.runs))); },
                             "phases.csv as a dict: column -> numpy array (per controller, UAV and phase).")
      .def("write", [](const PyResult& r, const py::object& dir, bool separation) {
        const std::string path = fsPath(dir, "write: dir");
        try {
          sim::writeOutputs(path, r.scenario, *r.runs, separation);
        } catch (const sim::OutputError& e) {  // with its errno: OSError's subclass for it (ENOSPC: OSError)
          if (e.error_number != 0) {
            py::object error = py::reinterpret_borrow<py::object>(PyExc_OSError)(e.error_number, std::string(e.what()));
            PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
            throw py::error_already_set();
          }
          PyErr_SetString(PyExc_OSError, e.what());
          throw py::error_already_set();
        } catch (const std::runtime_error& e) {  // the folder cannot be made or written
          PyErr_SetString(PyExc_OSError, e.what());
          throw py::error_already_set();
        }
      }, py::arg("dir"), py::arg("separation") = false,
           "Writes formation_sim's output files into `dir` (str or os.PathLike; the same bytes;\n"
           "separation: also separation.csv, as --separation). OSError when it cannot.")
      .def_property_readonly("runs", [](const PyResult& r) {
        py::list l;
        for (const auto& x : *r.runs) l.append(py::make_tuple(x.controller, x.uav));
        return l;
      }, "(controller, uav) of each run, in summary order.")
      .def_property_readonly("diverged", [](const PyResult& r) {
        for (const auto& x : *r.runs)
          if (x.diverged()) return true;
        return false;
      }, "Whether any run diverged (formation_sim then exits with status 3).")
      .def_property_readonly("scenario_yaml", [](const PyResult& r) { return sim::scenarioToYaml(r.scenario); })
      .def(py::pickle([](const PyResult& r) { return r.state(); }, [](const py::tuple& t) { return PyResult::fromState(t); }))
      .def("__repr__", [](const PyResult& r) {
        return "<formation.Result " + r.scenario.name + ": " + std::to_string(r.runs->size()) + " run(s)>";
      });

  m.def("run", &runScenario, py::arg("scenario"), py::arg("controllers") = py::none(), py::arg("threads") = py::none(),
        py::arg("traces") = true,
        "Runs every controller of the scenario (or of `controllers`: a list or a comma-separated str) on\n"
        "every UAV, on `threads` threads (an int from 1 to 1024; default None: all cores; the numbers do\n"
        "not depend on it), the GIL released. Ctrl-C stops it (KeyboardInterrupt once the UAV runs under\n"
        "way end). Returns a Result. TypeError for arguments of the wrong type, ValueError (ScenarioError\n"
        "for an unknown controller) for bad values.");
  m.def("run_batch", &runBatch, py::arg("path"), py::arg("jobs") = py::none(), py::arg("shard") = py::none(),
        "Runs a batch file (str or os.PathLike; formation_sim batch) in memory on `jobs` threads, or the\n"
        "shard 'I/N' (or (I, N)) of it. Returns a dict: runs (runs.csv as column -> numpy array), aggregate\n"
        "(aggregate.csv likewise; None for a shard), runs_csv and aggregate_csv (the files' text, as\n"
        "formation_sim writes them), name, hash, warnings (also issued through warnings.warn). Raises\n"
        "FileNotFoundError when there is no batch file, ScenarioError on a bad one.");
  m.def("known_controllers", &sim::allControllers,
        "Every controller formation_sim knows: the default set (default_controllers()), then the\n"
        "robust ones (rbf_bsmc_robust, bsmc_dob).");
  m.def("default_controllers", &sim::knownControllers,
        "The controllers a scenario that names none runs (the paper's four), in order.");
  m.def("parse_csv", [](const std::string& text) { return toDict(csvColumns(text)); }, py::arg("text"),
        "Parses CSV text as the module reads formation_sim's files: column -> numpy array.");
}

}  // namespace formation::python
