// Formation keeping from neighbours (include/formation/coupling.hpp, docs/network.md): the
// consensus term by hand on three UAVs, its clipping, each graph's adjacency, and the closed loop
// of single integrators: the shape is reached from a perturbed start on connected graphs, not on
// a disconnected one, and the delay margin of first-order consensus.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <formation/coupling.hpp>
#include <formation/network.hpp>
#include <formation/random.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {

std::vector<int> row(const Adjacency& a, int i) { return std::vector<int>(a.begin(i), a.end(i)); }

GraphSpec edges(std::vector<std::array<int, 2>> e) {
  GraphSpec g;
  g.kind = GraphKind::edges;
  g.edges = std::move(e);
  return g;
}

GraphSpec kind(GraphKind k, int nearest = 1, NearestBy by = NearestBy::offsets) {
  GraphSpec g;
  g.kind = k;
  g.nearest = nearest;
  g.by = by;
  return g;
}

// The largest shape error over the pairs: |(p_i - p_j) - (D_i - D_j)| [m].
double shapeError(const std::vector<NeighbourState<double>>& x, const std::vector<V3>& d) {
  double e = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = 0; j < x.size(); ++j) e = std::max(e, ((x[i].position - x[j].position) - (d[i] - d[j])).norm());
  return e;
}

// Single integrators p_i' = u_i (u_i the position correction, k in 1/s) from a perturbed start,
// explicit Euler at dt for `duration`: the final shape error.
double flyIntegrators(const GraphSpec& g, const CouplingParams<double>& p, double duration, double dt = 0.01) {
  const int n = 6;
  std::vector<V3> d(n), zero(n, V3::Zero());
  for (int i = 0; i < n; ++i) d[i] = V3(2.0 * (i % 3), 2.0 * (i / 3), 0.5 * i);
  Random rng(17);
  std::vector<NeighbourState<double>> x(n), next(n);
  for (int i = 0; i < n; ++i) x[i].position = d[i] + V3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
  REQUIRE(validateGraph(g, n).ok());
  Adjacency a = makeAdjacency<double>(g, n, d.data());
  std::vector<V3> positions(n);
  for (double t = 0; t < duration; t += dt) {
    if (g.kind == GraphKind::nearest && g.by == NearestBy::positions) {
      for (int i = 0; i < n; ++i) positions[i] = x[i].position;
      buildNearest(a, positions.data());
    }
    for (int i = 0; i < n; ++i) {
      const auto c = couplingCorrection(p, a, i, x[i], d.data(), zero.data(), [&](int j) { return &x[j]; });
      next[i].position = x[i].position + dt * c.position;
    }
    x = next;
  }
  return shapeError(x, d);
}

}  // namespace

TEST_CASE("coupling: the consensus term by hand on three UAVs", "[coupling]") {
  const std::vector<V3> d = {V3(0, 0, 0), V3(2, 0, 0), V3(0, 2, 0)};
  const std::vector<V3> dv = {V3(0, 0, 0), V3(0, 0, 0), V3(0, 0, 0)};
  NeighbourState<double> own, h1, h2;
  own.position = V3(0.1, 0, 0);
  own.velocity = V3(1, 0, 0);
  h1.position = V3(2.5, 0.2, 0);
  h1.velocity = V3(1.2, 0, 0);
  h2.position = V3(0, 1.6, 0.3);
  h2.velocity = V3(0.9, 0.3, 0);
  const NeighbourState<double>* heard[3] = {nullptr, &h1, &h2};
  CouplingParams<double> p;
  p.gain = 0.5;
  p.velocity_gain = 0.2;
  const Adjacency complete = makeAdjacency<double>(kind(GraphKind::complete), 3);
  // Offset errors e_j = p_j - D_j: e0 = (0.1, 0, 0), e1 = (0.5, 0.2, 0), e2 = (0, -0.4, 0.3).
  // sum_j (e_j - e0) = (0.4, 0.2, 0) + (-0.1, -0.4, 0.3) = (0.3, -0.2, 0.3); x 0.5.
  auto c = couplingCorrection(p, complete, 0, own, d.data(), dv.data(), [&](int j) { return heard[j]; });
  CHECK((c.position - V3(0.15, -0.1, 0.15)).norm() < 1e-15);
  // Velocities: (1.2 - 1, 0, 0) + (0.9 - 1, 0.3, 0) = (0.1, 0.3, 0); x 0.2.
  CHECK((c.velocity - V3(0.02, 0.06, 0)).norm() < 1e-15);
  CHECK(c.heard == 2);
  CHECK_FALSE(c.clipped);
  // The ring of three is the complete graph.
  const Adjacency ring = makeAdjacency<double>(kind(GraphKind::ring), 3);
  auto r = couplingCorrection(p, ring, 0, own, d.data(), dv.data(), [&](int j) { return heard[j]; });
  CHECK(r.position == c.position);
  // Only the edge 0-1: (0.4, 0.2, 0) x 0.5.
  const Adjacency one = makeAdjacency<double>(edges({{0, 1}}), 3);
  auto e = couplingCorrection(p, one, 0, own, d.data(), dv.data(), [&](int j) { return heard[j]; });
  CHECK((e.position - V3(0.2, 0.1, 0)).norm() < 1e-15);
  CHECK(e.heard == 1);
  // UAV 2 not heard from yet: it does not count (the same as the edge alone).
  auto u = couplingCorrection(p, complete, 0, own, d.data(), dv.data(),
                              [&](int j) { return j == 2 ? nullptr : heard[j]; });
  CHECK(u.position == e.position);
  // Moving the whole formation (every p_j and the own position by the same vector) changes nothing.
  NeighbourState<double> own2 = own, g1 = h1, g2 = h2;
  for (auto* s : {&own2, &g1, &g2}) s->position += V3(10, -3, 7);
  const NeighbourState<double>* heard2[3] = {nullptr, &g1, &g2};
  auto m = couplingCorrection(p, complete, 0, own2, d.data(), dv.data(), [&](int j) { return heard2[j]; });
  CHECK((m.position - c.position).norm() < 1e-14);
  // In the shape: no correction.
  NeighbourState<double> s0, s1, s2;
  s0.position = d[0] + V3(1, 1, 1);
  s1.position = d[1] + V3(1, 1, 1);
  s2.position = d[2] + V3(1, 1, 1);
  const NeighbourState<double>* in_shape[3] = {nullptr, &s1, &s2};
  auto z = couplingCorrection(p, complete, 0, s0, d.data(), dv.data(), [&](int j) { return in_shape[j]; });
  CHECK(z.position.norm() == 0.0);
}

TEST_CASE("coupling: the corrections are clipped to their norms, along the same direction", "[coupling]") {
  const std::vector<V3> d = {V3(0, 0, 0), V3(2, 0, 0), V3(0, 2, 0)}, dv(3, V3::Zero());
  NeighbourState<double> own, h1, h2;
  own.position = V3(0.1, 0, 0);
  h1.position = V3(2.5, 0.2, 0);
  h2.position = V3(0, 1.6, 0.3);
  h1.velocity = V3(3, 0, 0);
  const NeighbourState<double>* heard[3] = {nullptr, &h1, &h2};
  CouplingParams<double> p;
  p.gain = 0.5;
  p.velocity_gain = 1;
  p.max_correction = 0.1;  // |(0.15, -0.1, 0.15)| = sqrt(0.055) = 0.2345
  p.max_velocity_correction = 2;
  const Adjacency a = makeAdjacency<double>(kind(GraphKind::complete), 3);
  auto c = couplingCorrection(p, a, 0, own, d.data(), dv.data(), [&](int j) { return heard[j]; });
  CHECK(c.clipped);
  CHECK(c.position.norm() == Approx(0.1).epsilon(1e-15));
  CHECK((c.position - V3(0.15, -0.1, 0.15) * (0.1 / std::sqrt(0.055))).norm() < 1e-15);
  CHECK((c.velocity - V3(2, 0, 0)).norm() < 1e-15);  // (3, 0, 0) clipped to 2 m/s
  p.max_correction = 0.25;
  p.max_velocity_correction = 3;
  auto n = couplingCorrection(p, a, 0, own, d.data(), dv.data(), [&](int j) { return heard[j]; });
  CHECK_FALSE(n.clipped);
  CHECK((n.position - V3(0.15, -0.1, 0.15)).norm() < 1e-15);
}

TEST_CASE("coupling: each graph's adjacency", "[coupling]") {
  const Adjacency c = makeAdjacency<double>(kind(GraphKind::complete), 4);
  CHECK(row(c, 0) == std::vector<int>{1, 2, 3});
  CHECK(row(c, 2) == std::vector<int>{0, 1, 3});
  CHECK(c.entries == 12);
  const Adjacency r = makeAdjacency<double>(kind(GraphKind::ring), 5);
  CHECK(row(r, 0) == std::vector<int>{1, 4});
  CHECK(row(r, 2) == std::vector<int>{1, 3});
  CHECK(row(r, 4) == std::vector<int>{0, 3});
  CHECK(row(makeAdjacency<double>(kind(GraphKind::ring), 2), 1) == std::vector<int>{0});
  CHECK(makeAdjacency<double>(kind(GraphKind::ring), 1).degree(0) == 0);
  CHECK(makeAdjacency<double>(kind(GraphKind::complete), 1).degree(0) == 0);
  // Explicit edges: undirected, duplicates (either way round) once.
  const Adjacency e = makeAdjacency<double>(edges({{0, 1}, {1, 0}, {3, 2}, {1, 3}}), 5);
  CHECK(row(e, 0) == std::vector<int>{1});
  CHECK(row(e, 1) == std::vector<int>{0, 3});
  CHECK(row(e, 2) == std::vector<int>{3});
  CHECK(row(e, 3) == std::vector<int>{1, 2});
  CHECK(e.degree(4) == 0);
  CHECK(e.entries == 6);
  // nearest: 1 on a line at x = 0, 1, 3, 7: 0 -> 1, 1 -> 0, 2 -> 1, 3 -> 2, symmetrised.
  const std::vector<V3> line = {V3(0, 0, 0), V3(1, 0, 0), V3(3, 0, 0), V3(7, 0, 0)};
  const Adjacency n1 = makeAdjacency<double>(kind(GraphKind::nearest, 1), 4, line.data());
  CHECK(row(n1, 0) == std::vector<int>{1});
  CHECK(row(n1, 1) == std::vector<int>{0, 2});
  CHECK(row(n1, 2) == std::vector<int>{1, 3});
  CHECK(row(n1, 3) == std::vector<int>{2});
  CHECK(n1.entries == 6);
  // Ties go to the lower index: UAV 1 at x = 1 between 0 and 2 at equal distance picks 0.
  const std::vector<V3> even = {V3(0, 0, 0), V3(1, 0, 0), V3(2, 0, 0), V3(10, 0, 0), V3(11, 0, 0)};
  Adjacency t = makeAdjacency<double>(kind(GraphKind::nearest, 1), 5, even.data());
  CHECK(row(t, 1) == std::vector<int>{0, 2});  // 1 -> 0 (tie), and 2 -> 1
  CHECK(row(t, 0) == std::vector<int>{1});
  CHECK(row(t, 3) == std::vector<int>{4});
  CHECK_FALSE(t.isConnected());
  const Adjacency n2 = makeAdjacency<double>(kind(GraphKind::nearest, 2), 5, even.data());
  CHECK(row(n2, 3) == std::vector<int>{2, 4});  // 3 -> {4, 2}
  CHECK(row(n2, 2) == std::vector<int>{0, 1, 3, 4});  // 2 -> {1, 0}; 3 and 4 chose 2
  CHECK(n2.isConnected());
  // By positions: rebuilt from the points given, in the same storage.
  Adjacency p = makeAdjacency<double>(kind(GraphKind::nearest, 1, NearestBy::positions), 4, line.data());
  const int* storage = p.neighbours.data();
  const std::vector<V3> moved = {V3(0, 0, 0), V3(5, 0, 0), V3(0.5, 0, 0), V3(5.2, 0, 0)};
  buildNearest(p, moved.data());
  CHECK(row(p, 0) == std::vector<int>{2});
  CHECK(row(p, 1) == std::vector<int>{3});
  CHECK(p.neighbours.data() == storage);
  // Every graph is symmetric.
  for (const Adjacency* g : std::vector<const Adjacency*>{&c, &r, &e, &n1, &t, &n2})
    for (int i = 0; i < g->n; ++i)
      for (const int* j = g->begin(i); j != g->end(i); ++j) CHECK(g->connected(*j, i));
  CHECK(c.isConnected());
  CHECK(r.isConnected());
  CHECK_FALSE(e.isConnected());
  CHECK(c.maxDegree() == 3);
  CHECK(n2.maxDegree() == 4);
}

TEST_CASE("coupling: the graph and the gains are checked with their keys", "[coupling]") {
  char buf[256];
  auto msg = [&](const ParamError& e) {
    formatParamError(e, buf, sizeof buf);
    return std::string(buf);
  };
  CHECK(validateGraph(kind(GraphKind::nearest, 3), 4).ok());
  CHECK(msg(validateGraph(kind(GraphKind::nearest, 4), 4)) ==
        "formation.coupling.graph.nearest: expected an integer from 1 to the number of UAVs - 1, got 4");
  CHECK(msg(validateGraph(kind(GraphKind::nearest, 0), 4)) ==
        "formation.coupling.graph.nearest: expected an integer from 1 to the number of UAVs - 1, got 0");
  CHECK(msg(validateGraph(edges({{0, 1}, {2, 4}}), 4)) ==
        "formation.coupling.graph.edges: expected UAV indices of the formation (0 to n - 1), got 4");
  CHECK(msg(validateGraph(edges({{2, 2}}), 4)) == "formation.coupling.graph.edges: expected two different UAVs per edge, got 2");
  CHECK(msg(validateGraph(kind(GraphKind::complete), 5000)) == "formation.coupling.graph: expected a formation of 1 to 4096 UAVs, got 5000");
  CouplingParams<double> p;
  p.gain = -1;
  CHECK(msg(validateCoupling(p)) == "formation.coupling.gain: expected a number >= 0, got -1");
  p.gain = 1;
  p.max_correction = 0;
  CHECK(msg(validateCoupling(p)) == "formation.coupling.max_correction: expected a number > 0 (m; infinity: none), got 0");
}

TEST_CASE("coupling: single integrators reach the shape from a perturbed start on every connected graph", "[coupling]") {
  CouplingParams<double> p;
  p.gain = 1;  // 1/s for p' = u
  const double start = [] {
    CouplingParams<double> none;
    return flyIntegrators(kind(GraphKind::complete), none, 0.01);
  }();
  CHECK(start > 2.0);  // the perturbed start, unchanged without a gain
  CHECK(flyIntegrators(kind(GraphKind::complete), p, 10) < 1e-6);
  CHECK(flyIntegrators(kind(GraphKind::ring), p, 30) < 1e-3);
  CHECK(flyIntegrators(kind(GraphKind::nearest, 2), p, 30) < 1e-3);
  CHECK(flyIntegrators(kind(GraphKind::nearest, 2, NearestBy::positions), p, 30) < 1e-3);
  CHECK(flyIntegrators(edges({{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}}), p, 60) < 1e-3);  // a path
  // Clipped to 5 cm per second of correction: slower, there all the same.
  CouplingParams<double> clipped = p;
  clipped.max_correction = 0.05;
  CHECK(flyIntegrators(kind(GraphKind::complete), clipped, 200) < 1e-3);
  // Three components that never hear each other keep their relative errors.
  CHECK(flyIntegrators(edges({{0, 1}, {2, 3}, {4, 5}}), p, 60) > 0.5);
}

TEST_CASE("coupling: first-order consensus under a uniform delay: stable below pi / (2 k lambda_max), not above",
          "[coupling]") {
  // Three UAVs on the complete graph: L's eigenvalues 0, 3, 3; lambda_max = 3, k = 1: margin pi / 6 = 0.524 s.
  const int n = 3;
  const double dt = 0.001, k = 1;
  const std::vector<V3> d = {V3(0, 0, 0), V3(2, 0, 0), V3(0, 2, 0)}, dv(n, V3::Zero());
  const Adjacency a = makeAdjacency<double>(kind(GraphKind::complete), n);
  CouplingParams<double> p;
  p.gain = k;
  // own_delayed: the UAV's own state delayed as its neighbours' (x' = -k L x(t - tau)), or its own current one.
  auto fly = [&](double tau, bool own_delayed) {
    const int lag = static_cast<int>(std::lround(tau / dt));
    std::vector<std::vector<NeighbourState<double>>> history;
    std::vector<NeighbourState<double>> x(n);
    x[0].position = V3(1, 0, 0);
    x[1].position = d[1] + V3(0, -1, 0.5);
    x[2].position = d[2];
    for (int s = 0; s < 60000; ++s) {
      history.push_back(x);
      const auto& past = history[history.size() - 1 - std::min<std::size_t>(lag, history.size() - 1)];
      std::vector<NeighbourState<double>> next = x;
      for (int i = 0; i < n; ++i) {
        const auto& own = own_delayed ? past[i] : x[i];
        const auto c = couplingCorrection(p, a, i, own, d.data(), dv.data(), [&](int j) { return &past[j]; });
        next[i].position = x[i].position + dt * c.position;
      }
      x = next;
    }
    return shapeError(x, d);
  };
  CHECK(M_PI / (2 * k * 3) == Approx(0.5236).epsilon(1e-4));
  CHECK(fly(0.4, true) < 1e-3);   // below the margin
  CHECK(fly(0.7, true) > 10.0);   // above it: growing oscillations
  // With its own state current and only the neighbours' delayed, as the law is applied.
  CHECK(fly(0.7, false) < 1e-3);
  CHECK(fly(2.0, false) < 1e-3);
}
