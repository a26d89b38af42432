// The scenario's network, coupling and faults keys (src/scenario_network.cpp): each key read into
// its member of the Scenario (1-based UAVs and rotors of the file 0-based in memory), the
// defaults, the echo that reloads to the same scenario, and the library checks of a scenario
// changed in memory.
#include <catch2/catch.hpp>

#ifdef FORMATION_HAVE_SIM_CORE

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <formation/formation.hpp>

#include "budget.hpp"
#include "scenario.hpp"
#include "yaml_reader.hpp"

using namespace formation;
using namespace formation::sim;

namespace {

const double inf = std::numeric_limits<double>::infinity();

const char* const kHead = R"(name: net
duration: 4.0
dt: 0.01
settle_time: 1.0
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
)";

const char* const kRotors = R"(plant:
  rotors: {configuration: plus, thrust_coefficient: 8.54858e-06, torque_coefficient: 1.3677728e-07, max_speed: 838.0}
)";

std::string threeUavs(const std::string& formation_extra = "") {
  return std::string("formation:\n  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]\n"
                     "  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]\n") +
         formation_extra;
}

/// Every key of the network, coupling and faults, none at its default.
std::string everyKey() {
  return std::string(kHead) + kRotors +
         threeUavs("  coupling:\n    gain: 0.5\n    velocity_gain: 0.25\n    max_correction: 1.5\n"
                   "    max_velocity_correction: 0.75\n    graph: {edges: [[1, 2], [3, 2]]}\n  on_loss: close_ranks\n") +
         R"(network:
  leader:
    rate: 40
    latency: 0.04
    jitter: 0.01
    burst: {p_enter: 0.01, p_leave: 0.2, loss: 0.9}
    range: 200
    origin: [1, 2, 3]
  neighbours:
    rate: 20
    latency: 0.02
    jitter: 0.005
    loss: 0.1
    range: 10
  prediction: extrapolate
faults:
  - {uav: 2, at: 2.5, type: lost}
  - {uav: 1, at: 1.5, type: rotor, rotor: 3, efficiency: 0.6}
  - {uav: 3, at: 0.5, type: link_down}
)";
}

Scenario load(const std::string& text, std::vector<Warning>& warnings) {
  return loadScenarioFromString(text, "net.yaml", warnings);
}
Scenario load(const std::string& text) {
  std::vector<Warning> warnings;
  return load(text, warnings);
}

/// The error of loading `text`; fails the test when it loads.
InputError errorOf(const std::string& text) {
  try {
    load(text);
  } catch (const InputError& e) {
    return e;
  }
  FAIL("the scenario loaded");
  return InputError("", 0, 0, "");
}

bool hasWarning(const std::vector<Warning>& w, const std::string& text) {
  for (const auto& x : w)
    if (x.message.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("scenario network: every key of network, coupling and faults is read into its member, UAVs and rotors 0-based",
          "[scenario][network]") {
  const Scenario s = load(everyKey());
  REQUIRE(s.has_network);
  const NetworkSpec& n = s.network;
  REQUIRE(n.has_leader);
  CHECK(n.leader.rate == 40);
  CHECK(n.leader.latency == 0.04);
  CHECK(n.leader.jitter == 0.01);
  CHECK(n.leader.has_burst);
  CHECK(n.leader.burst.p_enter == 0.01);
  CHECK(n.leader.burst.p_leave == 0.2);
  CHECK(n.leader.burst.loss == 0.9);
  CHECK(n.leader.loss == 0);
  CHECK(n.leader.range == 200);
  CHECK(n.leader.origin == V3(1, 2, 3));
  REQUIRE(n.has_neighbours);
  CHECK(n.neighbours.rate == 20);
  CHECK(n.neighbours.latency == 0.02);
  CHECK(n.neighbours.jitter == 0.005);
  CHECK(n.neighbours.loss == 0.1);
  CHECK_FALSE(n.neighbours.has_burst);
  CHECK(n.neighbours.range == 10);
  CHECK(n.neighbours.origin == V3::Zero());
  CHECK(n.prediction == Prediction::extrapolate);

  REQUIRE(s.has_coupling);
  CHECK(s.coupling.params.gain == 0.5);
  CHECK(s.coupling.params.velocity_gain == 0.25);
  CHECK(s.coupling.params.max_correction == 1.5);
  CHECK(s.coupling.params.max_velocity_correction == 0.75);
  CHECK(s.coupling.graph.kind == GraphKind::edges);
  REQUIRE(s.coupling.graph.edges.size() == 2);
  CHECK(s.coupling.graph.edges[0] == std::array<int, 2>{0, 1});  // [1, 2] in the file
  CHECK(s.coupling.graph.edges[1] == std::array<int, 2>{2, 1});  // [3, 2]
  CHECK(s.on_loss == OnLoss::close_ranks);

  REQUIRE(s.faults.size() == 3);  // in the file's order
  CHECK(s.faults[0].type == FaultType::lost);
  CHECK(s.faults[0].uav == 1);
  CHECK(s.faults[0].at == 2.5);
  CHECK(s.faults[1].type == FaultType::rotor);
  CHECK(s.faults[1].uav == 0);
  CHECK(s.faults[1].at == 1.5);
  CHECK(s.faults[1].rotor == 2);  // rotor 3 in the file
  CHECK(s.faults[1].efficiency == 0.6);
  CHECK(s.faults[2].type == FaultType::link_down);
  CHECK(s.faults[2].uav == 2);
  CHECK(s.faults[2].at == 0.5);
  CHECK(s.hasNetworkOutputs());
  CHECK(s.flownTogether());
}

TEST_CASE("scenario network: a key left out takes the library's default; without the sections nothing is set",
          "[scenario][network]") {
  SECTION("no network, coupling or faults") {
    const Scenario s = load(std::string(kHead) + threeUavs());
    CHECK_FALSE(s.has_network);
    CHECK_FALSE(s.has_coupling);
    CHECK(s.faults.empty());
    CHECK(s.on_loss == OnLoss::keep);
    CHECK_FALSE(s.hasNetworkOutputs());
    const std::string echo = scenarioToYaml(s);
    for (const char* key : {"\nnetwork:", "\nfaults:", "\n  coupling:", "\n  on_loss:"}) CHECK(echo.find(key) == std::string::npos);
  }
  SECTION("an empty leader link: LinkModel's defaults (50 Hz, no delay, no loss, no range limit)") {
    const Scenario s = load(std::string(kHead) + threeUavs() + "network:\n  leader: {}\n");
    REQUIRE(s.has_network);
    CHECK(s.network.has_leader);
    CHECK_FALSE(s.network.has_neighbours);
    const LinkModel d;
    CHECK(s.network.leader.rate == d.rate);
    CHECK(s.network.leader.rate == 50);
    CHECK(s.network.leader.latency == 0);
    CHECK(s.network.leader.jitter == 0);
    CHECK(s.network.leader.loss == 0);
    CHECK_FALSE(s.network.leader.has_burst);
    CHECK(s.network.leader.range == inf);
    CHECK(s.network.leader.origin == V3::Zero());
    CHECK(s.network.prediction == Prediction::hold);
  }
  SECTION("a burst channel's keys left out: BurstChannel's defaults") {
    const Scenario s = load(std::string(kHead) + threeUavs() + "network:\n  neighbours:\n    burst: {p_enter: 0.1}\n");
    CHECK(s.network.neighbours.has_burst);
    CHECK(s.network.neighbours.burst.p_enter == 0.1);
    CHECK(s.network.neighbours.burst.p_leave == 1);
    CHECK(s.network.neighbours.burst.loss == 1);
  }
  SECTION("a coupling of gains only: the complete graph, no clip, keep") {
    const Scenario s = load(std::string(kHead) + threeUavs("  coupling: {gain: 0.3}\n"));
    REQUIRE(s.has_coupling);
    CHECK(s.coupling.params.gain == 0.3);
    CHECK(s.coupling.params.velocity_gain == 0);
    CHECK(s.coupling.params.max_correction == inf);
    CHECK(s.coupling.params.max_velocity_correction == inf);
    CHECK(s.coupling.graph.kind == GraphKind::complete);
    CHECK(s.on_loss == OnLoss::keep);
  }
  SECTION("the graphs: ring, nearest by offsets (the default) and by positions") {
    Scenario s = load(std::string(kHead) + threeUavs("  coupling: {gain: 0.3, graph: ring}\n"));
    CHECK(s.coupling.graph.kind == GraphKind::ring);
    s = load(std::string(kHead) + threeUavs("  coupling: {gain: 0.3, graph: {nearest: 2}}\n"));
    CHECK(s.coupling.graph.kind == GraphKind::nearest);
    CHECK(s.coupling.graph.nearest == 2);
    CHECK(s.coupling.graph.by == NearestBy::offsets);
    s = load(std::string(kHead) + threeUavs("  coupling: {gain: 0.3, graph: {nearest: 1, by: positions}}\n"));
    CHECK(s.coupling.graph.nearest == 1);
    CHECK(s.coupling.graph.by == NearestBy::positions);
  }
  SECTION("limits given as .inf: none") {
    const Scenario s = load(std::string(kHead) + threeUavs("  coupling: {gain: 0.3, max_correction: .inf}\n") +
                            "network:\n  neighbours: {range: +.inf}\n");
    CHECK(s.coupling.params.max_correction == inf);
    CHECK(s.network.neighbours.range == inf);
  }
}

TEST_CASE("scenario network: the echo writes every key, defaults filled in, and reloads to the same scenario",
          "[scenario][network]") {
  const Scenario first = load(everyKey());
  const std::string echo = scenarioToYaml(first);
  const Scenario second = load(echo);
  CHECK(scenarioToYaml(second) == echo);
  CHECK(second.network.leader.burst.p_leave == first.network.leader.burst.p_leave);
  CHECK(second.network.leader.origin == first.network.leader.origin);
  CHECK(second.coupling.graph.edges == first.coupling.graph.edges);
  REQUIRE(second.faults.size() == first.faults.size());
  for (std::size_t i = 0; i < first.faults.size(); ++i) {
    CHECK(second.faults[i].type == first.faults[i].type);
    CHECK(second.faults[i].uav == first.faults[i].uav);
    CHECK(second.faults[i].at == first.faults[i].at);
    CHECK(second.faults[i].rotor == first.faults[i].rotor);
    CHECK(second.faults[i].efficiency == first.faults[i].efficiency);
  }
  // The echo's own forms: 1-based UAVs and rotors, .inf for no limit, one of loss and burst.
  CHECK(echo.find("    graph: {edges: [[1, 2], [3, 2]]}\n") != std::string::npos);
  CHECK(echo.find("  - {uav: 1, at: 1.5, type: rotor, rotor: 3, efficiency: 0.6}\n") != std::string::npos);
  CHECK(echo.find("    burst: {p_enter: 0.01, p_leave: 0.2, loss: 0.9}\n") != std::string::npos);
  CHECK(echo.find("  prediction: extrapolate\n") != std::string::npos);

  // Defaults filled in: a bare leader link and coupling echo every key.
  const Scenario bare = load(std::string(kHead) + threeUavs("  coupling: {gain: 0.3, graph: {nearest: 1}}\n") +
                             "network:\n  leader: {}\nfaults:\n  - {uav: 1, at: 1, type: link_down}\n");
  const std::string e = scenarioToYaml(bare);
  CHECK(e.find("network:\n  leader:\n    rate: 50.0\n    latency: 0.0\n    jitter: 0.0\n    loss: 0.0\n    range: .inf\n"
               "    origin: [0.0, 0.0, 0.0]\n  prediction: hold\n") != std::string::npos);
  CHECK(e.find("  coupling:\n    gain: 0.3\n    velocity_gain: 0.0\n    max_correction: .inf\n"
               "    max_velocity_correction: .inf\n    graph: {nearest: 1, by: offsets}\n  on_loss: keep\n") !=
        std::string::npos);
  CHECK(scenarioToYaml(load(e)) == e);
}

TEST_CASE("scenario network: the loader's warnings: links, coupling and faults with nothing to act on",
          "[scenario][network]") {
  std::vector<Warning> w;
  load(std::string(kHead) + threeUavs() + "faults:\n  - {uav: 1, at: 1, type: link_down}\n", w);
  CHECK(hasWarning(w, "faults[0].type: a link_down fault with no network and no formation.coupling"));
  w.clear();
  load(std::string(kHead) + threeUavs("  on_loss: close_ranks\n"), w);
  CHECK(hasWarning(w, "formation.on_loss: close_ranks with no UAV lost"));
  w.clear();
  load(std::string(kHead) + threeUavs("  coupling: {graph: ring}\n"), w);
  CHECK(hasWarning(w, "formation.coupling: gain and velocity_gain are both 0"));
  w.clear();
  load(std::string(kHead) + threeUavs("  coupling: {gain: 1, graph: {edges: [[1, 2]]}}\n"), w);
  CHECK(hasWarning(w, "formation.coupling.graph: the graph is not connected"));
  w.clear();
  load(std::string(kHead) + threeUavs("  coupling: {gain: 1, graph: {edges: [[1, 2], [2, 3]]}}\n  on_loss: close_ranks\n") +
           "network:\n  leader: {rate: 100}\nfaults:\n  - {uav: 1, at: 1, type: lost}\n",
       w);
  CHECK(w.empty());  // a connected graph, a UAV lost, a rate of one message a step: nothing to say
  load(std::string(kHead) + threeUavs() + "network:\n  leader: {rate: 150}\n", w);
  CHECK(hasWarning(w, "network.leader.rate: 150.0 Hz is above the step rate 1 / dt = 100.0 Hz"));
}

TEST_CASE("scenario network: errors name the key at its place", "[scenario][network]") {
  const InputError a = errorOf(std::string(kHead) + threeUavs("  coupling:\n    gain: 1\n    graph: {edges: [[1, 2], [2, 4]]}\n"));
  CHECK(a.line == 12);
  CHECK(a.column == 33);
  CHECK(std::string(a.what()).find("formation.coupling.graph.edges[1][1]: expected an integer from 1 to 3") != std::string::npos);
  const InputError b = errorOf(std::string(kHead) + threeUavs() + "faults:\n  - {uav: 1, at: 1, type: rotor, rotor: 1, efficiency: 0.5}\n");
  CHECK(std::string(b.what()).find("faults[0].type: a rotor fault needs plant.rotors") != std::string::npos);
  const InputError c = errorOf(std::string(kHead) + threeUavs() + "network:\n  leader: {loss: 0.1, burst: {p_enter: 0.1}}\n");
  CHECK(std::string(c.what()).find("network.leader: give loss") != std::string::npos);
}

TEST_CASE("scenario network: validateScenarioParams checks a scenario's links and coupling changed in memory",
          "[scenario][network]") {
  Scenario s = load(everyKey());
  CHECK(validateScenarioParams(s).ok());
  Scenario t = s;
  t.network.neighbours.rate = 0;
  ParamError e = validateScenarioParams(t);
  CHECK(paramErrorMessage(e) == "network.neighbours.rate: expected a number > 0 (Hz), got 0.0");
  t = s;
  t.network.leader.latency = 2000;  // 40 Hz x 2000 s: 80003 messages in flight
  e = validateScenarioParams(t);
  CHECK(std::string(e.key) == "rate");
  CHECK(std::string(e.section) == "network.leader");
  t = s;
  t.coupling.graph.edges.push_back({0, 3});  // no fourth UAV
  e = validateScenarioParams(t);
  CHECK(std::string(e.section) == "formation.coupling.graph");
  CHECK(std::string(e.key) == "edges");
  t = s;
  t.coupling.params.gain = -1;
  CHECK(paramErrorMessage(validateScenarioParams(t)) == "formation.coupling.gain: expected a number >= 0, got -1.0");
  t = s;
  t.has_network = false;  // a link not flown is not checked
  t.network.leader.rate = -1;
  CHECK(validateScenarioParams(t).ok());
}

TEST_CASE("scenario network: the field tables list the links' and the coupling's keys with their rules",
          "[scenario][network][fields]") {
  CHECK(fieldKeys<LinkModel>() == std::vector<std::string>{"rate", "latency", "jitter", "loss", "range", "origin"});
  CHECK(fieldKeys<BurstChannel>() == std::vector<std::string>{"p_enter", "p_leave", "loss"});
  CHECK(fieldKeys<CouplingParams<double>>() ==
        std::vector<std::string>{"gain", "velocity_gain", "max_correction", "max_velocity_correction"});
  LinkModel m;
  CHECK(validateFields("network.leader", m).ok());
  m.range = inf;  // no limit
  CHECK(validateFields("network.leader", m).ok());
  m.range = 0;
  CHECK(std::string(validateFields("network.leader", m).key) == "range");
  BurstChannel b;
  b.p_leave = 1.5;
  CHECK(std::string(validateFields("network.leader.burst", b).key) == "p_leave");
  CouplingParams<double> c;
  c.max_velocity_correction = std::nan("");
  CHECK(std::string(validateFields("formation.coupling", c).key) == "max_velocity_correction");
}

TEST_CASE("scenario network: the step budget counts each link's messages before the run", "[scenario][network][budget]") {
  Scenario s = load(everyKey());
  // leader 40 Hz x 4 s x 3 UAVs, neighbours 20 Hz x 4 s x 3 x 2 ordered pairs; one controller
  CHECK(networkMessages(s) == Approx(480.0L + 480.0L));
  const ResourceEstimate e = estimateResources(s, TraceFormat::npy);
  CHECK(e.messages == Approx(960.0L));
  CHECK(e.message_work == Approx(960.0L * kMessageSteps));
  CHECK(e.work == Approx(400.0L * 3 + e.message_work));
  s.network.leader.rate = 1000;  // above the step rate: one message a step, 400 of them
  CHECK(networkMessages(s) == Approx(400.0L * 3 + 480.0L));
  s.controllers = {"bsmc", "smc"};
  CHECK(networkMessages(s) == Approx(2 * (400.0L * 3 + 480.0L)));

  // 1000 UAVs over 20,000 s: 2e9 steps, within the default budget of 1e10; their neighbour link
  // at 50 Hz adds 1e12 messages (1e10 steps) and the run is refused before it starts.
  Scenario big = load(std::string(kHead) + threeUavs() + "network:\n  neighbours: {rate: 50}\n");
  big.offsets.clear();
  big.initial_positions.clear();
  for (int i = 0; i < 1000; ++i) {
    big.offsets.push_back(V3(0.5 * (i % 10), 0.5 * ((i / 10) % 10), 0.5 * (i / 100)));
    big.initial_positions.push_back(big.offsets.back() + V3(0, 0, 5));
  }
  big.initial_yaws.assign(1000, 0.0);
  big.duration = 20000;
  big.output_dt = 10000;
  ResourceBudget b;
  b.max_output_bytes = 1LL << 50;
  const ResourceEstimate w = estimateResources(big, TraceFormat::npy);
  CHECK(w.steps == 2000000000LL);
  CHECK(w.messages == Approx(50.0L * 20000 * 1000 * 999));
  try {
    checkBudget(big, w, b);
    FAIL("not refused");
  } catch (const InputError& err) {
    const std::string m = err.what();
    CHECK(m.find("for network: 9.99e+11 messages of its links") != std::string::npos);
    CHECK(m.find("lower the rates of network's links") != std::string::npos);
  }
  big.has_network = false;
  CHECK_NOTHROW(checkBudget(big, estimateResources(big, TraceFormat::npy), b));
}

#endif  // FORMATION_HAVE_SIM_CORE
