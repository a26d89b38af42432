// Batch runs: the statistics of aggregate.csv on hand-computable cases, the aggregation of a
// tiny runs table, CSV splitting, and the determinism of each run's draws.
#include <catch2/catch.hpp>

#ifdef FORMATION_HAVE_SIM_CORE

#include <cmath>
#include <string>
#include <vector>

#include "batch.hpp"

using namespace formation::sim;

TEST_CASE("batch statistics: mean, sample std, type-7 median and p95, max", "[batch]") {
  // x = 1, 2, 3, 4 (given unsorted): mean 2.5; sum of squares about the mean 5, so the sample
  // std is sqrt(5/3); median: h = 3 * 0.5 = 1.5 -> 2 + 0.5 (3 - 2) = 2.5;
  // p95: h = 3 * 0.95 = 2.85 -> x[2] + 0.85 (x[3] - x[2]) = 3 + 0.85 = 3.85.
  const SummaryStats s = summarize({3, 1, 4, 2});
  CHECK(s.n == 4);
  CHECK(s.mean == 2.5);
  CHECK(s.std == Approx(std::sqrt(5.0 / 3.0)).epsilon(1e-15));
  CHECK(s.median == 2.5);
  CHECK(s.p95 == Approx(3.85).epsilon(1e-15));
  CHECK(s.max == 4);

  // Odd count: the median is the middle value; p95 of 10, 20, 30: h = 1.9 -> 20 + 0.9 * 10 = 29.
  const SummaryStats t = summarize({30, 10, 20});
  CHECK(t.median == 20);
  CHECK(t.p95 == Approx(29).epsilon(1e-15));
  CHECK(t.std == 10);
}

TEST_CASE("batch statistics: one value and no value", "[batch]") {
  const SummaryStats one = summarize({0.7});
  CHECK(one.n == 1);
  CHECK(one.mean == 0.7);
  CHECK(std::isnan(one.std));  // the sample std needs two values
  CHECK(one.median == 0.7);
  CHECK(one.p95 == 0.7);
  CHECK(one.max == 0.7);
  const SummaryStats none = summarize({});
  CHECK(none.n == 0);
  CHECK(std::isnan(none.mean));
  CHECK(std::isnan(none.median));
  CHECK(std::isnan(none.max));
}

TEST_CASE("batch statistics: type-7 quantile ends", "[batch]") {
  const std::vector<double> x = {1, 2, 4, 8};
  CHECK(quantileType7(x, 0.0) == 1);
  CHECK(quantileType7(x, 1.0) == 8);
  CHECK(quantileType7(x, 0.5) == 3);                        // h = 1.5
  CHECK(quantileType7(x, 0.25) == Approx(1.75).epsilon(1e-15));  // h = 0.75
}

TEST_CASE("batch CSV: fields split at commas outside quotes", "[batch]") {
  const auto f = splitCsvLine("3,0.1,\"[0, 0, 5]\",\"say \"\"hi\"\", x\",,end");
  REQUIRE(f.size() == 6);
  CHECK(f[0] == "3");
  CHECK(f[2] == "\"[0, 0, 5]\"");
  CHECK(f[3] == "\"say \"\"hi\"\", x\"");
  CHECK(f[4].empty());
  CHECK(f[5] == "end");
}

TEST_CASE("batch aggregate: per grid point and controller, diverged pairs only in the rate", "[batch]") {
  // 2 grid points (gains.rbf.a = 0.1, 0.2) x 2 runs x 1 controller x 2 UAVs.
  const std::string header =
      "run_id,gains.rbf.a,controller,uav,rmse,rmse_settled,max_settled,dhat_rmse_settled,diverged_at\n";
  const std::string text =
      "0,0.1,bsmc,1,9,1,9,,\n"
      "0,0.1,bsmc,2,9,2,9,,\n"
      "1,0.1,bsmc,1,9,3,9,,\n"
      "1,0.1,bsmc,2,9,4,9,,\n"
      "2,0.2,bsmc,1,9,10,9,,\n"
      "2,0.2,bsmc,2,9,1000,9,,1.5\n"  // diverged: its rmse_settled is left out
      "3,0.2,bsmc,1,9,20,9,,\n"
      "3,0.2,bsmc,2,9,30,9,,\n";
  const std::vector<RunRow> rows = parseRunRows(text, 9, "test");
  BatchLayout layout;
  layout.grid_columns = 1;
  layout.controllers = {"bsmc"};
  layout.runs_per_point = 2;
  layout.total_runs = 4;
  // Point 0: 1 2 3 4 -> mean 2.5, std sqrt(5/3), median 2.5, p95 3.85, max 4, rate 0
  // (h = 3 * 0.95 is 2.8499999999999996 in doubles, so p95 prints as 3.8499999999999996).
  // Point 1: 10 20 30 -> mean 20, std 10, median 20, p95 29, max 30, 1 of 4 pairs diverged.
  const std::string expected =
      "gains.rbf.a,controller,runs,pairs,diverged,rmse_settled_mean,rmse_settled_std,rmse_settled_median,"
      "rmse_settled_p95,rmse_settled_max,divergence_rate\n"
      "0.1,bsmc,2,4,0,2.5,1.2909944487358056,2.5,3.8499999999999996,4,0\n"
      "0.2,bsmc,2,4,1,20,10,20,29,30,0.25\n";
  CHECK(aggregateCsv(header, rows, layout) == expected);
}

TEST_CASE("batch runs: draws depend on the batch seed and the run id only", "[batch]") {
  std::vector<Warning> warnings;
  const BatchSpec spec = loadBatch(std::string(FORMATION_SOURCE_DIR) + "/tests/batch/small.yaml", warnings);
  REQUIRE(spec.totalRuns() == 24);
  REQUIRE(spec.gridPoints() == 8);
  RunBuilder a(spec), b(spec);
  const RunInstance r5 = a.build(5), r5_again = b.build(5), r6 = a.build(6);
  REQUIRE(r5.drawn.size() == 1);
  CHECK(r5.drawn == r5_again.drawn);
  CHECK(r5.wind_scale == r5_again.wind_scale);
  CHECK(r5.scenario.seed == r5_again.scenario.seed);
  CHECK(r5.scenario.initial_positions[1] == r5_again.scenario.initial_positions[1]);
  CHECK(r5.drawn != r6.drawn);
  CHECK(r5.scenario.seed != r6.scenario.seed);
  // The draw is in range and reached the scenario; the wind is scaled; the jitter within 0.25 m.
  CHECK(r5.drawn[0] >= 0.1);
  CHECK(r5.drawn[0] < 0.3);
  CHECK(r5.scenario.rbf.eta == r5.drawn[0]);
  const Scenario& base = spec.grid_scenarios[static_cast<std::size_t>(5 / spec.runs_per_point)];
  CHECK(r5.scenario.wind[0].amplitude.x() == base.wind[0].amplitude.x() * r5.wind_scale);
  for (std::size_t i = 0; i < base.initial_positions.size(); ++i)
    CHECK((r5.scenario.initial_positions[i] - base.initial_positions[i]).cwiseAbs().maxCoeff() <= 0.25);
  // Grid point 5 of (a: 2) x (coupling: 2) x (center: 2), last key fastest: a = 0.2, commanded, [1, 0, 5].
  const RunInstance r15 = a.build(15);
  CHECK(r15.scenario.rbf.a == 0.2);
  CHECK(r15.scenario.plant.attitude_coupling == formation::AttitudeCoupling::commanded);
  CHECK(r15.scenario.leader.spiral.center.x() == 1.0);
  CHECK(r15.scenario.controllers == std::vector<std::string>{"rbf_bsmc", "bsmc"});
}

TEST_CASE("batch files: a dotted key outside the scenario schema is reported at its line", "[batch]") {
  std::vector<Warning> warnings;
  const std::string file = std::string(FORMATION_SOURCE_DIR) + "/tests/batch/bad/key_not_in_schema.yaml";
  try {
    loadBatch(file, warnings);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.line == 5);
    CHECK(e.column == 3);
    CHECK(std::string(e.what()).find("gains.rbf.alpha") != std::string::npos);
  }
}

TEST_CASE("batch runs: a wind scale alone makes every run checked before any runs, the lowest bad one named", "[batch]") {
  std::vector<Warning> warnings;
  const std::string file = std::string(FORMATION_SOURCE_DIR) + "/tests/batch/bad/wind_scale_draw_negative.yaml";
  const BatchSpec spec = loadBatch(file, warnings);
  REQUIRE(spec.draws.empty());  // no key draws: the wind scale alone calls for the check
  REQUIRE(spec.wind_scale.has_value());
  CHECK(spec.drawsEachRun());
  // The runs that draw a negative scale, found one by one.
  const RunBuilder builder(spec);
  std::vector<long> bad;
  for (long id = 0; id < spec.totalRuns(); ++id) {
    try {
      builder.build(id);
    } catch (const InputError&) {
      bad.push_back(id);
    }
  }
  REQUIRE(bad.size() >= 3);  // several bad runs: which one is named matters
  const auto named = [&](long first, long step) {
    std::size_t checked = 0;
    try {
      checkDrawnRuns(spec, first, step, [&](std::size_t k) { checked = k; });
    } catch (const InputError& e) {
      const std::string m = e.what();
      const std::size_t at = m.find("run ");
      REQUIRE(at != std::string::npos);
      CHECK(checked == static_cast<std::size_t>((std::stol(m.substr(at + 4)) - first) / step));  // stopped there
      return std::stol(m.substr(at + 4));
    }
    return -1L;
  };
  CHECK(named(0, 1) == bad[0]);
  // A shard checks its own runs only: the lowest bad one among them.
  for (long step : {2L, 3L}) {
    for (long first = 0; first < step; ++first) {
      long expected = -1;
      for (long id : bad)
        if (id % step == first) {
          expected = id;
          break;
        }
      CHECK(named(first, step) == expected);
    }
  }
  // A grid alone draws nothing: no run is built (the grid scenarios were checked at load).
  const BatchSpec grid = loadBatch(std::string(FORMATION_SOURCE_DIR) + "/config/batch/rbf_grid.yaml", warnings);
  CHECK_FALSE(grid.drawsEachRun());
  std::size_t calls = 0;
  checkDrawnRuns(grid, 0, 1, [&](std::size_t) { ++calls; });
  CHECK(calls == 0);
}

#endif
