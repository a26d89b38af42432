// The downwash field's grid search (include/formation/downwash.hpp DownwashField::computeGrid)
// against its all-pairs loop (computeAllPairs), bit for bit: random clouds of 2 to 300 vehicles
// (dense stacks where most vehicles sit in several wakes, sparse ones, vehicles exactly at the
// wake's edges), other wake parameters, vehicles that neither cast nor feel a wake, a vehicle
// beyond the grid's cells; and compute() takes the grid from grid_from vehicles on.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <formation/downwash.hpp>
#include <formation/random.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {

// Whether two doubles are the same bits (NaN included).
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The vehicles whose force or speed differ in any bit between the two fields.
int differing(const DownwashField<double>& a, const DownwashField<double>& b) {
  int bad = 0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    bool same = sameBits(a.speed[j], b.speed[j]);
    for (int k = 0; k < 3; ++k) same = same && sameBits(a.force[j][k], b.force[j][k]);
    bad += !same;
  }
  return bad;
}

// n vehicles in a box `side` wide and `height` high, thrusts about hover, a few tilted; with
// `odd` some inactive, some without thrust and one not finite.
DownwashField<double> cloud(std::size_t n, double side, double height, std::uint64_t seed, bool odd) {
  Random rng(seed);
  DownwashField<double> f(n);
  for (std::size_t i = 0; i < n; ++i) {
    f.position[i] = V3(rng.uniform(-side, side), rng.uniform(-side, side), rng.uniform(0, height));
    f.thrust[i] = rng.uniform(5.0, 9.0);
    f.euler[i] = V3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-3, 3));
    if (!odd) continue;
    const double u = rng.uniform();
    if (u < 0.05) f.active[i] = 0;
    else if (u < 0.1) f.thrust[i] = 0;
    else if (u < 0.12) f.thrust[i] = -1;
  }
  if (odd && n > 3) f.position[n / 2].x() = std::numeric_limits<double>::quiet_NaN();
  return f;
}

int g_columns = 0, g_cylinders = 0;  // the grid searches of each kind compare() made

// The field of f by both paths: the number of vehicles that differ; `wakes` the vehicles in a wake.
int compare(const DownwashField<double>& f, const DownwashParams<double>& p, int* wakes = nullptr) {
  DownwashField<double> grid = f, pairs = f;
  REQUIRE(grid.computeGrid(p));
  (grid.columns() ? g_columns : g_cylinders) += 1;
  pairs.computeAllPairs(p);
  if (wakes)
    for (double s : pairs.speed) *wakes += s > 0;
  return differing(grid, pairs);
}

}  // namespace

TEST_CASE("downwash grid: the same bits as all pairs on random clouds of 2 to 300 vehicles", "[downwash][spatial_grid]") {
  const DownwashParams<double> p;
  int wakes = 0, clouds = 0;
  for (std::size_t n : {2u, 3u, 5u, 10u, 31u, 32u, 64u, 100u, 200u, 300u})
    for (int shape = 0; shape < 4; ++shape) {
      // dense stacks (a few metres across, many wakes), a formation's spread, sparse, tall
      const double side = shape == 0 ? 1.0 : shape == 1 ? 0.4 * std::sqrt(double(n)) + 1 : shape == 2 ? 40.0 : 3.0;
      const double height = shape == 3 ? 40.0 : shape == 2 ? 20.0 : 8.0;
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        INFO("n " << n << " shape " << shape << " seed " << seed);
        CHECK(compare(cloud(n, side, height, n * 100 + shape * 10 + seed, seed == 2), p, &wakes) == 0);
        ++clouds;
      }
    }
  // The clouds put most vehicles in some wake (the comparison is of sums, not of zeros).
  CHECK(wakes > 3000);
  CHECK(clouds == 120);
  // Both searches: columns (a formation at most 3 ranges high) and cylinders (taller).
  CHECK(g_columns >= 60);
  CHECK(g_cylinders >= 20);
}

TEST_CASE("downwash grid: other wake parameters, vehicles at the wake's edges, the sum's order", "[downwash][spatial_grid]") {
  DownwashParams<double> p;
  int wakes = 0;
  // A short range and a fast spread; a long range and a narrow wake; a wide wake at the rotors.
  for (int variant = 0; variant < 3; ++variant) {
    p = DownwashParams<double>{};
    if (variant == 0) p.range = 1.5, p.spread = 0.5;
    if (variant == 1) p.range = 60, p.spread = 0.01, p.wake_radius = 0.1;
    if (variant == 2) p.wake_radius = 3, p.range = 4;
    for (std::size_t n : {20u, 150u}) {
      INFO("variant " << variant << " n " << n);
      CHECK(compare(cloud(n, 2.0, 12.0, 77 + n + variant, true), p, &wakes) == 0);
    }
  }
  CHECK(wakes > 100);
  // Vehicles exactly range below, just inside the radial cutoff at that depth, and just beyond.
  p = DownwashParams<double>{};
  const double edge = DownwashParams<double>::radial_cutoff * p.halfWidth(p.range);
  DownwashField<double> f(6);
  f.position = {V3(0, 0, 20), V3(0, 0, 10), V3(std::nextafter(edge, 0.0), 0, 10), V3(0, std::nextafter(edge, 0.0), 10),
                V3(edge, 0, 10), V3(-2, 0, std::nextafter(10.0, 0.0))};
  for (double& t : f.thrust) t = 7.0;
  int edge_wakes = 0;
  CHECK(compare(f, p, &edge_wakes) == 0);
  CHECK(edge_wakes == 3);  // 1, 2 and 3 in 0's wake; 4 at the cutoff and 5 beyond the range are not
  // Many wakes summed at one vehicle: 300 vehicles stacked 0.03 m apart over one at the bottom;
  // the sum is not associative, so only the all-pairs order gives these bits.
  DownwashField<double> stack(301);
  for (std::size_t i = 0; i < 301; ++i) {
    stack.position[i] = V3(0.001 * double(i % 7), 0.001 * double(i % 5), 1 + 0.03 * double(300 - i));
    stack.thrust[i] = 6 + 0.01 * double(i);
  }
  CHECK(compare(stack, p) == 0);
}

TEST_CASE("downwash grid: refused beyond its cells, a query beyond them, and compute()'s choice", "[downwash][spatial_grid]") {
  const DownwashParams<double> p;
  // A casting vehicle beyond 2^28 cells: the grid refuses (nothing computed); compute() falls
  // back on all pairs.
  DownwashField<double> far = cloud(60, 2, 8, 5, false);
  far.position[7] = V3(1e12, 0, 5);
  DownwashField<double> pairs = far;
  CHECK_FALSE(far.computeGrid(p));
  pairs.computeAllPairs(p);
  far.compute(p);
  CHECK(differing(far, pairs) == 0);
  // A vehicle beyond them that casts nothing (no thrust) still feels the others': its sum
  // over all of them, in order.
  DownwashField<double> lone = cloud(60, 2, 8, 6, false);
  lone.position[3] = V3(1e12, 0, 5);
  lone.thrust[3] = 0;
  CHECK(compare(lone, p) == 0);
  // compute(): the grid from grid_from vehicles on, all pairs below; the same bits. A range that
  // is not a number the grid takes (the parameters are the caller's): all pairs.
  DownwashField<double> a = cloud(40, 2, 8, 7, true), b = a;
  b.grid_from = 1000;
  a.compute(p);
  b.compute(p);
  CHECK(differing(a, b) == 0);
  DownwashParams<double> inf = p;
  inf.range = std::numeric_limits<double>::infinity();
  CHECK_FALSE(a.computeGrid(inf));
}

TEST_CASE("downwash grid: float vehicles, the same bits as all pairs", "[downwash][spatial_grid][float]") {
  Random rng(3);
  int bad = 0, wakes = 0;
  const DownwashParams<float> p;
  for (int rep = 0; rep < 20; ++rep) {
    DownwashField<float> grid(200);
    for (std::size_t i = 0; i < 200; ++i) {
      grid.position[i] = Vec3<float>(float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)), float(rng.uniform(0, 12)));
      grid.thrust[i] = float(rng.uniform(5, 9));
    }
    DownwashField<float> pairs = grid;
    REQUIRE(grid.computeGrid(p));
    pairs.computeAllPairs(p);
    for (std::size_t j = 0; j < 200; ++j) {
      bad += !(std::memcmp(&grid.speed[j], &pairs.speed[j], sizeof(float)) == 0 &&
               std::memcmp(grid.force[j].data(), pairs.force[j].data(), 3 * sizeof(float)) == 0);
      wakes += pairs.speed[j] > 0;
    }
  }
  CHECK(bad == 0);
  CHECK(wakes > 2000);
}
