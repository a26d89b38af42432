// The uniform spatial grid (include/formation/spatial_grid.hpp): the same neighbour sets as all
// pairs on random clouds (dense and sparse, double and float), all points in one cell, points on
// the cells' borders and exactly at the range, the largest coordinates it takes and the inputs it
// refuses.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <formation/random.hpp>
#include <formation/spatial_grid.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {

template <class Scalar> std::vector<std::size_t> gridSet(const SpatialGrid<Scalar>& g, std::size_t i) {
  std::vector<std::size_t> s;
  g.forEachNeighbour(i, [&](std::size_t j) { s.push_back(j); });
  std::sort(s.begin(), s.end());
  return s;
}

template <class Scalar> std::vector<std::size_t> bruteSet(const std::vector<Vec3<Scalar>>& p, std::size_t i, double r) {
  std::vector<std::size_t> s;
  forEachNeighbourAllPairs(p.data(), p.size(), i, r, [&](std::size_t j) { s.push_back(j); });
  return s;
}

int g_dense = 0, g_hashed = 0;  // the builds of each kind mismatches() made

// Every point's neighbour set from the grid against all pairs; the number of differing sets.
template <class Scalar> int mismatches(const std::vector<Vec3<Scalar>>& p, double r, long* pairs = nullptr) {
  SpatialGrid<Scalar> g(p.size());
  REQUIRE(g.build(p.data(), p.size(), r));
  (g.dense() ? g_dense : g_hashed) += 1;
  int bad = 0;
  long total = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto a = gridSet(g, i), b = bruteSet(p, i, r);
    bad += a != b;
    total += static_cast<long>(b.size());
  }
  long grid_pairs = 0;
  g.forEachPair([&](std::size_t i, std::size_t j) {
    grid_pairs += 1;
    bad += !(i < j);
  });
  bad += grid_pairs * 2 != total;
  if (pairs) *pairs = grid_pairs;
  return bad;
}

template <class Scalar> std::vector<Vec3<Scalar>> cloud(std::size_t n, double side, std::uint64_t seed, double offset = 0) {
  Random rng(seed);
  std::vector<Vec3<Scalar>> p(n);
  for (auto& x : p)
    x = Vec3<Scalar>(static_cast<Scalar>(offset + rng.uniform(-side, side)), static_cast<Scalar>(offset + rng.uniform(-side, side)),
                     static_cast<Scalar>(rng.uniform(-side, side)));
  return p;
}

}  // namespace

TEST_CASE("spatial grid: the same neighbour sets as all pairs on random clouds", "[spatial_grid]") {
  long pairs = 0;
  for (std::size_t n : {1u, 2u, 10u, 100u, 1000u, 3000u})
    for (double r : {0.3, 2.0, 10.0, 100.0}) {
      CHECK(mismatches(cloud<double>(n, 20, n * 31 + static_cast<std::uint64_t>(r * 10)), r, &pairs) == 0);
    }
  // The last one (3000 points, r = 100 over a 40 m cube): every pair.
  CHECK(pairs == 3000L * 2999 / 2);
  // Sparse: 2000 points over 10 km with r = 5 m (most cells hold one point, buckets collide).
  CHECK(mismatches(cloud<double>(2000, 5000, 4), 5.0, &pairs) == 0);
  // Dense: 2000 points in 2 m with r = 0.5.
  CHECK(mismatches(cloud<double>(2000, 1, 5), 0.5, &pairs) == 0);
  CHECK(pairs > 10000);
  // float points (the distance test in double, as all pairs make it).
  CHECK(mismatches(cloud<float>(1500, 10, 6), 1.5) == 0);
  // negative and positive coordinates straddling 0 on every axis.
  CHECK(mismatches(cloud<double>(500, 3, 7, -1.0), 1.0) == 0);
  // Both ways of finding a cell's bucket were taken: the bounding box's cells indexed directly
  // (a compact cloud) and hashed (a spread one).
  CHECK(g_dense >= 8);
  CHECK(g_hashed >= 8);
  SpatialGrid<double> g(2000);
  const std::vector<V3> compact = cloud<double>(2000, 10, 8), spread = cloud<double>(2000, 5000, 8);
  REQUIRE(g.build(compact.data(), compact.size(), 5.0));
  CHECK(g.dense());
  REQUIRE(g.build(spread.data(), spread.size(), 5.0));
  CHECK_FALSE(g.dense());
}

TEST_CASE("spatial grid: all points in one cell: every point neighbours every other", "[spatial_grid]") {
  std::vector<V3> p = cloud<double>(300, 0.2, 9, 0.25);  // a 0.4 m cube inside one 1 m cell
  SpatialGrid<double> g(300);
  REQUIRE(g.build(p.data(), p.size(), 1.0));
  for (std::size_t i = 0; i < p.size(); ++i) CHECK(gridSet(g, i).size() == 299);
  // and all at the same point
  std::vector<V3> same(50, V3(3, -2, 1));
  REQUIRE(g.build(same.data(), same.size(), 0.1));
  for (std::size_t i = 0; i < same.size(); ++i) CHECK(gridSet(g, i).size() == 49);
}

TEST_CASE("spatial grid: points on the cells' borders and at exactly the range", "[spatial_grid]") {
  // A lattice of spacing exactly r = 0.5 (exact in binary): each point's neighbours are the
  // lattice points at distance 0.5 exactly (the test is <= r), 6 inside, fewer on the faces.
  std::vector<V3> lattice;
  for (int x = -3; x <= 3; ++x)
    for (int y = -3; y <= 3; ++y)
      for (int z = -3; z <= 3; ++z) lattice.push_back(V3(0.5 * x, 0.5 * y, 0.5 * z));
  SpatialGrid<double> g(lattice.size());
  REQUIRE(g.build(lattice.data(), lattice.size(), 0.5));
  for (std::size_t i = 0; i < lattice.size(); ++i) {
    const V3& q = lattice[i];
    int expected = 0;
    for (int k = 0; k < 3; ++k) expected += (q[k] > -1.5) + (q[k] < 1.5);
    CHECK(static_cast<int>(gridSet(g, i).size()) == expected);
  }
  CHECK(mismatches(lattice, 0.5) == 0);
  // The diagonal at distance sqrt(3) r just inside or outside the range.
  CHECK(mismatches(lattice, 0.5 * std::sqrt(3.0)) == 0);
  CHECK(mismatches(lattice, 0.5 * std::sqrt(2.0)) == 0);
  // Points exactly on the cells' borders (multiples of the cell side) and one ulp either side.
  const double r = 0.7, side = r * SpatialGrid<double>::side_margin;
  std::vector<V3> borders;
  for (int k = -4; k <= 4; ++k)
    for (double d : {-1.0, 0.0, 1.0}) {
      const double x = std::nextafter(k * side, k * side + d);
      borders.push_back(V3(x, 0, 0));
      borders.push_back(V3(0, x, 0.35));
      borders.push_back(V3(x, x, -x));
      borders.push_back(V3(x + r, 0, 0));  // r from a border point
    }
  CHECK(mismatches(borders, r) == 0);
}

TEST_CASE("spatial grid: coordinates up to 2^28 cells, and beyond them, a non-finite point or range refused", "[spatial_grid]") {
  // 1000 points around 2e8 m with r = 1 m (cells of ~1 m: 2e8 < 2^28 = 2.68e8): still exact.
  CHECK(mismatches(cloud<double>(1000, 5, 11, 2.0e8), 1.0) == 0);
  CHECK(mismatches(cloud<double>(1000, 5, 12, -2.0e8), 1.0) == 0);
  SpatialGrid<double> g(4);
  std::vector<V3> p = {V3(0, 0, 0), V3(1, 1, 1), V3(3e8, 0, 0), V3(0, 0, 0)};
  CHECK_FALSE(g.build(p.data(), 4, 1.0));
  CHECK(g.firstBad() == 2);
  CHECK(g.size() == 0);
  CHECK(g.build(p.data(), 4, 10.0));  // the same point with 10 m cells: 3e7 cells
  p[1].y() = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(g.build(p.data(), 4, 10.0));
  CHECK(g.firstBad() == 1);
  p[1].y() = std::numeric_limits<double>::infinity();
  CHECK_FALSE(g.build(p.data(), 4, 10.0));
  p[1] = V3(1, 1, 1);
  for (double r : {0.0, -1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(), 1e-320}) {
    CHECK_FALSE(g.build(p.data(), 4, r));
    CHECK(g.firstBad() == 4);
  }
  std::vector<V3> five(5, V3::Zero());
  CHECK_FALSE(g.build(five.data(), 5, 1.0));  // past the capacity
  CHECK(g.build(five.data(), 4, 1.0));
}

TEST_CASE("spatial grid: the points within range of any query point", "[spatial_grid]") {
  const std::vector<V3> p = cloud<double>(800, 10, 13);
  SpatialGrid<double> g(p.size());
  REQUIRE(g.build(p.data(), p.size(), 1.5));
  Random rng(14);
  int bad = 0;
  for (int k = 0; k < 500; ++k) {
    const V3 q(rng.uniform(-12, 12), rng.uniform(-12, 12), rng.uniform(-12, 12));
    std::vector<std::size_t> a, b;
    REQUIRE(g.forEachWithin(q, [&](std::size_t j) { a.push_back(j); }));
    std::sort(a.begin(), a.end());
    for (std::size_t j = 0; j < p.size(); ++j)
      if ((p[j] - q).squaredNorm() <= 1.5 * 1.5) b.push_back(j);
    bad += a != b;
  }
  CHECK(bad == 0);
  // far outside the points' box, on every side
  int far = 0;
  for (const V3& q : {V3(1000, 0, 0), V3(0, -1000, 0), V3(0, 0, 1000), V3(-11.4, -11.4, -11.4)})
    CHECK(g.forEachWithin(q, [&](std::size_t) { ++far; }));
  CHECK(far == 0);
  CHECK_FALSE(g.forEachWithin(V3(std::nan(""), 0, 0), [](std::size_t) {}));
}
