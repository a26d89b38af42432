#pragma once
/// \file coupling.hpp
/// Formation keeping from neighbours (docs/network.md "Coupling"): each UAV corrects the
/// reference it tracks toward its desired offsets from what it last heard of its neighbours,
/// the consensus-based formation control of Ren & Beard ("Distributed Consensus in
/// Multi-vehicle Cooperative Control", Springer 2008, ch. 2, consensus for single integrators):
///
///   r_i  += clip( k   sum_j a_ij ((p_j - Delta_j) - (p_i - Delta_i)),  max_correction )
///   r_i' += clip( k_v sum_j a_ij ((v_j - Delta_j') - (v_i - Delta_i')), max_velocity_correction )
///
/// p_j, v_j what UAV i last heard of UAV j (network.hpp: held or extrapolated), p_i, v_i its own
/// measured state, Delta_i its desired offset in the world frame at this time (for a virtual
/// leader formation Rot_z(psi_L) Delta_i of paper eq. 3) and Delta_i' its rate; a_ij the graph's
/// adjacency (0 or 1); clip(x, c) = x min(1, c / |x|) (the norm). A neighbour not heard from
/// yet does not count (its a_ij is 0 until its first message).
///
/// Stability, as background (results for the model named, not for the closed loop of a
/// quadrotor, which tests/test_coupling.cpp checks on single integrators): for single
/// integrators p_i' = u_i with this u_i and no delay, the errors p_i - Delta_i reach agreement,
/// i.e. the formation reaches its shape, exactly when the (undirected) graph is connected and the
/// gain is positive (Ren & Beard 2008, ch. 2); the convergence rate
/// is k lambda_2(L), L the graph's Laplacian. With the same constant delay tau on a UAV's own
/// state and on its neighbours' (x' = -k L x(t - tau)), first-order consensus is stable iff
/// tau < pi / (2 k lambda_max(L)) (Olfati-Saber & Murray, IEEE TAC 49(9), 2004);
/// lambda_max(L) <= 2 max degree (Gershgorin), so tau < pi / (4 k max degree) is enough. The law
/// above uses the UAV's own current state and delayed neighbours' states; for that variant of the
/// single-integrator model the test shows agreement well past that margin.
///
/// Graphs: complete, ring (i with i - 1 and i + 1, mod n), nearest: K (i with its K nearest,
/// symmetrised: j is a neighbour of i when j is among i's K nearest or i among j's, so the
/// graph is undirected; nearest by the desired offsets (a fixed graph, the default) or by the
/// current positions (rebuilt each step), distances tied broken by the lower index), or explicit
/// edges (undirected, 0-based UAV indices). Adjacency holds the graph in compressed rows, each
/// row sorted; makeAdjacency sizes it once (complete: n (n - 1) entries; nearest: 2 n K), and
/// rebuilding it (buildNearest) or applying the law (couplingCorrection) allocates nothing.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <tuple>
#include <vector>

#include "formation/types.hpp"
#include "formation/validate.hpp"

namespace formation {

/// The most UAVs a coupled formation may have (a complete graph of them holds n (n - 1) entries).
inline constexpr int max_coupled_uavs = 4096;

enum class GraphKind { complete, ring, nearest, edges };
/// What `nearest: K` measures its distances on.
enum class NearestBy {
  offsets,    ///< the desired offsets: a fixed graph
  positions,  ///< the current positions: rebuilt each step (buildNearest)
};

/// The graph as a scenario names it.
struct GraphSpec {
  GraphKind kind = GraphKind::complete;
  int nearest = 1;                        ///< K (kind nearest)
  NearestBy by = NearestBy::offsets;      ///< (kind nearest)
  std::vector<std::array<int, 2>> edges;  ///< (kind edges) undirected, 0-based
};

/// The law's gains. Defaults: no correction.
template <class Scalar> struct CouplingParams {
  Scalar gain = 0;  ///< k: the position correction is k x the summed offset error [m]
  Scalar velocity_gain =
      0;  ///< k_v: the velocity correction is k_v x the summed velocity error [m/s]
  Scalar max_correction =
      std::numeric_limits<Scalar>::infinity();  ///< [m] the position correction's norm
  Scalar max_velocity_correction =
      std::numeric_limits<Scalar>::infinity();  ///< [m/s] the velocity correction's norm
};

/// `formation.coupling`: the keys of CouplingParams (fields.hpp); `graph` beside them (a GraphSpec).
template <class Scalar> constexpr auto fields(Tag<CouplingParams<Scalar>>) {
  using S = CouplingParams<Scalar>;
  return std::make_tuple(
      field("gain", &S::gain, rules::nonnegative, "",
            "k: the position correction is k x the summed offset error"),
      field("velocity_gain", &S::velocity_gain, rules::nonnegative, "",
            "k_v: the velocity correction is k_v x the summed velocity error"),
      field("max_correction", &S::max_correction, rules::positive_or_none, "m",
            "the position correction's norm at most"),
      field("max_velocity_correction", &S::max_velocity_correction, rules::positive_or_none, "m/s",
            "the velocity correction's norm at most"));
}

/// The graph in compressed rows: the neighbours of i are neighbours[offsets[i] .. offsets[i+1]).
struct Adjacency {
  int n = 0;
  std::vector<int> offsets;     ///< n + 1
  std::vector<int> neighbours;  ///< capacity fixed by makeAdjacency
  std::size_t entries = 0;      ///< entries in use
  // work space of buildNearest (sized by makeAdjacency for kind nearest)
  int k = 0;
  std::vector<int> directed;  ///< n K: each UAV's K nearest
  std::vector<double> best;   ///< K: their squared distances (one row at a time)
  std::vector<int> cursor;    ///< n

  int degree(int i) const { return offsets[i + 1] - offsets[i]; }
  const int* begin(int i) const { return neighbours.data() + offsets[i]; }
  const int* end(int i) const { return neighbours.data() + offsets[i + 1]; }
  bool connected(int i, int j) const { return std::binary_search(begin(i), end(i), j); }
  int maxDegree() const {
    int d = 0;
    for (int i = 0; i < n; ++i) d = std::max(d, degree(i));
    return d;
  }
  /// Whether the graph is connected (a breadth-first search; a check made once, it allocates).
  bool isConnected() const {
    if (n <= 1) return true;
    std::vector<char> seen(static_cast<std::size_t>(n), 0);
    std::vector<int> queue;
    queue.reserve(static_cast<std::size_t>(n));
    queue.push_back(0);
    seen[0] = 1;
    for (std::size_t head = 0; head < queue.size(); ++head)
      for (const int* w = begin(queue[head]); w != end(queue[head]); ++w)
        if (!seen[*w]) {
          seen[*w] = 1;
          queue.push_back(*w);
        }
    return queue.size() == static_cast<std::size_t>(n);
  }
};

/// A graph of n UAVs: n from 1 to max_coupled_uavs; nearest K from 1 to n - 1; each edge two
/// different indices from 0 to n - 1.
inline ParamError validateGraph(const GraphSpec& g, int n) {
  const char* s = "formation.coupling";
  if (n < 1 || n > max_coupled_uavs)
    return detail::paramError(s, "graph", "a formation of 1 to 4096 UAVs", n, true);
  if (g.kind == GraphKind::nearest && (g.nearest < 1 || g.nearest > n - 1))
    return detail::paramError("formation.coupling.graph", "nearest",
                              "an integer from 1 to the number of UAVs - 1", g.nearest, true);
  if (g.kind == GraphKind::edges)
    for (const auto& e : g.edges) {
      for (int v : e)
        if (v < 0 || v >= n)
          return detail::paramError("formation.coupling.graph", "edges",
                                    "UAV indices of the formation (0 to n - 1)", v, true);
      if (e[0] == e[1])
        return detail::paramError("formation.coupling.graph", "edges",
                                  "two different UAVs per edge", e[0], true);
    }
  return {};
}

namespace detail {
// Fills the rows from an undirected edge list given as a callable over (emit(i, j)) pairs, each
// undirected edge emitted once; rows sorted, duplicates removed.
template <class Emit> void fillRows(Adjacency& a, Emit&& emitAll) {
  const int n = a.n;
  std::fill(a.offsets.begin(), a.offsets.end(), 0);
  emitAll([&](int i, int j) {
    ++a.offsets[i + 1];
    ++a.offsets[j + 1];
  });
  for (int i = 0; i < n; ++i) a.offsets[i + 1] += a.offsets[i];
  for (int i = 0; i < n; ++i) a.cursor[i] = a.offsets[i];
  emitAll([&](int i, int j) {
    a.neighbours[a.cursor[i]++] = j;
    a.neighbours[a.cursor[j]++] = i;
  });
  // sort each row and drop duplicates (explicit edges given twice), compacting in place
  int out = 0;
  for (int i = 0; i < n; ++i) {
    int* b = a.neighbours.data() + a.offsets[i];
    int* e = a.neighbours.data() + a.offsets[i + 1];
    std::sort(b, e);
    e = std::unique(b, e);
    const int start = out;
    for (int* p = b; p != e; ++p) a.neighbours[out++] = *p;
    a.offsets[i] = start;
  }
  a.offsets[n] = out;
  a.entries = static_cast<std::size_t>(out);
}
}  // namespace detail

/// Rebuilds a `nearest` graph from `points` (n of them: the desired offsets or the current
/// positions), each UAV with its K nearest (squared distance, ties by the lower index),
/// symmetrised. Allocates nothing (a is from makeAdjacency with kind nearest).
template <class Scalar> void buildNearest(Adjacency& a, const Vec3<Scalar>* points) {
  const int n = a.n, K = a.k;
  for (int i = 0; i < n; ++i) {
    int* row = a.directed.data() + static_cast<std::size_t>(i) * K;
    int filled = 0;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double d2 = (points[j] - points[i]).template cast<double>().squaredNorm();
      // insertion into the sorted K best (distance, then index: j increases, so a tie stays after)
      if (filled == K && !(d2 < a.best[K - 1])) continue;
      int p = filled < K ? filled++ : K - 1;
      while (p > 0 && d2 < a.best[p - 1]) {
        a.best[p] = a.best[p - 1];
        row[p] = row[p - 1];
        --p;
      }
      a.best[p] = d2;
      row[p] = j;
    }
  }
  auto mutual = [&](int i, int j) {  // i among j's K nearest
    const int* r = a.directed.data() + static_cast<std::size_t>(j) * K;
    return std::find(r, r + K, i) != r + K;
  };
  detail::fillRows(a, [&](auto&& emit) {
    for (int i = 0; i < n; ++i) {
      const int* row = a.directed.data() + static_cast<std::size_t>(i) * K;
      for (int q = 0; q < K; ++q) {
        const int j = row[q];
        if (mutual(i, j) && i > j) continue;  // emitted once, from the lower index
        emit(i, j);
      }
    }
  });
}

/// The graph of n UAVs (validateGraph first). `offsets`: the desired offsets (n of them), used by
/// `nearest` by offsets; by positions, the first graph is built from them too, and buildNearest
/// rebuilds it from the positions. Allocates its storage once.
template <class Scalar>
Adjacency makeAdjacency(const GraphSpec& g, int n, const Vec3<Scalar>* offsets = nullptr) {
  Adjacency a;
  a.n = n;
  a.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  a.cursor.assign(static_cast<std::size_t>(n), 0);
  switch (g.kind) {
    case GraphKind::complete:
      a.neighbours.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n > 0 ? n - 1 : 0),
                          0);
      detail::fillRows(a, [&](auto&& emit) {
        for (int i = 0; i < n; ++i)
          for (int j = i + 1; j < n; ++j) emit(i, j);
      });
      break;
    case GraphKind::ring:
      a.neighbours.assign(static_cast<std::size_t>(2 * n), 0);
      detail::fillRows(a, [&](auto&& emit) {
        if (n == 2) emit(0, 1);
        if (n >= 3)
          for (int i = 0; i < n; ++i) emit(i, (i + 1) % n);
      });
      break;
    case GraphKind::edges:
      a.neighbours.assign(2 * g.edges.size(), 0);
      detail::fillRows(a, [&](auto&& emit) {
        for (const auto& e : g.edges) emit(e[0], e[1]);
      });
      break;
    case GraphKind::nearest:
      a.k = g.nearest;
      a.neighbours.assign(static_cast<std::size_t>(2) * n * g.nearest, 0);
      a.directed.assign(static_cast<std::size_t>(n) * g.nearest, 0);
      a.best.assign(static_cast<std::size_t>(g.nearest), 0.0);
      if (offsets) buildNearest(a, offsets);
      break;
  }
  return a;
}

/// The correction of UAV i's reference.
template <class Scalar> struct CouplingCorrection {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();  ///< [m] added to r_i
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();  ///< [m/s] added to r_i'
  int heard = 0;                                 ///< neighbours that counted
  bool clipped = false;                          ///< either correction was clipped
};

/// x scaled to a norm of at most c (c >= 0; infinity: unchanged).
template <class Scalar> Vec3<Scalar> clipNorm(const Vec3<Scalar>& x, Scalar c, bool& clipped) {
  const Scalar norm = x.norm();
  if (norm > c) {
    clipped = true;
    return norm > 0 ? Vec3<Scalar>(x * (c / norm)) : Vec3<Scalar>::Zero();
  }
  return x;
}

/// The law of the file comment for UAV i: `own` its measured state, `offset` and
/// `offset_velocity` the n desired offsets in the world frame and their rates, `heard(j)` a
/// pointer to what i last heard of j (a NeighbourState-like struct with position and velocity),
/// or nullptr when it has heard nothing yet. Allocates nothing.
template <class Scalar, class Heard, class State>
CouplingCorrection<Scalar> couplingCorrection(const CouplingParams<Scalar>& p, const Adjacency& a,
                                              int i, const State& own, const Vec3<Scalar>* offset,
                                              const Vec3<Scalar>* offset_velocity, Heard&& heard) {
  CouplingCorrection<Scalar> c;
  Vec3<Scalar> ep = Vec3<Scalar>::Zero(), ev = Vec3<Scalar>::Zero();
  const Vec3<Scalar> own_p = own.position - offset[i];
  const Vec3<Scalar> own_v = own.velocity - offset_velocity[i];
  for (const int* j = a.begin(i); j != a.end(i); ++j) {
    const auto* h = heard(*j);
    if (!h) continue;
    ++c.heard;
    ep += (h->position - offset[*j]) - own_p;
    ev += (h->velocity - offset_velocity[*j]) - own_v;
  }
  c.position = clipNorm<Scalar>(Vec3<Scalar>(p.gain * ep), p.max_correction, c.clipped);
  c.velocity =
      clipNorm<Scalar>(Vec3<Scalar>(p.velocity_gain * ev), p.max_velocity_correction, c.clipped);
  return c;
}

/// The law's gains checked: gains >= 0, the clips > 0 (infinity: none).
template <class Scalar> ParamError validateCoupling(const CouplingParams<Scalar>& p) {
  const char* s = "formation.coupling";
  if (!rules::isNonnegative(static_cast<double>(p.gain)))
    return detail::paramError(s, "gain", "a number >= 0", static_cast<double>(p.gain));
  if (!rules::isNonnegative(static_cast<double>(p.velocity_gain)))
    return detail::paramError(s, "velocity_gain", "a number >= 0",
                              static_cast<double>(p.velocity_gain));
  if (!(p.max_correction > 0))
    return detail::paramError(s, "max_correction", "a number > 0 (m; infinity: none)",
                              static_cast<double>(p.max_correction));
  if (!(p.max_velocity_correction > 0))
    return detail::paramError(s, "max_velocity_correction", "a number > 0 (m/s; infinity: none)",
                              static_cast<double>(p.max_velocity_correction));
  return {};
}

}  // namespace formation
