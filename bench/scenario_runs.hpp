#pragma once
// What the benchmarks of whole scenario runs share (needs formation_sim_core).
#include <benchmark/benchmark.h>

#include "scenario.hpp"
#include "simulation.hpp"

namespace formation::bench {

/// Flies `s` once per iteration, as formation_sim does without traces (1 thread, summaries
/// only), counting `items_per_run` items per run (its UAV steps, say).
inline void benchScenarioRuns(benchmark::State& state, const sim::Scenario& s, long items_per_run) {
  sim::RunOptions opt;
  opt.threads = 1;
  opt.keep_traces = false;
  for (auto _ : state) {
    auto runs = sim::runScenario(s, opt);
    benchmark::DoNotOptimize(runs.data());
  }
  state.SetItemsProcessed(state.iterations() * items_per_run);
}

}  // namespace formation::bench
