// Speed of one safety-filter call (safety_filter.hpp): the rows of the neighbours and boxes
// within the horizon, then the QP (qp_dense.hpp). Built by CMake, not run by ctest:
//   build/bench/bench_safety_filter --benchmark_repetitions=10 --benchmark_min_time=0.2
//
// BM_SafetyFilter<Scalar>/ROWS/0: ROWS neighbours within the horizon (0: the eight neighbours are
// all beyond it, so only the acceleration box is left), 1.2-2.4 m from the vehicle in the
// half-space ahead of it (x > 0) and closing at up to 1 m/s, the nominal command pointing into
// the crowd so that several rows are active. The positions change every call (a cycle of 64
// configurations) so that nothing is solved twice in a row. The counters give the share of
// calls that changed the command and of those that were infeasible (the bisection of the
// least-violating rule: one dual run per halving, up to numeric_limits<Scalar>::digits of them).
// BM_SafetyFilter<Scalar>/ROWS/1: the neighbours all around the vehicle, closing at up to 2 m/s:
// mostly infeasible calls, the least-violating rule's cost.
// BM_SwapRun/FILTER: a whole formation_sim run of config/missions/swap_six.yaml (six UAVs, 24 s,
// 10 attitude substeps), one controller (bsmc), 1 thread, summaries only: with the safety filter
// (FILTER 1: the six UAVs flown in lockstep, a QP per UAV and step) or without it (FILTER 0:
// safety.filter type none, each UAV flown on its own).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>

#include <formation/safety_filter.hpp>

#ifdef FORMATION_SOURCE_DIR_BENCH
#include "scenario.hpp"
#include "scenario_runs.hpp"
#include "simulation.hpp"
#endif

using namespace formation;

namespace {

template <class S> void BM_SafetyFilter(benchmark::State& state) {
  using Vs = Vec3<S>;
  const int rows = int(state.range(0));
  const bool surround = state.range(1) != 0;
  const int count = rows == 0 ? 8 : rows;
  constexpr int kConfigs = 64;
  SafetyModel<S> model;
  model.tie_break_angle = S(0.05);
  SafetyData<S, 32> data;
  std::vector<std::array<SafetyAgent<S>, 32>> configs(kConfigs);
  std::mt19937 rng(1);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (auto& c : configs)
    for (int j = 0; j < count; ++j) {
      Eigen::Vector3d dir(normal(rng), normal(rng), normal(rng));
      if (!surround) dir.x() = std::abs(dir.x()) + 0.5;  // all ahead (x > 0): braking away stays feasible
      dir.normalize();
      const double r = rows == 0 ? 3.5 + uniform(rng) : 1.2 + 1.2 * uniform(rng);
      c[j].position = (r * dir).cast<S>();
      c[j].velocity = (-(surround ? 2.0 : 1.0) * uniform(rng) * dir).cast<S>();
    }
  SafetyAgent<S> self;
  self.velocity = Vs(S(0.5), S(0), S(0));
  const Vs u_nom(S(4), S(1), S(-0.5));
  int k = 0;
  long active = 0, infeasible = 0;
  for (auto _ : state) {
    const auto r = safetyFilter(model, data, self, ConstSpan<SafetyAgent<S>>(configs[k].data(), count),
                                ConstSpan<AxisBox<S>>(), u_nom);
    benchmark::DoNotOptimize(r.U.data());
    active += r.active;
    infeasible += r.infeasible;
    if (r.constraints != rows) state.SkipWithError("unexpected number of rows");
    k = (k + 1) % kConfigs;
  }
  state.counters["active_share"] = benchmark::Counter(double(active) / double(state.iterations()));
  state.counters["infeasible_share"] = benchmark::Counter(double(infeasible) / double(state.iterations()));
}

}  // namespace

BENCHMARK_TEMPLATE(BM_SafetyFilter, double)->Args({0, 0})->Args({8, 0})->Args({32, 0})->Args({8, 1})->Args({32, 1});
BENCHMARK_TEMPLATE(BM_SafetyFilter, float)->Args({0, 0})->Args({8, 0})->Args({32, 0})->Args({8, 1})->Args({32, 1});

#ifdef FORMATION_SOURCE_DIR_BENCH
namespace {
void BM_SwapRun(benchmark::State& state) {
  std::vector<sim::Warning> warnings;
  sim::Scenario s = sim::loadScenario(FORMATION_SOURCE_DIR_BENCH "/config/missions/swap_six.yaml", warnings);
  s.controllers = {"bsmc"};
  s.has_safety_filter = state.range(0) != 0;
  formation::bench::benchScenarioRuns(state, s, s.steps() * static_cast<long>(s.uavCount()));
}
}  // namespace
BENCHMARK(BM_SwapRun)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
#endif

BENCHMARK_MAIN();
