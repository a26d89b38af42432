#pragma once
/// \file assignment.hpp
/// Optimal assignment (docs/network.md "Closing ranks"): n agents to m >= n places, each agent its
/// own place, at the least total cost, by the Hungarian method (Kuhn 1955, Munkres 1957) in its
/// O(n^2 m) shortest-augmenting-path form with potentials (as in Jonker & Volgenant 1987 and the
/// textbook e-maxx form): row by row, each row's augmenting path found by a Dijkstra-like scan
/// over the columns on reduced costs c_ij - u_i - v_j.
///
/// closeRanks: the UAVs that remain after a loss to the formation's slots (as many slots as
/// UAVs or more: then some stay empty), minimising the total travel, the sum of the straight-line
/// distances |p_i - s_slot(i)| (not squared: the quantity asked for is the distance flown, and
/// in the plane an optimal assignment of this cost has no two crossing paths, since uncrossing
/// two crossing segments shortens their sum by the triangle inequality; the sum of squares would
/// instead favour evening out the longest moves). Ties between equal travels (UAVs and slots on
/// a line: shifting two UAVs one slot each or moving one two slots) go to the least sum of
/// squared distances, by a term close_ranks_tie_break x |p - s|^2 added to each cost: the shift,
/// in which no UAV's path runs through another's place. `total` is the travel alone.
///
/// Ties: the method takes the rows in index order and, among columns of equal reduced cost, the
/// lowest index, so equal-cost optima resolve the same way on every run and platform (all costs
/// equal: agent i gets place i).
///
/// Storage: AssignmentSolver(capacity) allocates once for up to `capacity` places (the cost matrix
/// capacity^2 doubles, and O(capacity) work arrays); solve and closeRanks allocate nothing, and
/// refuse (ok false) a problem larger than the capacity, more agents than places, or a cost that
/// is not finite.

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "formation/types.hpp"

namespace formation {

/// What solve() found.
struct AssignmentResult {
  bool ok = false;   ///< false: n > m, m > capacity, or a cost not finite (the output untouched)
  double total = 0;  ///< the least total cost
};

class AssignmentSolver {
 public:
  explicit AssignmentSolver(int capacity = 0) { reserve(capacity); }

  /// Sizes the storage for up to `capacity` places (allocates).
  void reserve(int capacity) {
    capacity_ = capacity > 0 ? capacity : 0;
    const std::size_t c = static_cast<std::size_t>(capacity_);
    cost_.assign(c * c, 0.0);
    u_.assign(c + 1, 0.0);
    v_.assign(c + 1, 0.0);
    minv_.assign(c + 1, 0.0);
    p_.assign(c + 1, 0);
    way_.assign(c + 1, 0);
    used_.assign(c + 1, 0);
  }
  int capacity() const { return capacity_; }

  /// Assigns n agents to m places (n <= m <= capacity) at the least total of cost(i, j)
  /// (i < n, j < m, finite); place[i] receives agent i's place. Allocates nothing.
  template <class Cost> AssignmentResult solve(int n, int m, Cost&& cost, int* place) {
    AssignmentResult r;
    if (n < 0 || n > m || m > capacity_) return r;
    const std::size_t M = static_cast<std::size_t>(m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) {
        const double c = static_cast<double>(cost(i, j));
        if (!std::isfinite(c)) return r;
        cost_[static_cast<std::size_t>(i) * M + static_cast<std::size_t>(j)] = c;
      }
    const double inf = std::numeric_limits<double>::infinity();
    // 1-based rows i and columns j; column 0 is the virtual start of each augmenting path.
    for (int j = 0; j <= m; ++j) {
      v_[j] = 0;
      p_[j] = 0;
      way_[j] = 0;
    }
    for (int i = 0; i <= n; ++i) u_[i] = 0;
    for (int i = 1; i <= n; ++i) {
      p_[0] = i;
      int j0 = 0;
      for (int j = 0; j <= m; ++j) {
        minv_[j] = inf;
        used_[j] = 0;
      }
      do {
        used_[j0] = 1;
        const int i0 = p_[j0];
        double delta = inf;
        int j1 = 0;
        const double* row = cost_.data() + static_cast<std::size_t>(i0 - 1) * M;
        for (int j = 1; j <= m; ++j) {
          if (used_[j]) continue;
          const double cur = row[j - 1] - u_[i0] - v_[j];
          if (cur < minv_[j]) {
            minv_[j] = cur;
            way_[j] = j0;
          }
          if (minv_[j] < delta) {
            delta = minv_[j];
            j1 = j;
          }
        }
        for (int j = 0; j <= m; ++j) {
          if (used_[j]) {
            u_[p_[j]] += delta;
            v_[j] -= delta;
          } else {
            minv_[j] -= delta;
          }
        }
        j0 = j1;
      } while (p_[j0] != 0);
      do {
        const int j1 = way_[j0];
        p_[j0] = p_[j1];
        j0 = j1;
      } while (j0 != 0);
    }
    double total = 0;
    for (int j = 1; j <= m; ++j)
      if (p_[j] != 0) {
        place[p_[j] - 1] = j - 1;
        total += cost_[static_cast<std::size_t>(p_[j] - 1) * M + static_cast<std::size_t>(j - 1)];
      }
    r.ok = true;
    r.total = total;
    return r;
  }

 private:
  int capacity_ = 0;
  std::vector<double> cost_, u_, v_, minv_;
  std::vector<int> p_, way_;
  std::vector<char> used_;
};

/// What closeRanks minimises.
enum class AssignmentCost {
  distance,          ///< the total travel, the sum of |p_i - s_slot(i)| [m]
  squared_distance,  ///< the sum of |p_i - s_slot(i)|^2 [m^2]: for UAVs moving in straight lines
                     ///< at the same time (as in Turpin, Michael & Kumar's CAPT, 2014), no path
                     ///< runs through another UAV's place, where the least travel may send one
                     ///< through another when they stand in a line (equal or nearly equal travels)
};

/// The weight [1/m] of the squared distance in closeRanks' cost: it only breaks ties (at 100 m a
/// move's cost grows by 1e-5 m).
inline constexpr double close_ranks_tie_break = 1e-9;

/// The n remaining UAVs at `uavs` to the m >= n formation slots at `slots` (world frame, the same
/// instant), the least total straight-line travel (ties: the least sum of squares), or with
/// AssignmentCost::squared_distance the least sum of squared distances; slot_of[i] receives UAV
/// i's slot, `total` the travel [m] either way. Allocates nothing (solver from
/// AssignmentSolver(m) or larger).
template <class Scalar>
AssignmentResult closeRanks(AssignmentSolver& solver, const Vec3<Scalar>* uavs, int n,
                            const Vec3<Scalar>* slots, int m, int* slot_of,
                            AssignmentCost cost = AssignmentCost::distance) {
  AssignmentResult r = solver.solve(
      n, m,
      [&](int i, int j) {
        const double d = (uavs[i] - slots[j]).template cast<double>().norm();
        return cost == AssignmentCost::squared_distance ? d * d : d + close_ranks_tie_break * d * d;
      },
      slot_of);
  if (!r.ok) return r;
  r.total = 0;
  for (int i = 0; i < n; ++i)
    r.total += (uavs[i] - slots[slot_of[i]]).template cast<double>().norm();
  return r;
}

}  // namespace formation
