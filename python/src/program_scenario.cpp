// The Python module's formation.Scenario: a scenario file, the edits made from Python and the
// scenario the strict loader made of both (program.hpp).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>

#include "program.hpp"
#include "scenario.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

namespace formation::python {

using V3 = Vec3<double>;

// Library hooks of a scenario (controllers.cpp): the model, leader and wind formation_sim flies.
py::object scenarioUavModel(const sim::Scenario& s, const std::string& controller);

namespace {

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

bool isBelow(const std::string& key, const std::string& prefix) {
  return key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0 && key[prefix.size()] == '.';
}

}  // namespace

YAML::Node PyScenario::build(const Edit* extra) const {
  YAML::Node t = sim::parseYamlDocument(source, file, "a scenario file");
  for (const auto& e : edits) apply(t, e);
  if (extra) apply(t, *extra);
  return t;
}

void PyScenario::apply(YAML::Node& root, const Edit& e) {
  if (!root.IsMap()) {
    if (e.remove) return;
    root.reset(YAML::Node(YAML::NodeType::Map));
  }
  setKey(root, e.key, e.remove ? YAML::Node() : YAML::Clone(e.value), e.remove);
}

std::vector<sim::Warning> PyScenario::accept(const YAML::Node& candidate) {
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

void PyScenario::edit(Edit e) {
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

PyScenario PyScenario::fromText(const std::string& text, const py::object& file_name) {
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

PyScenario PyScenario::fromFile(const py::object& path_object) {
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

std::string PyScenario::echo() const { return sim::scenarioToYaml(scenario); }

const YAML::Node& PyScenario::echoTree() const {
  if (!echoed_valid) {
    echoed.reset(YAML::Load(echo()));
    // A default the echo leaves out (it writes gains.rbf.update only when per_stage): per_step.
    YAML::Node rbf = echoed["gains"]["rbf"];
    if (rbf.IsMap() && !rbf["update"]) rbf["update"] = "per_step";
    echoed_valid = true;
  }
  return echoed;
}

py::object PyScenario::get(const std::string& key) const {
  const YAML::Node found = findKey(echoTree(), key);  // every default filled in
  if (found.IsDefined()) return fromYaml(found);
  const YAML::Node given = findKey(tree, key);
  if (given.IsDefined()) return fromYaml(given);
  throw py::key_error("no key '" + key + "' in the scenario " + scenario.name);
}

bool PyScenario::contains(const std::string& key) const {
  return findKey(echoTree(), key).IsDefined() || findKey(tree, key).IsDefined();
}

std::vector<std::string> PyScenario::keysBelow(const std::string& key) const {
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

void PyScenario::set(const std::string& key, const py::handle& value) { edit(Edit{key, toYaml(value), false}); }

void PyScenario::unset(const std::string& key) { edit(Edit{key, YAML::Node(), true}); }

py::list PyScenario::warningList() const {
  py::list l;
  for (const auto& w : warnings) l.append(warningText(w, !edits.empty()));
  return l;
}

std::string PyScenario::absolutePath(const std::string& f) {
  std::error_code ec;
  const std::filesystem::path a = std::filesystem::absolute(f, ec);
  return ec ? f : a.lexically_normal().string();
}

py::tuple PyScenario::state() const {
  py::list e;
  for (const auto& x : edits) e.append(py::make_tuple(x.key, x.remove, x.remove ? std::string() : YAML::Dump(x.value)));
  py::list digests;
  for (const auto& [f, h] : seriesDigests(scenario)) digests.append(py::make_tuple(f, h));
  return py::make_tuple(2, origin.empty() ? file : origin, py::bytes(source), e, digests);
}

PyScenario PyScenario::fromState(const py::tuple& t) {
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

const sim::Scenario& scenarioOf(py::handle scenario, const char* what) {
  if (!py::isinstance<PyScenario>(scenario))
    throw py::type_error(std::string(what) + ": expected a formation.Scenario (formation.load_scenario), got a " +
                         typeName(scenario));
  return scenario.cast<const PyScenario&>().scenario;
}

void bindScenario(py::module_& m) {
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
}

}  // namespace formation::python
