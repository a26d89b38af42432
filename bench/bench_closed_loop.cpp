// Speed of the closed loop: one position-loop step of one UAV per controller, and whole
// scenario runs. Built by CMake, not run by ctest:
//   build/bench/bench_closed_loop --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <formation/formation.hpp>

#include "all_features.hpp"
#include "scenario1_wind.hpp"

#ifdef FORMATION_SOURCE_DIR_BENCH
#include "output.hpp"
#include "scenario.hpp"
#include "scenario_runs.hpp"
#include "simulation.hpp"
#endif

using namespace formation;
using V3 = Vec3<double>;

namespace {
using formation::testing::scenario1Wind;

// The timed loop of both closed-loop benchmarks: one UAV following the Scenario 1 spiral
// 2 m to the side, restarted from the same state every 2000 steps (20 s at 100 Hz).
template <class C> void runSteps(benchmark::State& state, const UavModel<C>& model, const Wind<double>& wind) {
  SpiralTrajectory<double> leader;
  leader.yaw_offset = M_PI / 2;
  QuadrotorState<double> x0;
  x0.position = V3(3, 2, 4);
  auto data = makeUavData(model, x0, 1);
  long k = 0;
  for (auto _ : state) {
    if (k == 2000) {
      data = makeUavData(model, x0, 1);
      k = 0;
    }
    const double t = static_cast<double>(k++) * model.dt;
    const auto ref = followerReference(leader(t), V3(2, 0, 0));
    benchmark::DoNotOptimize(step(model, data, ref, wind, t));
  }
  state.SetItemsProcessed(state.iterations());
}

// One closed-loop step (reference + controller + converter + attitude + RK4 plant), the
// Scenario 1 spiral and wind, commanded coupling; the clock wraps every 20 s of sim time.
// `robust`: the saturation-aware inner loop with thrust limits (gains.attitude.design: robust).
template <class C, bool robust = false> void BM_ClosedLoopStep(benchmark::State& state) {
  UavModel<C> model;
  model.vehicle.mass = 1.0;
  model.vehicle.inertia = V3(0.01, 0.01, 0.02);
  model.plant.attitude_coupling = AttitudeCoupling::commanded;
  if (robust) {
    model.attitude.design = AttitudeDesign::robust;
    model.plant.limit_thrust = true;
    model.plant.thrust_max = 4 * model.vehicle.mass * model.vehicle.gravity;
  }
  deriveDefaults(model);  // the robust RBF's and the observer's derived values; no-op for the others
  runSteps(state, model, scenario1Wind());
}

// The same step with every feature of the physical plant on (rigid body, rotors with
// lag, drag, velocity wind and Dryden turbulence, sensor noise and a 10 ms delay, model
// mismatch, tilt limit), beside today's step on the same (actual) coupling: `physical` false
// is today's plant, true the physical one. One attitude substep in both, as BM_ClosedLoopStep.
template <class C> void BM_ClosedLoopStepActual(benchmark::State& state) {
  const bool physical = state.range(0) != 0;
  UavModel<C> model;
  model.vehicle.mass = 1.0;
  model.vehicle.inertia = V3(0.01, 0.01, 0.02);
  model.plant.attitude_coupling = AttitudeCoupling::actual;
  Wind<double> wind = scenario1Wind();
  wind.scale(0.15);
  if (physical) formation::testing::setAllFeatures(model);
  runSteps(state, model, wind);
}
}  // namespace

// One Algorithm 1 update alone (hidden layer, weight update, estimate), 50 neurons, on a slowly
// moving state: the vectorised estimator (rbf_estimator.hpp) in double and float, with the
// neuron count fixed at run time or at compile time.
template <class Scalar, int N> void BM_RbfUpdate(benchmark::State& state) {
  RbfParams<Scalar> p;
  auto st = rbfInit<Scalar, N>(p, 1);
  const Vec3<Scalar> xi0(Scalar(3), Scalar(2), Scalar(4)), xi_dot(Scalar(0.1), Scalar(-0.2), Scalar(0.3));
  const Vec3<Scalar> s(Scalar(0.05), Scalar(-0.02), Scalar(0.01));
  Vec3<Scalar> xi = xi0;
  long k = 0;
  for (auto _ : state) {
    if (++k == 2000) {  // 20 s of flight at 100 Hz, then again from the start
      xi = xi0;
      k = 0;
    }
    xi += Scalar(0.01) * xi_dot;
    benchmark::DoNotOptimize(rbfUpdate(p, st, xi, xi_dot, s));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_TEMPLATE(BM_RbfUpdate, double, Eigen::Dynamic);
BENCHMARK_TEMPLATE(BM_RbfUpdate, double, 50);
BENCHMARK_TEMPLATE(BM_RbfUpdate, float, Eigen::Dynamic);
BENCHMARK_TEMPLATE(BM_RbfUpdate, float, 50);

BENCHMARK_TEMPLATE(BM_ClosedLoopStepActual, BsmcPositionController<double>)->ArgName("physical")->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_ClosedLoopStepActual, SmcPositionController<double>)->ArgName("physical")->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_ClosedLoopStepActual, MpcPositionController<double>)->ArgName("physical")->Arg(0)->Arg(1);
// Every controller of the registry (include/formation/registry.hpp), with the paper's inner
// loop and with the saturation-aware one (rbf_bsmc_robust against rbf_bsmc: the same model in
// the same run), and the RBF with its neuron count fixed at compile time.
const bool registered = [] {
  forEachController<double>([](auto tag) {
    using C = typename decltype(tag)::type;
    benchmark::RegisterBenchmark((std::string("BM_ClosedLoopStep<") + C::name + ">").c_str(), BM_ClosedLoopStep<C>);
    benchmark::RegisterBenchmark((std::string("BM_ClosedLoopStep<") + C::name + ", robust>").c_str(),
                                 BM_ClosedLoopStep<C, true>);
  });
  return true;
}();
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, RbfBsmcController<double, 50>);

#ifdef FORMATION_SOURCE_DIR_BENCH
// A whole config/scenario1.yaml run, traces kept, as formation_sim does it (without writing files).
static void BM_Scenario1(benchmark::State& state, std::vector<std::string> controllers, bool write) {
  std::vector<sim::Warning> warnings;
  sim::Scenario s = sim::loadScenario(FORMATION_SOURCE_DIR_BENCH "/config/scenario1.yaml", warnings);
  s.controllers = controllers;
  sim::RunOptions opt;
  opt.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    auto runs = sim::runScenario(s, opt);
    if (write) sim::writeOutputs("/tmp/formation_bench_scenario1", s, runs);
    benchmark::DoNotOptimize(runs.data());
  }
}
BENCHMARK_CAPTURE(BM_Scenario1, rbf_bsmc_bsmc, std::vector<std::string>{"rbf_bsmc", "bsmc"}, false)
    ->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Scenario1, all_four, std::vector<std::string>{"rbf_bsmc", "bsmc", "smc", "mpc"}, false)
    ->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Scenario1, all_four_with_csv, std::vector<std::string>{"rbf_bsmc", "bsmc", "smc", "mpc"}, true)
    ->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The cost of one UAV step of a whole scenario run (summaries only, 1 thread): the ideal plant
// (eq. 2, actual coupling) against the physical plant with every feature on, same
// vehicle, leader, formation, wind and controller (bench/scenarios/). The time per item is the
// time per UAV step, reference, controller, plant and metrics included.
static void BM_ScenarioFile(benchmark::State& state, std::string file) {
  std::vector<sim::Warning> warnings;
  const sim::Scenario s = sim::loadScenario(FORMATION_SOURCE_DIR_BENCH "/bench/scenarios/" + file, warnings);
  formation::bench::benchScenarioRuns(state, s, s.steps() * static_cast<long>(s.uavCount() * s.controllers.size()));
}
BENCHMARK_CAPTURE(BM_ScenarioFile, ideal_plant, std::string("ideal_actual.yaml"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ScenarioFile, physical_plant_all_features, std::string("physical_all.yaml"))
    ->Unit(benchmark::kMillisecond);
#endif

BENCHMARK_MAIN();
