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
template <class C> void BM_ClosedLoopStep(benchmark::State& state) {
  UavModel<C> model;
  model.vehicle.mass = 1.0;
  model.vehicle.inertia = V3(0.01, 0.01, 0.02);
  model.plant.attitude_coupling = AttitudeCoupling::commanded;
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

// The same step with every feature of the physical plant on (issue 9: rigid body, rotors with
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
  if (physical) {
    model.vehicle.max_tilt = M_PI / 4;
    model.plant.rotational = RotationalModel::rigid_body;
    model.plant.has_rotors = true;
    model.plant.rotors.time_constant = 0.0125;
    model.plant.drag = V3(0.142, 0.142, 0.071);
    model.plant.mass = 1.15;
    model.plant.inertia = V3(0.011, 0.011, 0.022);
    model.sensors.position_noise = V3::Constant(0.01);
    model.sensors.velocity_noise = V3::Constant(0.02);
    model.sensors.euler_noise = V3::Constant(0.005);
    model.sensors.rate_noise = V3::Constant(0.02);
    model.sensors.delay = 0.01;
    WindComponent<double> mean, gust;
    mean.kind = gust.kind = WindKind::velocity;
    mean.amplitude = V3(4, 0, 0);
    gust.type = WindType::dryden;
    drydenLowAltitude(TurbulenceIntensity::moderate, 2.0, gust.dryden.sigma, gust.dryden.length_scale);
    gust.dryden.airspeed = 4;
    model.air.components = {mean, gust};
  }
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
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, RbfBsmcController<double>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, RbfBsmcController<double, 50>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, BsmcPositionController<double>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, SmcPositionController<double>);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep, MpcPositionController<double>);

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
