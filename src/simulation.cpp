#include "simulation.hpp"

#include "formation_network.hpp"
#include "run_recorder.hpp"
#include "safety_neighbours.hpp"
#include "separation.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace formation::sim {

namespace {

// One UAV flown on its own with the closed loop's step.
template <class C>
UavRun fly(const Scenario& s, std::size_t i, bool keep_traces, SampleSink* sink) {
  UavModel<C> model = uavModelFor<C>(s);
  const LeaderTrajectory<double> leader = s.leader.build();
  // The components acting on this UAV (all of them unless a component names its `uavs`); a
  // series component's samples are shared, not copied. operator() leaves air velocity out.
  const Wind<double> wind = Wind<double>{s.wind}.forUav(i);
  model.air = wind.airPart();
  QuadrotorState<double> x0;
  x0.position = s.initial_positions[i];
  x0.euler.z() = s.initial_yaws[i];
  UavData<C> data = makeUavData(model, x0, deriveSeed(s.seed, i));
  const FormationSchedule<double> schedule = s.formationSchedule();
  RunRecorder rec(s, C::name, i, C::has_estimator, keep_traces, sink);
  rec.observe(data.state, 0.0);
  const auto after_substep = [&rec](const VehicleData<double>& vd, double t_end) {
    rec.observe(vd.state, t_end);
  };
  const long steps = s.steps(), stride = s.outputStride();
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * s.dt;
    const FollowerReference<double> ref =
        followerReference(evaluate(leader, t), schedule.offset(i, t));
    if (!rec.beforeStep(t, data.state, ref)) break;
    if (!rec.afterStep(t, step(model, data, ref, wind, t, after_substep))) break;
    if (k % stride != 0) continue;
    const V3 d =
        model.physical() ? data.plant.disturbance : wind(t);  // with drag: the force felt at t
    const V3 dhat = C::has_estimator ? V3(s.vehicle.mass * data.position_output.D_hat) : V3::Zero();
    rec.sample(t, ref, d, dhat, data.input);
  }
  return rec.finish();
}

// The force wind of one UAV flown with the others (flyTogether): the scenario's force wind plus
// the wake's force, held over the substep; exactly the scenario's wind outside every wake.
struct WakeWind {
  const Wind<double>& wind;
  const V3& wake;
  bool on;
  V3 operator()(double t) const { return on ? V3(wind(t) + wake) : V3(wind(t)); }
};

// Every UAV of one controller flown together under each other's downwash (plant.downwash): the
// closed loop of `step`, its position loop written with the calls of controller.hpp and its
// substeps the same closedLoopSubstep as `step`'s (closed_loop.hpp), so that all UAVs advance
// one substep at a time. At each substep's start the wake's force on every UAV is computed from every UAV's
// state and realised thrust (DownwashField), then each UAV is advanced under it: the field does
// not depend on the order of the updates. A UAV whose run stops (diverged) leaves the field.
// UAV i's run goes to runs[i]; its samples are kept when keep[i], or sent to sinks[i] when set.
// `stop` (RunOptions::stop), when set and true, ends the flight at the next step: one job holds
// every UAV of a controller for the whole duration, so it is checked per step, not per job.
// With a network, coupling or faults (FormationNetwork, formation_network.hpp) each step starts
// with the faults and the leader link, and every UAV's command waits for every UAV's
// measurement and the neighbour links' exchange; without them each UAV's command follows its
// own measurement, as it always has.
template <class C> class FlightTogether {
 public:
  FlightTogether(const Scenario& s, const std::vector<char>& keep,
                 const std::vector<SampleSink*>& sinks)
      : s_(s),
        model_(uavModelFor<C>(s)),
        cm_(controllerModel(model_)),  // the same for every UAV (the air is the vehicle's)
        leader_(s.leader.build()),
        schedule_(s.formationSchedule()),
        n_(s.uavCount()),
        substeps_(model_.plant.attitude_substeps),
        h_(substep(model_)),
        stride_(s.outputStride()),
        flying_(n_, 1),
        ref_(n_),
        report_(n_),
        measured_(n_, nullptr),
        commanded_(n_, V3::Zero()),
        wake_substeps_(n_, 0),
        peak_(n_, 0.0),
        field_(n_),
        safety_(s),                    // safety.filter: what each UAV avoids
        net_(s, leader_, schedule_) {  // a network, coupling or faults (off without)
    // Per UAV, as fly() has them: the wind components acting on it (a series component's samples
    // shared, not copied; operator() leaves air velocity out) and its vehicle with their air part.
    wind_.reserve(n_);
    vm_.reserve(n_);
    data_.reserve(n_);
    rec_.reserve(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      UavModel<C> own = model_;
      wind_.push_back(Wind<double>{s.wind}.forUav(i));
      own.air = wind_[i].airPart();
      vm_.push_back(vehicleModel(own));
      QuadrotorState<double> x0;
      x0.position = s.initial_positions[i];
      x0.euler.z() = s.initial_yaws[i];
      data_.push_back(makeUavData(own, x0, deriveSeed(s.seed, i)));
      rec_.emplace_back(s, C::name, i, C::has_estimator, keep[i] != 0, sinks[i]);
      rec_[i].observe(data_[i].state, 0.0);
    }
  }

  /// Step k at t: the position loop of every UAV still flying, then its substeps and the step's
  /// end. False when no UAV flies any more.
  bool step(long k, double t) {
    if (!positionLoops(k, t)) return false;
    for (int sub = 0; sub < substeps_; ++sub) advanceSubstep(t, sub);
    endStep(k, t);
    return true;
  }

  /// Every UAV's run into runs[i].
  void finish(UavRun* runs) {
    for (std::size_t i = 0; i < n_; ++i) {
      runs[i] = rec_[i].finish();
      runs[i].metrics.wake_time = static_cast<double>(wake_substeps_[i]) * h_;
      runs[i].metrics.wake_peak_force = peak_[i];
      net_.finish(i, runs[i].metrics);
      if (s_.has_safety_filter) {
        const SafetyData<double>& sd = controllerData(data_[i]).safety;
        runs[i].metrics.safety_active_time = static_cast<double>(sd.active_calls) * s_.dt;
        runs[i].metrics.safety_max_correction = sd.max_correction;
        runs[i].metrics.safety_infeasible_steps = sd.infeasible_calls;
      }
    }
  }

 private:
  const QuadrotorState<double>& stateOf(std::size_t j) const { return *measured_[j]; }

  // UAV i's position loop: its command from its measurement and its flown reference.
  void control(std::size_t i, double t) {
    net_.couple(i, t, flying_,
                [this](std::size_t j) -> const QuadrotorState<double>& { return stateOf(j); });
    ControllerData<C>& cd = controllerData(data_[i]);
    StepReport& rep = report_[i];
    const AttitudeSetpoint<double> sp = positionControl(cm_, cd, *measured_[i], net_.flown(i), t,
                                                        safety_.scene(data_, flying_, i, net_, t));
    rep.control = sp.control;
    rep.converter = sp.converter;
    rep.tilt_limited = sp.tilt_limited;
    rep.thrust_limited = sp.thrust_limited;
    commanded_[i] = sp.commandedEuler();
  }

  // The step's start: the faults due, the leader link and each UAV's reference (a UAV lost now
  // stops here), then the position loop of every UAV still flying; with a network, coupling or
  // faults its command waits for every UAV's measurement and the neighbour links' exchange.
  bool positionLoops(long k, double t) {
    const auto state_of = [this](std::size_t j) -> const QuadrotorState<double>& {
      return stateOf(j);
    };
    bool any = false;
    safety_.locate(data_);  // the UAVs' positions at the step's start, for the filter's neighbours
    net_.beginStep(
        t, flying_, [&](std::size_t i) { return data_[i].state.position; },
        [&](std::size_t i, int rotor, double efficiency) {
          vm_[i].plant.rotors.efficiency[rotor] = efficiency;
        });
    for (std::size_t i = 0; i < n_; ++i) {
      if (!flying_[i]) continue;
      ref_[i] = net_.plan(i);
      if (!rec_[i].beforeStep(t, data_[i].state, ref_[i])) {
        flying_[i] = 0;
        continue;
      }
      any = true;
      report_[i] = StepReport{};
      measured_[i] = &measure(vm_[i], vehicleData(data_[i]));
      if (!net_.on()) control(i, t);
    }
    if (net_.on()) {
      if (k % stride_ == 0) net_.sampleShape(flying_);
      net_.exchange(t, flying_, state_of);
      net_.rebuildGraph(flying_, state_of);
      for (std::size_t i = 0; i < n_; ++i)
        if (flying_[i]) control(i, t);
    }
    return any;
  }

  // Substep `sub` of the step at t: the wake's field at its start, from every UAV's state and
  // realised thrust; every UAV's attitude loop and vehicle over it under the wake's force held;
  // after it every flying UAV is at t + (sub + 1) h: its clearance to the scene.
  void advanceSubstep(double t, int sub) {
    const double tk = t + h_ * static_cast<double>(sub);
    for (std::size_t i = 0; i < n_ && s_.has_downwash; ++i) {
      field_.position[i] = data_[i].state.position;
      field_.euler[i] = data_[i].state.euler;
      field_.thrust[i] = data_[i].input.thrust;
      field_.active[i] = flying_[i];
    }
    if (s_.has_downwash) field_.compute(s_.downwash);  // else no wake: the force stays zero
    for (std::size_t i = 0; i < n_; ++i) {
      if (!flying_[i]) continue;
      const bool pushed = field_.force[i].any();
      detail::closedLoopSubstep(cm_, vm_[i], vehicleData(data_[i]), controllerData(data_[i]),
                                *measured_[i], commanded_[i],
                                WakeWind{wind_[i], field_.force[i], pushed}, tk, h_, sub, substeps_,
                                report_[i]);
      if (field_.speed[i] > 0) {
        ++wake_substeps_[i];
        peak_[i] = std::max(peak_[i], field_.force[i].norm());
      }
    }
    const double t_end = t + h_ * static_cast<double>(sub + 1);
    for (std::size_t i = 0; i < n_; ++i)
      if (flying_[i]) rec_[i].observe(data_[i].state, t_end);
  }

  // The step's end: each UAV's step checked (a diverged run stops) and, every output stride, sampled.
  void endStep(long k, double t) {
    for (std::size_t i = 0; i < n_; ++i) {
      if (!flying_[i]) continue;
      StepReport& rep = report_[i];
      const UavData<C>& d = data_[i];
      rep.finite = d.state.allFinite() && d.position_output.U.allFinite() &&
                   d.position_output.D_hat.allFinite() && std::isfinite(d.input.thrust) &&
                   d.input.torque.allFinite();
      if (!rec_[i].afterStep(t, rep)) {
        flying_[i] = 0;
        continue;
      }
      if (k % stride_ != 0) continue;
      const V3 dhat = C::has_estimator ? V3(s_.vehicle.mass * d.position_output.D_hat) : V3::Zero();
      rec_[i].sample(t, ref_[i], d.plant.disturbance, dhat,
                     d.input);  // the force felt at t, wake included
    }
  }

  const Scenario& s_;
  const UavModel<C> model_;
  const ControllerModel<C> cm_;
  const LeaderTrajectory<double> leader_;
  const FormationSchedule<double> schedule_;
  const std::size_t n_;
  const int substeps_;
  const double h_;
  const long stride_;
  std::vector<Wind<double>> wind_;
  std::vector<VehicleModel<double>> vm_;
  std::vector<UavData<C>> data_;
  std::vector<RunRecorder> rec_;
  std::vector<char> flying_;
  std::vector<FollowerReference<double>> ref_;
  std::vector<StepReport> report_;
  std::vector<const QuadrotorState<double>*> measured_;
  std::vector<V3> commanded_;
  std::vector<long> wake_substeps_;
  std::vector<double> peak_;
  DownwashField<double> field_;
  SafetyNeighbours safety_;
  FormationNetwork net_;
};

template <class C> void flyTogether(const Scenario& s, const std::vector<char>& keep,
                                    const std::vector<SampleSink*>& sinks, UavRun* runs,
                                    const std::atomic<bool>* stop) {
  // One flight of a few kilobytes per UAV plus the network's links: on the heap, not the stack.
  const auto flight = std::make_unique<FlightTogether<C>>(s, keep, sinks);
  const long steps = s.steps();
  for (long k = 0; k < steps; ++k) {
    if (stop && stop->load(std::memory_order_relaxed)) break;
    if (!flight->step(k, static_cast<double>(k) * s.dt)) break;
  }
  flight->finish(runs);
}

}  // namespace

namespace {
// Every UAV of `controller` flown together (plant.downwash, safety.filter, a network, coupling or
// faults); see flyTogether.
void dispatchTogether(const Scenario& s, const std::string& controller,
                      const std::vector<char>& keep, const std::vector<SampleSink*>& sinks,
                      UavRun* runs, const std::atomic<bool>* stop = nullptr) {
  const bool known = visitController<double>(controller.c_str(), [&](auto tag) {
    flyTogether<typename decltype(tag)::type>(s, keep, sinks, runs, stop);
  });
  if (!known) throw std::invalid_argument("unknown controller '" + controller + "'");
}

UavRun dispatch(const Scenario& s, const std::string& controller, std::size_t uav, bool keep_traces,
                SampleSink* sink) {
  UavRun run;
  const bool known = visitController<double>(controller.c_str(), [&](auto tag) {
    run = fly<typename decltype(tag)::type>(s, uav, keep_traces, sink);
  });
  if (!known) throw std::invalid_argument("unknown controller '" + controller + "'");
  return run;
}
}  // namespace

namespace {
// One UAV's run: alone, or with plant.downwash flown with the others (whose runs are dropped).
UavRun runOne(const Scenario& s, const std::string& controller, std::size_t uav, bool keep_traces,
              SampleSink* sink) {
  if (!s.flownTogether()) return dispatch(s, controller, uav, keep_traces, sink);
  if (uav >= s.uavCount()) throw std::invalid_argument("runUav: no UAV " + std::to_string(uav + 1));
  std::vector<char> keep(s.uavCount(), 0);
  std::vector<SampleSink*> sinks(s.uavCount(), nullptr);
  keep[uav] = keep_traces && !sink;
  sinks[uav] = sink;
  std::vector<UavRun> runs(s.uavCount());
  dispatchTogether(s, controller, keep, sinks, runs.data());
  return std::move(runs[uav]);
}
}  // namespace

UavRun runUav(const Scenario& s, const std::string& controller, std::size_t uav, bool keep_traces) {
  return runOne(s, controller, uav, keep_traces, nullptr);
}

UavRun runUav(const Scenario& s, const std::string& controller, std::size_t uav, SampleSink& sink) {
  UavRun run = runOne(s, controller, uav, false, &sink);
  sink.end(run);
  return run;
}

namespace {
// Job c of a run with plant.downwash: every UAV of controller c, flown together; their samples
// to options.sink_for(c * UAVs + i) when streaming (each sink's end() after the run).
void runTogether(const Scenario& s, const RunOptions& options, std::size_t c, UavRun* runs) {
  const std::size_t n_uav = s.uavCount();
  std::vector<char> keep(n_uav, options.keep_traces && !options.sink_for ? 1 : 0);
  std::vector<std::unique_ptr<SampleSink>> owned;
  std::vector<SampleSink*> sinks(n_uav, nullptr);
  if (options.sink_for)
    for (std::size_t i = 0; i < n_uav; ++i) {
      owned.push_back(options.sink_for(c * n_uav + i));
      sinks[i] = owned.back().get();
    }
  dispatchTogether(s, s.controllers[c], keep, sinks, runs, options.stop);
  for (std::size_t i = 0; i < n_uav && options.sink_for; ++i) sinks[i]->end(runs[i]);
}
}  // namespace

namespace {
// Runs job(j) for j = 0 .. n_jobs - 1 on up to options.threads threads, each job once, in no
// fixed order. An exception in a worker (bad_alloc, a failed write in a trace sink) must not
// reach the thread's edge (std::terminate): the first one is kept, the other workers stop
// taking jobs, and it is rethrown here, on the caller's thread, as with one thread. options.stop
// (when set and true) starts no further job.
template <class Job> void runJobs(std::size_t n_jobs, const RunOptions& options, const Job& job) {
  unsigned threads =
      options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, n_jobs));
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  auto worker = [&]() noexcept {
    try {
      for (std::size_t j; !failed && (j = next.fetch_add(1)) < n_jobs;) {
        if (options.stop && options.stop->load()) break;
        job(j);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    try {
      for (unsigned k = 0; k < threads; ++k) pool.emplace_back(worker);
    } catch (...) {  // no thread could be started: the started ones finish the jobs
      if (pool.empty()) throw;
    }
    for (auto& th : pool) th.join();
  }
  if (error) std::rethrow_exception(error);
}
}  // namespace

std::vector<UavRun> runScenario(const Scenario& s, const RunOptions& options) {
  const std::size_t n_uav = s.uavCount();
  std::vector<UavRun> results(s.controllers.size() * n_uav);
  if (s.flownTogether()) {  // one job per controller: its UAVs fly together
    runJobs(s.controllers.size(), options,
            [&](std::size_t c) { runTogether(s, options, c, &results[c * n_uav]); });
  } else {  // one job per controller and UAV
    runJobs(results.size(), options, [&](std::size_t j) {
      if (options.sink_for) {
        const std::unique_ptr<SampleSink> sink = options.sink_for(j);
        results[j] = runUav(s, s.controllers[j / n_uav], j % n_uav, *sink);
      } else {
        results[j] = runUav(s, s.controllers[j / n_uav], j % n_uav, options.keep_traces);
      }
    });
  }
  fillMinSeparation(s, results);
  return results;
}

}  // namespace formation::sim
