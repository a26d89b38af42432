// The Python module's program level: its error and warning types, path and count arguments,
// CSV text as numpy arrays and YAML trees <-> Python (program.hpp).
#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "batch.hpp"
#include "program.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

namespace formation::python {

namespace {

// ---- exceptions, warnings, paths and argument types --------------------------------------------

// Created once by bindErrorTypes; live as long as the module (never freed: interpreter shutdown).
py::object* g_error_type = nullptr;
py::object* g_warning_type = nullptr;

/// Where a message from an edit made from Python says it comes from (as a file name would).
constexpr const char* kPythonOrigin = "<python>";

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

/// Refuses a key with an empty part ("gains..a", ".a"): py::key_error.
void checkKey(const std::string& key) {
  for (const auto& p : sim::splitAt(key, '.'))
    if (p.empty()) throw py::key_error("'" + key + "' is not a dotted scenario key (e.g. gains.rbf.a)");
}

}  // namespace

py::object& scenarioErrorType() {
  if (!g_error_type) throw std::logic_error("formation._core: ScenarioError used before the module was set up");
  return *g_error_type;
}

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

void bindErrorTypes(py::module_& m) {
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

/// Splits CSV text (header + rows, as the program writes it) into named columns of fields.
/// Columns whose fields are all numbers (or empty) become float64 arrays, parsed back exactly
/// (the files hold shortest round-trip decimals); `uav` and `run_id` become int64; the others
/// arrays of str. `skip` names columns to leave out.
std::vector<std::pair<std::string, py::object>> csvColumns(const std::string& text,
                                                           const std::vector<std::string>& skip) {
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

/// The node at a dotted key (list items by index, e.g. formation.offsets.1), or an undefined node.
YAML::Node findKey(const YAML::Node& root, const std::string& key) {
  checkKey(key);
  return sim::findDotted(root, key);
}

/// Sets (or with `remove`, deletes) a dotted key of `root`, creating mappings on the way.
void setKey(YAML::Node root, const std::string& key, const YAML::Node& value, bool remove) {
  checkKey(key);
  const std::string error = sim::editDotted(root, key, remove ? nullptr : &value, true);
  if (!error.empty()) throw py::key_error(error);
}

}  // namespace formation::python
