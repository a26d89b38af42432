// Speed of the closed loop: one position-loop step of one UAV per controller, and whole
// scenario runs. Built by CMake, not run by ctest:
//   build/bench/bench_closed_loop --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <formation/formation.hpp>

#include "../tests/support/scenario1_wind.hpp"

#ifdef FORMATION_SOURCE_DIR_BENCH
#include "output.hpp"
#include "scenario.hpp"
#include "simulation.hpp"
#endif

using namespace formation;
using V3 = Vec3<double>;

namespace {
using formation::testing::scenario1Wind;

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
  SpiralTrajectory<double> leader;
  leader.yaw_offset = M_PI / 2;
  const Wind<double> wind = scenario1Wind();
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
}  // namespace

BENCHMARK_TEMPLATE(BM_ClosedLoopStep, RbfBsmcController<double>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, RbfBsmcController<double, 50>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, BsmcPositionController<double>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, SmcPositionController<double>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, MpcPositionController<double>);
// rbf_bsmc_robust against rbf_bsmc (issue 10's budget: at most 1.5x), same model, same run.
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, RbfBsmcRobustController<double>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, BsmcDobController<double>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, RbfBsmcController<double>, true);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, RbfBsmcRobustController<double>, true);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, BsmcDobController<double>, true);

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
#endif

BENCHMARK_MAIN();
