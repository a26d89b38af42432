// The Python module's formation.Result and run: every controller of a scenario flown on every
// UAV with formation_sim's numbers, the traces as numpy arrays (program.hpp).
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <sstream>

#include "budget.hpp"
#include "output.hpp"
#include "program.hpp"
#include "separation.hpp"
#include "simulation.hpp"
#include "text.hpp"
#include "traces.hpp"

namespace formation::python {

using V3 = Vec3<double>;

namespace {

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

py::tuple linkState(const sim::LinkMetrics& l) {
  return py::make_tuple(l.present, l.sent, l.received, l.lost, l.uses, l.age_sum, l.max_age);
}
sim::LinkMetrics linkFromState(const py::tuple& t) {
  if (t.size() != 7) throw py::value_error("formation.Result: a corrupt pickle");
  sim::LinkMetrics l;
  l.present = t[0].cast<bool>();
  l.sent = t[1].cast<long>();
  l.received = t[2].cast<long>();
  l.lost = t[3].cast<long>();
  l.uses = t[4].cast<long>();
  l.age_sum = t[5].cast<double>();
  l.max_age = t[6].cast<double>();
  return l;
}

py::tuple metricsState(const sim::Metrics& m) {
  py::list phases;
  for (const auto& ph : m.phases)
    phases.append(py::make_tuple(ph.samples, ph.sum_e2, ph.sum_e, ph.max_e, ph.e2.sum, ph.e2.scale, ph.e2.ssq));
  return py::make_tuple(m.rmse, m.rmse_settled, m.max_settled, m.dhat_rmse_settled, m.diverged_at, m.samples,
                        m.settled_samples, m.converter_singular_steps, m.thrust_limited_steps, m.solver_warning_steps,
                        m.divergence_reason, m.min_separation, phases, m.tilt_limited_steps, m.rotor_saturated_steps,
                        m.wake_time, m.wake_peak_force, m.safety_active_time, m.safety_max_correction,
                        m.safety_infeasible_steps, linkState(m.leader_link), linkState(m.neighbour_link), m.shape_rmse,
                        m.shape_max, m.lost_at, m.reassigned_at, m.final_slot);
}

sim::Metrics metricsFromState(const py::tuple& t) {
  if (t.size() != 20 && t.size() != 27) throw py::value_error("formation.Result: a corrupt pickle");  // 20: before the network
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
  if (t.size() == 20) return m;
  m.leader_link = linkFromState(t[20].cast<py::tuple>());
  m.neighbour_link = linkFromState(t[21].cast<py::tuple>());
  m.shape_rmse = t[22].cast<double>();
  m.shape_max = t[23].cast<double>();
  m.lost_at = t[24].cast<double>();
  m.reassigned_at = t[25].cast<double>();
  m.final_slot = t[26].cast<int>();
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
    if (name == "network.csv" && scenario.hasNetworkOutputs()) return sim::networkCsv(*runs);
    if (name == "formation.csv" && scenario.hasNetworkOutputs()) return sim::formationCsv(*runs);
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
    if (scenario.hasNetworkOutputs()) {  // network.csv's and formation.csv's numbers
      const auto link = [](const sim::LinkMetrics& l) {
        py::dict x;
        x["sent"] = l.sent;
        x["received"] = l.received;
        x["lost"] = l.lost;
        x["mean_age"] = l.meanAge();
        x["max_age"] = l.uses > 0 ? l.max_age : std::nan("");
        return x;
      };
      if (m.leader_link.present) d["leader_link"] = link(m.leader_link);
      if (m.neighbour_link.present) d["neighbour_link"] = link(m.neighbour_link);
      d["shape_rmse"] = m.shape_rmse;
      d["shape_max"] = m.shape_max;
      d["lost_at"] = m.lost_at;
      d["reassigned_at"] = m.reassigned_at;
      d["slot"] = m.final_slot;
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
    if (e.message_work > 0) advice += "fly fewer UAVs or lower the rates of network's links, ";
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

}  // namespace

void bindResults(py::module_& m) {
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
           "traces() made through CSV text: the text written and parsed back (per-axis columns only;\n"
           "for the benchmark and the tests).")
      .def("metrics", &PyResult::metrics, py::arg("controller"), py::arg("uav"),
           "One run's metrics, with the step counts formation_sim notes (thrust clamped, converter\n"
           "singular, solver at its cap).")
      .def("csv", &PyResult::csv, py::arg("name"),
           "The text of one output file as formation_sim writes it: errors.csv, disturbance.csv,\n"
           "states.csv, summary.csv, phases.csv, separation.csv, scenario.yaml, downwash.csv (with\n"
           "plant.downwash), safety.csv (with safety.filter), network.csv and formation.csv (with a network,\n"
           "coupling or faults), or clearance.csv (a scene with boxes).")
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
}

}  // namespace formation::python
