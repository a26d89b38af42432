// Speed of the clearance to the scene's boxes, checked at every substep of every UAV
// (src/clearance.hpp's ClearanceTracker, fed by the closed loop's after_substep hook), against
// the same flight without it. Built by CMake, not run by ctest:
//   build/bench/bench_clearance --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// BM_FleetStep/UAVS/BOXES/CHECK: one position-loop step (5 substeps) of every UAV of a fleet
// flying the bridge mission's plant and path (bsmc, the physical plant of
// config/missions/bridge_inspection.yaml), CHECK 0 = step without the hook, 1 = with the
// clearance tracker on every substep. 3 UAVs with the bridge's 6 boxes; 50 UAVs with 100 boxes
// (a 10 x 10 grid of columns); 50 UAVs with 0 boxes and the hook (the program's path for a
// scene without boxes). Restarted every 2000 steps (20 s).
// BM_Observe/BOXES: one ClearanceTracker::observe call alone (one substep of one UAV).
// BM_BridgeRun/CHECK: a whole formation_sim run of the bridge mission, shortened to 20 s, one
// controller (bsmc), 1 thread, summaries only: with its six boxes (CHECK 1) or the scene
// removed (CHECK 0).
#include <benchmark/benchmark.h>

#include <formation/formation.hpp>

#ifdef FORMATION_SOURCE_DIR_BENCH
#include "clearance.hpp"
#include "scenario.hpp"
#include "scenario_runs.hpp"
#include "simulation.hpp"

using namespace formation;
using V3 = Vec3<double>;

namespace {

sim::Scenario bridge() {
  std::vector<sim::Warning> warnings;
  sim::Scenario s = sim::loadScenario(FORMATION_SOURCE_DIR_BENCH "/config/missions/bridge_inspection.yaml", warnings);
  s.controllers = {"bsmc"};
  return s;
}

// The bridge's six boxes (m == 6), or m columns 1 x 1 x 6 m on a 4 m grid around the path.
std::vector<sim::SceneBox> boxes(const sim::Scenario& s, int m) {
  if (m == 6) return s.scene;
  std::vector<sim::SceneBox> out;
  for (int k = 0; k < m; ++k) {
    const double x = -18 + 4.0 * (k % 10), y = -18 + 4.0 * (k / 10);
    out.push_back({"column_" + std::to_string(k + 1), V3(x - 0.5, y - 0.5, 0), V3(x + 0.5, y + 0.5, 6)});
  }
  return out;
}

void BM_FleetStep(benchmark::State& state) {
  using C = Bsmcd;
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const bool check = state.range(2) != 0;
  sim::Scenario s = bridge();
  s.scene = boxes(s, m);
  const UavModel<C> model = sim::uavModelFor<C>(s);
  const LeaderTrajectory<double> leader = s.leader.build();
  const Wind<double> wind{s.wind};
  // n UAVs: the bridge's vertical column of three, repeated 2 m apart along -y.
  std::vector<V3> offsets;
  for (int i = 0; i < n; ++i) offsets.push_back(V3(0, -2.0 * (i / 3), 1.5 * (i % 3 - 1)));
  const auto restart = [&](std::vector<UavData<C>>& data, std::vector<sim::ClearanceTracker>& trackers) {
    data.clear();
    trackers.clear();
    for (int i = 0; i < n; ++i) {
      QuadrotorState<double> x0;
      x0.position = evaluate(leader, 0.0).position + offsets[static_cast<std::size_t>(i)] + V3(0, 0, 3);
      data.push_back(makeUavData(model, x0, deriveSeed(s.seed, static_cast<std::size_t>(i))));
      trackers.emplace_back(s);
    }
  };
  std::vector<UavData<C>> data;
  std::vector<sim::ClearanceTracker> trackers;
  restart(data, trackers);
  long k = 0;
  for (auto _ : state) {
    if (k == 2000) {
      state.PauseTiming();
      restart(data, trackers);
      k = 0;
      state.ResumeTiming();
    }
    const double t = static_cast<double>(k++) * s.dt;
    const LeaderSample<double> l = evaluate(leader, t);
    for (int i = 0; i < n; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const FollowerReference<double> ref = followerReference(l, offsets[u] + V3(0, 0, 3));
      if (check) {
        sim::ClearanceTracker& tr = trackers[u];
        benchmark::DoNotOptimize(step(model, data[u], ref, wind, t, [&tr](const VehicleData<double>& vd, double te) {
          tr.observe(vd.state.position, vd.state.velocity, te);
        }));
      } else {
        benchmark::DoNotOptimize(step(model, data[u], ref, wind, t));
      }
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
}

void BM_Observe(benchmark::State& state) {
  sim::Scenario s = bridge();
  s.scene = boxes(s, static_cast<int>(state.range(0)));
  sim::ClearanceTracker tr(s);
  V3 p(-9.5, -1.5, 3), v(1.5, 0, 0);
  double t = 0;
  for (auto _ : state) {
    p.x() += 1e-6;
    t += 0.002;
    benchmark::DoNotOptimize(tr.observe(p, v, t));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_BridgeRun(benchmark::State& state) {
  sim::Scenario s = bridge();
  s.duration = 20;
  if (state.range(0) == 0) s.scene.clear();
  formation::bench::benchScenarioRuns(state, s, s.steps() * static_cast<long>(s.uavCount()));
}

}  // namespace

BENCHMARK(BM_FleetStep)
    ->ArgNames({"uavs", "boxes", "check"})
    ->Args({3, 6, 0})
    ->Args({3, 6, 1})
    ->Args({50, 100, 0})
    ->Args({50, 100, 1})
    ->Args({50, 0, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Observe)->ArgName("boxes")->Arg(6)->Arg(100)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_BridgeRun)->ArgName("check")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
#endif

BENCHMARK_MAIN();
