// docs/network.md's C++ snippets, compiled and run as printed: each one below (at column 0,
// between the context it needs and the checks of what it gave), and a test that every ```cpp
// block of the page appears in this file line for line (its #include and using lines aside), so
// the page and this file cannot drift apart.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <formation/assignment.hpp>
#include <formation/coupling.hpp>
#include <formation/formation.hpp>
#include <formation/network.hpp>
#include <formation/spatial_grid.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {
std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("docs/network.md: the leader link snippet runs", "[network][docs]") {
  const double dt = 0.01;
  const std::uint64_t scenario_seed = 1;
  const int i = 2;
  const int steps = 1000;
  const LeaderTrajectory<double> path = HarmonicTrajectory<double>::inspectionPath();
  const V3 position_i(10, 0, 5), offset(0, -2, 0);
  FollowerReference<double> reference;
// clang-format off
LinkModel m;                      // network.leader
m.rate = 50;                      // Hz
m.latency = 0.04;                 // s
m.jitter = 0.01;                  // s
m.has_burst = true;               // instead of m.loss
m.burst = BurstChannel{0.01, 0.2, 0.9};
m.range = 200;                    // m from m.origin
if (const ParamError e = validateLink(m, "network.leader", dt)) { /* formatParamError(e, ...) */ }

// UAV i's leader link: its own stream, its ring sized once
LinkData<LeaderSample<double>> link =
    makeLinkData<LeaderSample<double>>(m, dt, linkSeed(scenario_seed, LinkKind::leader, 0, i));
for (int k = 0; k < steps; ++k) {  // every step: send, receive, use
  const double t = k * dt;
  if (sendDue(m, link, t)) send(m, link, t, evaluate(path, t), leaderDistance(m, position_i));
  receive(link, t);
  if (recordUse(link, t)) {
    const LeaderSample<double> leader = heard(link.rx, t, Prediction::extrapolate);
    reference = followerReference(leader, offset);  // as without a network
  }
}
const LinkCounters& c = link.counters;  // sent, received, lost, meanAge(), max_age
  // clang-format on
  CHECK(c.sent == 500);  // 50 Hz for 10 s
  CHECK(c.sent == c.received + c.lost + link.inFlight());
  CHECK(c.meanAge() > 0.04);
  CHECK(c.meanAge() < 0.2);
  // the last reference: the leader's path at about 9.99 s, extrapolated from its last message
  const V3 truth = followerReference(evaluate(path, 9.99), offset).translation.position;
  CHECK((reference.translation.position - truth).norm() < 0.05);
}

TEST_CASE("docs/network.md: the coupling snippet runs", "[coupling][docs]") {
  const int n = 4, i = 1;
  const std::vector<V3> offsets = {V3(0, 0, 0), V3(2, 0, 0), V3(4, 0, 0), V3(6, 0, 0)};
  const std::vector<V3> offset_rates(n, V3::Zero());
  std::vector<NeighbourState<double>> states(n);
  for (int j = 0; j < n; ++j) states[j].position = offsets[j] + V3(0, 0, 5);
  states[i].position += V3(0.4, 0, 0);  // UAV 1 0.4 m off its place
// clang-format off
GraphSpec g;
g.kind = GraphKind::nearest;      // complete | ring | nearest | edges
g.nearest = 2;                    // K
if (const ParamError e = validateGraph(g, n)) { /* ... */ }
Adjacency a = makeAdjacency<double>(g, n, offsets.data());  // by the desired offsets
CouplingParams<double> p;
p.gain = 0.5;
p.velocity_gain = 0.2;
p.max_correction = 1.0;           // m
// UAV i, with what it last heard of each neighbour (nullptr: nothing yet)
const CouplingCorrection<double> corr =
    couplingCorrection(p, a, i, states[i], offsets.data(), offset_rates.data(),
                       [&](int j) { return &states[j]; });
// reference.position += corr.position; reference.velocity += corr.velocity;
  // clang-format on
  // UAV 1's two nearest are 0 and 2 (2 m), and 3 chose 1 among its two: three neighbours, each
  // pulling it back by 0.4 m: 0.5 x 3 x (-0.4) = -0.6 m along x.
  CHECK(corr.heard == 3);
  CHECK((corr.position - V3(-0.6, 0, 0)).norm() < 1e-12);
}

TEST_CASE("docs/network.md: the assignment snippet runs", "[assignment][docs]") {
  const int n = 4;
  const std::vector<V3> slots = {V3(0, 0, 5), V3(2, 0, 5), V3(4, 0, 5), V3(6, 0, 5)};
  const std::vector<V3> remaining = {slots[0], slots[1], slots[3]};  // UAV 2 lost
// clang-format off
AssignmentSolver solver(n);       // storage for up to n slots, once
std::vector<int> slot_of(n - 1);
const AssignmentResult r =
    closeRanks(solver, remaining.data(), n - 1, slots.data(), n, slot_of.data());
// r.ok, r.total (m); remaining UAV k flies to slot slot_of[k]
  // clang-format on
  CHECK(r.ok);
  CHECK(r.total == 0.0);
  CHECK(slot_of == std::vector<int>{0, 1, 3});
}

TEST_CASE("docs/network.md: the spatial grid snippet runs", "[spatial_grid][docs]") {
  const std::size_t n = 4, i = 1;
  const std::vector<V3> positions = {V3(0, 0, 5), V3(2, 0, 5), V3(4, 0, 5), V3(8, 0, 5)};
  std::vector<char> near(n, 0);
  int pairs = 0;
// clang-format off
SpatialGrid<double> grid(n);      // storage for up to n points, once
if (grid.build(positions.data(), n, 5.0)) {         // every step: a counting sort
  grid.forEachNeighbour(i, [&](std::size_t j) { near[j] = 1; });  // within 5 m of UAV i
  grid.forEachPair([&](std::size_t u, std::size_t v) { pairs += u < v; });  // each pair once
}
  // clang-format on
  CHECK(near == std::vector<char>{1, 0, 1, 0});  // 2 m and 2 m; 8 - 2 = 6 m is too far
  CHECK(pairs == 4);                             // 0-1, 0-2, 1-2, 2-3 (4 m); 0-3 8 m, 1-3 6 m
}

TEST_CASE("docs/network.md: every C++ block of the page is in this file, line for line", "[network][docs]") {
  const std::string doc = readFile(FORMATION_SOURCE_DIR "/docs/network.md");
  const std::string self = readFile(FORMATION_SOURCE_DIR "/tests/test_network_docs.cpp");
  REQUIRE(!doc.empty());
  REQUIRE(!self.empty());
  std::istringstream in(doc);
  std::string line, block;
  bool inside = false;
  int blocks = 0;
  while (std::getline(in, line)) {
    if (!inside && line == "```cpp") {
      inside = true;
      block.clear();
      continue;
    }
    if (inside && line == "```") {
      inside = false;
      ++blocks;
      // the block's first code line to its last, without its includes and using lines
      while (!block.empty() && block.front() == '\n') block.erase(0, 1);
      INFO("block " << blocks << ":\n" << block);
      CHECK(self.find(block) != std::string::npos);
      continue;
    }
    if (inside && line.rfind("#include", 0) != 0 && line.rfind("using namespace", 0) != 0) block += line + "\n";
  }
  CHECK(blocks == 4);
}
