// The cost of the downwash between vehicles (include/formation/downwash.hpp). For 3, 10 and 50
// UAVs: the field alone (one DownwashField::compute),
// and a whole run of formation_sim's runner, 1 s of flight of one controller (bsmc, eq. 2's
// plant, 5 attitude substeps), with plant.downwash (the UAVs flown together, substep by
// substep) against the same run without it (each UAV on its own). BM_FieldPath/UAVS/GRID: the
// field of 10, 100 and 1000 UAVs of a cubic lattice 2 m apart (the layers 2 m apart, each UAV in
// the wakes of those above it), by all pairs (GRID 0: computeAllPairs) or the grid (GRID 1:
// computeGrid, its build included). Built by CMake, not run by ctest:
//   build/bench/bench_downwash --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include <formation/formation.hpp>

#ifdef FORMATION_SOURCE_DIR_BENCH
#include "scenario.hpp"
#include "simulation.hpp"
#endif

using namespace formation;

namespace {

// UAV i of n: layers of 3 x 3, 0.8 m apart, the layers 1.5 m apart (so that each UAV is in the
// wakes of several above it), the top layer 10 m up.
Vec3<double> gridOffset(int i) {
  return Vec3<double>(0.8 * (i % 3), 0.8 * ((i / 3) % 3), -1.5 * (i / 9));
}

void BM_Field(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  DownwashField<double> f(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    f.position[static_cast<std::size_t>(i)] = Vec3<double>(0, 0, 10) + gridOffset(i);
    f.thrust[static_cast<std::size_t>(i)] = 6.7;
  }
  const DownwashParams<double> p;
  double z = 10;
  for (auto _ : state) {
    f.position[0].z() = z;  // something changes between calls
    z = z == 10 ? 10.001 : 10;
    f.compute(p);
    benchmark::DoNotOptimize(f.force.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// n UAVs on a cubic lattice 2 m apart, ceil(n^(1/3)) a side, the top layer 30 m up.
DownwashField<double> lattice(int n) {
  int a = 1;
  while (a * a * a < n) ++a;
  DownwashField<double> f(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    f.position[static_cast<std::size_t>(i)] = Vec3<double>(2.0 * (i % a), 2.0 * ((i / a) % a), 30 - 2.0 * (i / (a * a)));
    f.thrust[static_cast<std::size_t>(i)] = 6.7;
  }
  return f;
}

// Arg 0: n; Arg 1: 0 all pairs, 1 the grid.
void BM_FieldPath(benchmark::State& state) {
  DownwashField<double> f = lattice(static_cast<int>(state.range(0)));
  const bool grid = state.range(1) != 0;
  const DownwashParams<double> p;
  double z = f.position[0].z();
  const double z0 = z;
  for (auto _ : state) {
    f.position[0].z() = z;  // something changes between calls
    z = z == z0 ? z0 + 0.001 : z0;
    if (grid) {
      if (!f.computeGrid(p)) state.SkipWithError("the grid refused the lattice");
    } else {
      f.computeAllPairs(p);
    }
    benchmark::DoNotOptimize(f.force.data());
  }
  state.SetItemsProcessed(state.iterations());
}

#ifdef FORMATION_SOURCE_DIR_BENCH
// n UAVs hovering in the grid above, 1 s, one controller.
formation::sim::Scenario gridScenario(int n, bool downwash) {
  std::string offsets, starts;
  for (int i = 0; i < n; ++i) {
    const Vec3<double> d = gridOffset(i);
    const std::string v = "[" + std::to_string(d.x()) + ", " + std::to_string(d.y()) + ", " + std::to_string(d.z()) + "]";
    const std::string p =
        "[" + std::to_string(d.x()) + ", " + std::to_string(d.y()) + ", " + std::to_string(10 + d.z()) + "]";
    offsets += (i ? ", " : "") + v;
    starts += (i ? ", " : "") + p;
  }
  const std::string text = std::string("name: grid\nduration: 1.0\ndt: 0.01\nattitude_substeps: 5\nsettle_time: 0.5\n") +
                           "plant: {downwash: " + (downwash ? "true" : "false") + "}\n" +
                           "leader: {type: hover, position: [0, 0, 10], yaw: 0}\n" + "formation:\n  offsets: [" +
                           offsets + "]\n  initial_positions: [" + starts + "]\ncontrollers: [bsmc]\n";
  std::vector<formation::sim::Warning> warnings;
  return formation::sim::loadScenarioFromString(text, "grid.yaml", warnings);
}

// Arg 0: n; Arg 1: plant.downwash (0 off, 1 on).
void BM_Run(benchmark::State& state) {
  const formation::sim::Scenario s = gridScenario(static_cast<int>(state.range(0)), state.range(1) != 0);
  formation::sim::RunOptions options;
  options.threads = 1;
  options.keep_traces = false;
  for (auto _ : state) benchmark::DoNotOptimize(formation::sim::runScenario(s, options));
  state.SetItemsProcessed(state.iterations());
}
#endif

}  // namespace

BENCHMARK(BM_Field)->ArgName("uavs")->Arg(3)->Arg(10)->Arg(50);
BENCHMARK(BM_FieldPath)->ArgNames({"uavs", "grid"})->Args({10, 0})->Args({10, 1})->Args({32, 0})->Args({32, 1})
    ->Args({100, 0})->Args({100, 1})->Args({1000, 0})->Args({1000, 1});
#ifdef FORMATION_SOURCE_DIR_BENCH
BENCHMARK(BM_Run)->ArgNames({"uavs", "downwash"})->Args({3, 0})->Args({3, 1})->Args({10, 0})->Args({10, 1})
    ->Args({50, 0})->Args({50, 1})->Unit(benchmark::kMillisecond);
#endif

BENCHMARK_MAIN();
