// The safety filter's neighbours in the lockstep flight (src/safety_neighbours.hpp): the grid's
// list (locate() then scene()) against all pairs (sceneAllPairs()), the same UAVs in the same
// order (increasing index) with the same bits, on random clouds of 2 to 300 UAVs with some no
// longer flying, UAVs exactly at the horizon, a position not finite (all pairs for that step).
#include <catch2/catch.hpp>

#ifdef FORMATION_HAVE_SIM_CORE
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <formation/random.hpp>

#include "safety_neighbours.hpp"

using namespace formation;
using namespace formation::sim;

namespace {

struct Uav {
  QuadrotorState<double> state;
};

std::vector<Uav> cloud(std::size_t n, double side, std::uint64_t seed) {
  Random rng(seed);
  std::vector<Uav> d(n);
  for (Uav& u : d) {
    u.state.position = V3(rng.uniform(-side, side), rng.uniform(-side, side), rng.uniform(0, side));
    u.state.velocity = V3(rng.normal(), rng.normal(), rng.normal());
  }
  return d;
}

// The UAVs whose scene differs between the grid and all pairs; `listed` counts the neighbours.
int differing(SafetyNeighbours& grid, SafetyNeighbours& pairs, const std::vector<Uav>& d, const std::vector<char>& flying,
              long* listed = nullptr) {
  int bad = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const SafetyScene<double> a = grid.scene(d, flying, i);
    const std::vector<SafetyAgent<double>> got(a.neighbours.data, a.neighbours.data + a.neighbours.size);
    const int boxes = a.obstacles.size;
    const SafetyScene<double> b = pairs.sceneAllPairs(d, flying, i);
    bool same = static_cast<int>(got.size()) == b.neighbours.size && boxes == b.obstacles.size;
    for (std::size_t m = 0; same && m < got.size(); ++m)  // bits: a NaN neighbour is the same NaN
      same = std::memcmp(&got[m], &b.neighbours[static_cast<int>(m)], sizeof got[m]) == 0;
    bad += !same;
    if (listed) *listed += b.neighbours.size;
  }
  return bad;
}

}  // namespace

TEST_CASE("safety neighbours: the grid's lists are all pairs', in index order, on random clouds", "[safety][spatial_grid]") {
  const double horizon = 3.0;
  long listed = 0;
  int clouds = 0;
  for (std::size_t n : {2u, 5u, 31u, 32u, 100u, 300u})
    for (double side : {2.0, 8.0, 30.0})
      for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        const std::vector<Uav> d = cloud(n, side, n * 10 + seed + static_cast<std::uint64_t>(side));
        std::vector<char> flying(n, 1);
        Random rng(seed);
        for (char& f : flying) f = rng.uniform() < 0.9;
        SafetyNeighbours grid(true, horizon, n, {AxisBox<double>{V3(0, 0, 0), V3(1, 1, 1)}});
        SafetyNeighbours pairs(true, horizon, n, {AxisBox<double>{V3(0, 0, 0), V3(1, 1, 1)}});
        grid.grid_from = 0;
        grid.locate(d);
        REQUIRE(grid.located());
        INFO("n " << n << " side " << side << " seed " << seed);
        CHECK(differing(grid, pairs, d, flying, &listed) == 0);
        ++clouds;
      }
  CHECK(clouds == 36);
  CHECK(listed > 10000);
}

TEST_CASE("safety neighbours: at exactly the horizon, a position not finite, the grid from grid_from UAVs", "[safety][spatial_grid]") {
  // UAV 1 exactly 3 m from UAV 0 (a neighbour: <= horizon), UAV 2 just beyond.
  std::vector<Uav> d(40);
  for (std::size_t i = 0; i < d.size(); ++i) d[i].state.position = V3(100 + 10.0 * double(i), 0, 5);
  d[1].state.position = V3(3, 0, 0);
  d[2].state.position = V3(0, std::nextafter(3.0, 4.0), 0);
  d[0].state.position = V3(0, 0, 0);
  const std::vector<char> flying(d.size(), 1);
  SafetyNeighbours grid(true, 3.0, d.size(), {}), pairs(true, 3.0, d.size(), {});
  grid.locate(d);  // 40 UAVs >= grid_from
  REQUIRE(grid.located());
  const SafetyScene<double> sc = grid.scene(d, flying, 0);
  REQUIRE(sc.neighbours.size == 1);
  CHECK(sc.neighbours[0].position == V3(3, 0, 0));
  CHECK(differing(grid, pairs, d, flying) == 0);
  // A position not finite: all pairs for that step (whose test keeps a NaN neighbour).
  d[5].state.position.x() = std::numeric_limits<double>::quiet_NaN();
  grid.locate(d);
  CHECK_FALSE(grid.located());
  CHECK(differing(grid, pairs, d, flying) == 0);
  CHECK(grid.scene(d, flying, 0).neighbours.size == 2);  // UAV 1 and the NaN one
  // Fewer than grid_from UAVs: all pairs.
  std::vector<Uav> few(d.begin(), d.begin() + 10);
  few[5].state.position = V3(1, 1, 1);
  SafetyNeighbours small(true, 3.0, few.size(), {});
  small.locate(few);
  CHECK_FALSE(small.located());
  // The filter off: no neighbours, no boxes.
  SafetyNeighbours off(false, 3.0, d.size(), {AxisBox<double>{V3(0, 0, 0), V3(1, 1, 1)}});
  off.locate(d);
  CHECK(off.scene(d, flying, 0).neighbours.size == 0);
  CHECK(off.scene(d, flying, 0).obstacles.size == 0);
}
#endif
