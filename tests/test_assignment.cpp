// Optimal assignment (include/formation/assignment.hpp): the Hungarian method against brute force
// over every assignment on random instances (n <= 8, square and with spare places), ties resolved
// the same way every time, closing ranks after a loss, and the refusals.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <formation/assignment.hpp>
#include <formation/random.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {

// The least total over every injective map of n agents into m places (m!/(m-n)! of them), and
// the number of maps within 1e-9 of it.
double bruteForce(int n, int m, const std::vector<double>& c, int& optima, std::vector<int>& best) {
  std::vector<int> cols(m);
  std::iota(cols.begin(), cols.end(), 0);
  double least = std::numeric_limits<double>::infinity();
  std::vector<std::vector<int>> seen;
  // every permutation of the m columns; the first n entries are an injective map (each map
  // appears (m - n)! times, counted once by skipping permutations whose tail is not sorted)
  do {
    if (!std::is_sorted(cols.begin() + n, cols.end())) continue;
    double total = 0;
    for (int i = 0; i < n; ++i) total += c[i * m + cols[i]];
    if (total < least - 1e-9) {
      least = total;
      optima = 1;
      best.assign(cols.begin(), cols.begin() + n);
    } else if (std::abs(total - least) <= 1e-9) {
      ++optima;
    }
  } while (std::next_permutation(cols.begin(), cols.end()));
  return least;
}

}  // namespace

TEST_CASE("assignment: the Hungarian method gives brute force's least total on 2400 random instances", "[assignment]") {
  Random rng(20240527);
  AssignmentSolver solver(9);
  int instances = 0, unique = 0;
  for (int n = 1; n <= 8; ++n)
    for (int spare = 0; spare <= 1; ++spare)
      for (int k = 0; k < 150; ++k) {
        const int m = n + spare;
        std::vector<V3> uavs(n), slots(m);
        for (auto& p : uavs) p = V3(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(0, 5));
        for (auto& s : slots) s = V3(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(0, 5));
        std::vector<double> c(static_cast<std::size_t>(n * m));
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < m; ++j) c[i * m + j] = (uavs[i] - slots[j]).norm();
        int optima = 0;
        std::vector<int> best;
        const double least = bruteForce(n, m, c, optima, best);
        std::vector<int> slot_of(n, -1);
        const AssignmentResult r = closeRanks(solver, uavs.data(), n, slots.data(), m, slot_of.data());
        REQUIRE(r.ok);
        // a valid assignment: each UAV its own slot
        std::vector<int> sorted = slot_of;
        std::sort(sorted.begin(), sorted.end());
        CHECK(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
        CHECK(sorted.front() >= 0);
        CHECK(sorted.back() < m);
        double total = 0;
        for (int i = 0; i < n; ++i) total += c[i * m + slot_of[i]];
        CHECK(total == Approx(least).epsilon(1e-12));
        CHECK(r.total == Approx(least).epsilon(1e-12));
        if (optima == 1) {
          CHECK(slot_of == best);
          ++unique;
        }
        ++instances;
      }
  CHECK(instances == 2400);
  CHECK(unique > 2300);  // continuous random costs: almost every optimum is unique
}

TEST_CASE("assignment: integer costs with many ties: brute force's total, the same answer every time", "[assignment]") {
  Random rng(5);
  AssignmentSolver solver(8);
  int tied = 0;
  for (int k = 0; k < 300; ++k) {
    const int n = 2 + k % 7;
    const int m = n;
    std::vector<double> c(static_cast<std::size_t>(n * m));
    for (auto& x : c) x = std::floor(rng.uniform(0, 3));  // 0, 1 or 2: ties everywhere
    int optima = 0;
    std::vector<int> best;
    const double least = bruteForce(n, m, c, optima, best);
    tied += optima > 1;
    std::vector<int> a(n), b(n);
    auto cost = [&](int i, int j) { return c[i * m + j]; };
    const AssignmentResult r = solver.solve(n, m, cost, a.data());
    REQUIRE(r.ok);
    CHECK(r.total == least);  // small integers: exact
    AssignmentSolver fresh(m);
    fresh.solve(n, m, cost, b.data());
    CHECK(a == b);  // the same optimum from a solver reused or new
  }
  CHECK(tied > 100);
  // All costs equal: agent i gets place i.
  std::vector<int> place(6);
  solver.solve(6, 6, [](int, int) { return 1.0; }, place.data());
  CHECK(place == std::vector<int>{0, 1, 2, 3, 4, 5});
  solver.solve(3, 6, [](int, int) { return 1.0; }, place.data());
  CHECK(std::vector<int>(place.begin(), place.begin() + 3) == std::vector<int>{0, 1, 2});
}

TEST_CASE("assignment: closing ranks after a loss moves the fewest metres", "[assignment]") {
  // A line of five slots 2 m apart; UAV 2 (the middle one) is lost; the four others are at
  // their slots. Keeping the slots of 0, 1, 3, 4 costs nothing: the middle slot stays empty.
  std::vector<V3> slots, uavs;
  for (int i = 0; i < 5; ++i) slots.push_back(V3(2.0 * i, 0, 5));
  for (int i : {0, 1, 3, 4}) uavs.push_back(slots[i]);
  AssignmentSolver solver(5);
  std::vector<int> slot_of(4);
  AssignmentResult r = closeRanks(solver, uavs.data(), 4, slots.data(), 5, slot_of.data());
  REQUIRE(r.ok);
  CHECK(slot_of == std::vector<int>{0, 1, 3, 4});
  CHECK(r.total == 0.0);
  // Four slots for four UAVs (the shape of four, 2 m apart, from x = 0): shifting the two on the
  // right in by one slot each (2 + 2 m) and moving the last one across (4 m, through the place of
  // the one at x = 6) both total 4 m; the tie goes to the shift (8 m^2 against 16 m^2).
  std::vector<V3> four(slots.begin(), slots.begin() + 4);
  r = closeRanks(solver, uavs.data(), 4, four.data(), 4, slot_of.data());
  REQUIRE(r.ok);
  CHECK(r.total == Approx(4.0).epsilon(1e-15));
  CHECK(slot_of == std::vector<int>{0, 1, 2, 3});
  // UAVs at a square's corners, each slot near the next corner round: each UAV goes to the slot
  // near it (0.14 m each), none across the square.
  const std::vector<V3> square = {V3(0, 0, 0), V3(1, 0, 0), V3(1, 1, 0), V3(0, 1, 0)};
  const std::vector<V3> targets = {V3(0.1, 1.1, 0), V3(-0.1, 0.1, 0), V3(1.1, -0.1, 0), V3(0.9, 0.9, 0)};
  r = closeRanks(solver, square.data(), 4, targets.data(), 4, slot_of.data());
  REQUIRE(r.ok);
  CHECK(slot_of == std::vector<int>{1, 2, 3, 0});
}

TEST_CASE("assignment: on a line the least travel may send a UAV through another's place; the least squares does not", "[assignment]") {
  // Slots at x = 0, 2, 4, 6; UAVs at 0, 2, 6 and 8 (the last 1 cm off the line). The least travel
  // sends the UAV at 8 to x = 4 through the place of the one at 6 (4.0000125 m against
  // 4.000025 m for the shift); the least sum of squares shifts the two (8 m^2 against 16 m^2).
  const std::vector<V3> slots = {V3(0, 0, 5), V3(2, 0, 5), V3(4, 0, 5), V3(6, 0, 5)};
  const std::vector<V3> uavs = {V3(0, 0, 5), V3(2, 0, 5), V3(6, 0, 5), V3(8, 0.01, 5)};
  AssignmentSolver solver(4);
  std::vector<int> slot_of(4);
  AssignmentResult r = closeRanks(solver, uavs.data(), 4, slots.data(), 4, slot_of.data());
  REQUIRE(r.ok);
  CHECK(slot_of == std::vector<int>{0, 1, 3, 2});
  CHECK(r.total == Approx(std::sqrt(16 + 1e-4)).epsilon(1e-12));
  r = closeRanks(solver, uavs.data(), 4, slots.data(), 4, slot_of.data(), AssignmentCost::squared_distance);
  REQUIRE(r.ok);
  CHECK(slot_of == std::vector<int>{0, 1, 2, 3});
  CHECK(r.total == Approx(2 + std::sqrt(4 + 1e-4)).epsilon(1e-12));  // the travel, not the squares
}

TEST_CASE("assignment: more UAVs than slots, past the capacity or a non-finite cost: refused, nothing written", "[assignment]") {
  AssignmentSolver solver(4);
  std::vector<int> out(5, -7);
  CHECK_FALSE(solver.solve(3, 2, [](int, int) { return 1.0; }, out.data()).ok);
  CHECK_FALSE(solver.solve(5, 5, [](int, int) { return 1.0; }, out.data()).ok);
  CHECK_FALSE(solver.solve(2, 2, [](int i, int) { return i ? std::nan("") : 1.0; }, out.data()).ok);
  CHECK(out == std::vector<int>(5, -7));
  CHECK(solver.solve(0, 3, [](int, int) { return 1.0; }, out.data()).ok);
  CHECK(solver.capacity() == 4);
}
