// Speed of the neighbour search within a range (include/formation/spatial_grid.hpp) against all
// pairs. Built by CMake, not run by ctest:
//   build/bench/bench_spatial_grid --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// BM_Neighbours/METHOD/N: one step's search for N points: every point's neighbours within 5 m
// counted, METHOD 0 = all pairs (N (N - 1) distance tests), 1 = the grid (its build, a counting
// sort, included). The points: uniform in a cube whose side is 3 N^(1/3) m (one point per 27 m^3,
// about 19 neighbours each within 5 m, as a dense formation), fixed seed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include <formation/random.hpp>
#include <formation/spatial_grid.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {

std::vector<V3> cloud(std::size_t n) {
  Random rng(42);
  const double half = 1.5 * std::cbrt(static_cast<double>(n));
  std::vector<V3> p(n);
  for (auto& x : p) x = V3(rng.uniform(-half, half), rng.uniform(-half, half), rng.uniform(-half, half));
  return p;
}

void BM_Neighbours(benchmark::State& state) {
  const bool grid = state.range(0) != 0;
  const std::size_t n = static_cast<std::size_t>(state.range(1));
  const double range = 5.0;
  const std::vector<V3> p = cloud(n);
  SpatialGrid<double> g(n);
  long found = 0;
  for (auto _ : state) {
    long count = 0;
    if (grid) {
      g.build(p.data(), n, range);
      for (std::size_t i = 0; i < n; ++i) g.forEachNeighbour(i, [&](std::size_t) { ++count; });
    } else {
      for (std::size_t i = 0; i < n; ++i) forEachNeighbourAllPairs(p.data(), n, i, range, [&](std::size_t) { ++count; });
    }
    benchmark::DoNotOptimize(count);
    found = count;
  }
  state.counters["neighbours_per_point"] = static_cast<double>(found) / static_cast<double>(n);
}

}  // namespace

BENCHMARK(BM_Neighbours)
    ->ArgNames({"grid", "n"})
    ->ArgsProduct({{0, 1}, {10, 100, 1000, 10000}})
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
