// The network, coupling and faults in a run (src/formation_network.hpp, flown by flyTogether):
// the leader link's messages counted against a by-hand schedule, the same bits over threads,
// the consensus term by hand inside a run's first step, coupling restoring the shape, a UAV lost
// while the others fly on, closing ranks against brute force, a link going down, a rotor fault.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <formation/formation.hpp>

#include "formation_network.hpp"
#include "output.hpp"
#include "scenario.hpp"
#include "simulation.hpp"

using namespace formation;
using namespace formation::sim;

namespace {

Scenario fromText(const std::string& text) {
  std::vector<Warning> w;
  return loadScenarioFromString(text, "test.yaml", w);
}

// One UAV starting at x = 1 m, its leader hovering at the origin 2 m up; 1 s at dt 0.01.
std::string oneUav(const std::string& controllers = "[bsmc]", const std::string& duration = "1.0") {
  return "name: net\nduration: " + duration + "\ndt: 0.01\noutput_dt: 0.01\nsettle_time: 0.5\ncontrollers: " + controllers +
         "\nleader: {type: hover, position: [0, 0, 2]}\n"
         "formation:\n  offsets: [[0, 0, 0]]\n  initial_positions: [[1, 0, 2]]\n";
}

// Three UAVs in a row 0.6 m apart, at their slots or as given.
std::string threeUavs(const std::string& initial = "[[0, 0, 2], [0.6, 0, 2], [1.2, 0, 2]]", const std::string& duration = "4.0",
                      const std::string& controllers = "[bsmc]") {
  return "name: three\nduration: " + duration + "\ndt: 0.01\noutput_dt: 0.01\ncontrollers: " + controllers +
         "\nleader: {type: hover, position: [0, 0, 2]}\n"
         "formation:\n  offsets: [[0, 0, 0], [0.6, 0, 0], [1.2, 0, 0]]\n  initial_positions: " + initial + "\n";
}

LinkModel link(double rate, double latency, double loss = 0, double jitter = 0) {
  LinkModel m;
  m.rate = rate;
  m.latency = latency;
  m.loss = loss;
  m.jitter = jitter;
  return m;
}

void withLeaderLink(Scenario& s, const LinkModel& m) {
  s.has_network = true;
  s.network.has_leader = true;
  s.network.leader = m;
}

FaultSpec fault(FaultType type, std::size_t uav, double at) {
  FaultSpec f;
  f.type = type;
  f.uav = uav;
  f.at = at;
  return f;
}

}  // namespace

TEST_CASE("the leader link's messages in a run are counted as a by-hand schedule gives them", "[network][closed_loop]") {
  // dt 0.01 s, 10 Hz, latency 0.04 s: sends at 0, 0.1, ..., 0.9 (10), each arriving 0.04 s later,
  // all by the last step (0.99): 10 received, none lost. Used at the 96 steps from 0.04 on, the
  // message in hand then 0.04 to 0.13 s old: 9 cycles of 0.04 .. 0.13 and one of 0.04 .. 0.09.
  Scenario s = fromText(oneUav());
  withLeaderLink(s, link(10, 0.04));
  REQUIRE(s.hasNetworkOutputs());
  const std::vector<UavRun> runs = runScenario(s, RunOptions{});
  REQUIRE(runs.size() == 1);
  const LinkMetrics& l = runs[0].metrics.leader_link;
  CHECK(l.present);
  CHECK(!runs[0].metrics.neighbour_link.present);
  CHECK(l.sent == 10);
  CHECK(l.received == 10);
  CHECK(l.lost == 0);
  CHECK(l.uses == 96);
  CHECK(l.meanAge() == Approx((9 * 0.85 + 0.39) / 96).margin(1e-12));
  CHECK(l.max_age == Approx(0.13).margin(1e-12));
  const std::string csv = networkCsv(runs);
  CHECK(csv.rfind("controller,uav,link,sent,received,lost,mean_age,max_age\nbsmc,1,leader,10,10,0,0.0837", 0) == 0);
  // formation.csv: one UAV, no partner: empty shape, never lost or reassigned.
  CHECK(formationCsv(runs) == "controller,uav,shape_rmse,shape_max,lost_at,reassigned_at\nbsmc,1,,,,\n");
}

TEST_CASE("with every leader message lost nothing is received and the UAV holds its start", "[network][closed_loop]") {
  Scenario s = fromText(oneUav("[bsmc]", "3.0"));
  Scenario exact = s;
  withLeaderLink(s, link(10, 0.04, 1.0));
  RunOptions opt;
  opt.keep_traces = true;
  const std::vector<UavRun> lossy = runScenario(s, opt), plain = runScenario(exact, opt);
  const LinkMetrics& l = lossy[0].metrics.leader_link;
  CHECK(l.sent == 30);
  CHECK(l.received == 0);
  CHECK(l.lost == 30);
  CHECK(l.uses == 0);
  CHECK(networkCsv(lossy) == "controller,uav,link,sent,received,lost,mean_age,max_age\nbsmc,1,leader,30,0,30,,\n");
  REQUIRE(!lossy[0].samples.empty());
  // It hovers where it started (1 m from the plan) while the exact leader brings it to the origin.
  CHECK((lossy[0].samples.back().state.position - V3(1, 0, 2)).norm() < 0.01);
  CHECK((plain[0].samples.back().state.position - V3(0, 0, 2)).norm() < 0.1);
  // Its tracking error is against the plan (the exact leader): 1 m throughout.
  CHECK(lossy[0].samples.back().error.norm() == Approx(1).margin(0.01));
}

TEST_CASE("a run with lossy, jittered links gives the same bits on one thread and on two", "[network][closed_loop]") {
  Scenario s = fromText(threeUavs("[[0, 0, 2], [0.7, 0, 2], [1.2, 0.2, 2]]", "3.0", "[bsmc, smc]"));
  LinkModel m = link(20, 0.03, 0.2, 0.02);
  withLeaderLink(s, m);
  s.network.has_neighbours = true;
  s.network.neighbours = link(25, 0.01, 0.3, 0.01);
  s.network.neighbours.range = 1.0;
  s.network.prediction = Prediction::extrapolate;
  s.has_coupling = true;
  s.coupling.params.gain = 0.5;
  s.coupling.params.velocity_gain = 0.2;
  s.coupling.params.max_correction = 1.0;
  RunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const std::vector<UavRun> a = runScenario(s, one), b = runScenario(s, two);
  CHECK(summaryCsv(a) == summaryCsv(b));
  CHECK(networkCsv(a) == networkCsv(b));
  CHECK(formationCsv(a) == formationCsv(b));
  // Every message sent is received, lost or (at most the ones of the last 0.06 s) in flight.
  for (const UavRun& r : a) {
    const LinkMetrics& l = r.metrics.leader_link;
    CHECK(l.sent == 60);
    CHECK(l.received + l.lost <= l.sent);
    CHECK(l.received + l.lost >= l.sent - 2);
    CHECK(l.lost > 0);
    CHECK(r.metrics.neighbour_link.present);
    CHECK(r.metrics.neighbour_link.received > 0);
  }
}

TEST_CASE("the consensus term of three UAVs in a run's first step, by hand", "[network][closed_loop][coupling]") {
  // Three UAVs off their slots by (0, 0.3, 0), (0, 0, 0), (-0.2, 0, 0.1), the complete graph,
  // exact neighbour states (no network.neighbours): at t = 0 each UAV's reference is its slot
  // plus k sum_j ((p_j - Delta_j) - (p_i - Delta_i)), velocity 0 (all at rest, no schedule).
  Scenario s = fromText(threeUavs("[[0, 0.3, 2], [0.6, 0, 2], [1.0, 0, 2.1]]"));
  s.has_coupling = true;
  s.coupling.params.gain = 0.5;
  s.coupling.params.velocity_gain = 0.25;
  const LeaderTrajectory<double> leader = s.leader.build();
  const FormationSchedule<double> schedule = s.formationSchedule();
  FormationNetwork net(s, leader, schedule);
  REQUIRE(net.on());
  std::vector<char> flying(3, 1);
  std::vector<QuadrotorState<double>> x(3);
  for (std::size_t i = 0; i < 3; ++i) x[i].position = s.initial_positions[i];
  net.beginStep(0.0, flying, [&](std::size_t i) { return x[i].position; }, [](std::size_t, int, double) {});
  const auto measured = [&](std::size_t j) -> const QuadrotorState<double>& { return x[j]; };
  net.exchange(0.0, flying, measured);
  // e_i = p_i - Delta_i - leader: (0, 0.3, 0), (0, 0, 0), (-0.2, 0, 0.1)
  const V3 e[3] = {V3(0, 0.3, 0), V3(0, 0, 0), V3(-0.2, 0, 0.1)};
  const V3 slot[3] = {V3(0, 0, 2), V3(0.6, 0, 2), V3(1.2, 0, 2)};
  for (std::size_t i = 0; i < 3; ++i) {
    net.couple(i, 0.0, flying, measured);
    V3 sum = V3::Zero();
    for (std::size_t j = 0; j < 3; ++j)
      if (j != i) sum += e[j] - e[i];
    INFO("UAV " << i + 1);
    CHECK((net.flown(i).translation.position - (slot[i] + 0.5 * sum)).norm() < 1e-12);
    CHECK(net.flown(i).translation.velocity.norm() < 1e-15);
    CHECK((net.plan(i).translation.position - slot[i]).norm() < 1e-15);
  }
  // UAV 1 by hand: 0.5 ((0, -0.3, 0) + (-0.2, -0.3, 0.1)) = (-0.1, -0.3, 0.05).
  CHECK((net.flown(0).translation.position - V3(-0.1, -0.3, 2.05)).norm() < 1e-12);
}

TEST_CASE("coupling pulls a perturbed UAV's formation back to shape sooner than without", "[network][closed_loop][coupling]") {
  // UAV 2 starts 0.5 m off its slot; with the complete graph the others come toward it and it
  // toward them: the shape error (not the tracking error) falls faster.
  Scenario off = fromText(threeUavs("[[0, 0, 2], [0.6, 0.5, 2], [1.2, 0, 2]]", "4.0", "[bsmc]"));
  off.faults.push_back(fault(FaultType::link_down, 0, 3.9));  // formation.csv written for both, nothing else changed in [0, 3.9)
  Scenario on = off;
  on.has_coupling = true;
  on.coupling.params.gain = 1.0;
  on.coupling.params.max_correction = 2.0;
  const std::vector<UavRun> a = runScenario(off, RunOptions{}), b = runScenario(on, RunOptions{});
  for (std::size_t i = 0; i < 3; ++i) {
    INFO("UAV " << i + 1);
    CHECK(!a[i].diverged());
    CHECK(!b[i].diverged());
    CHECK(b[i].metrics.shape_rmse < 0.9 * a[i].metrics.shape_rmse);  // measured: 0.81 of it
  }
}

TEST_CASE("a UAV lost at t stops there, not diverged, while the others fly on", "[network][closed_loop][faults]") {
  Scenario s = fromText(threeUavs());
  s.faults.push_back(fault(FaultType::lost, 1, 1.5));
  RunOptions opt;
  opt.keep_traces = true;
  const std::vector<UavRun> runs = runScenario(s, opt);
  REQUIRE(runs.size() == 3);
  CHECK(runs[1].metrics.lost_at == Approx(1.5).margin(1e-12));
  CHECK(!runs[1].diverged());
  CHECK(runs[1].samples.size() == 150);  // 0 .. 1.49
  CHECK(runs[0].samples.size() == 400);
  CHECK(runs[2].samples.size() == 400);
  CHECK(std::isnan(runs[0].metrics.lost_at));
  const std::string csv = formationCsv(runs);
  CHECK(csv.find("\nbsmc,2,") != std::string::npos);
  CHECK(csv.find(",1.5,\n") != std::string::npos);
  // The others keep their slots (on_loss keep) and their shape.
  CHECK(runs[0].metrics.final_slot == 1);
  CHECK(runs[2].metrics.final_slot == 3);
  CHECK(runs[0].metrics.shape_max < 0.01);
}

namespace {
// The least total distance over every assignment of the remaining UAVs to the slots (brute force).
std::vector<int> bruteForce(const std::vector<V3>& uavs, const std::vector<V3>& slots) {
  std::vector<int> perm(slots.size());
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = static_cast<int>(k);
  double best = 1e300;
  std::vector<int> out;
  do {
    double c = 0;
    for (std::size_t k = 0; k < uavs.size(); ++k) c += (uavs[k] - slots[static_cast<std::size_t>(perm[k])]).norm();
    if (c < best - 1e-12) {
      best = c;
      out.assign(perm.begin(), perm.begin() + static_cast<long>(uavs.size()));
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return out;
}
}  // namespace

TEST_CASE("close_ranks reassigns the remaining UAVs to the first slots by brute force's optimum, late over a leader link", "[network][closed_loop][faults]") {
  // The UAVs start with slots 1 and 3 swapped; UAV 2 is lost at 0.2 s, before they have crossed.
  // The two left fly the first two slots (x = 0 and 0.6): the optimum sends UAV 1 (near x = 1.2)
  // to slot 2 and UAV 3 (near x = 0) to slot 1; slot 3 stays empty.
  Scenario s = fromText(threeUavs("[[1.2, 0.1, 2], [0.6, 0, 2], [0, -0.1, 2]]", "3.0"));
  s.faults.push_back(fault(FaultType::lost, 1, 0.2));
  s.on_loss = OnLoss::close_ranks;
  Scenario late = s;
  withLeaderLink(late, link(10, 0.15));
  Scenario keep = s;
  keep.on_loss = OnLoss::keep;
  RunOptions opt;
  opt.keep_traces = true;
  const std::vector<UavRun> now = runScenario(s, opt), delayed = runScenario(late, opt), kept = runScenario(keep, opt);
  std::vector<V3> at_loss;
  for (std::size_t i : {std::size_t(0), std::size_t(2)}) at_loss.push_back(now[i].samples[20].state.position);
  const std::vector<V3> slots = {V3(0, 0, 2), V3(0.6, 0, 2), V3(1.2, 0, 2)};
  const std::vector<int> best = bruteForce(at_loss, {slots[0], slots[1]});
  CHECK(best[0] == 1);
  CHECK(best[1] == 0);
  CHECK(now[0].metrics.final_slot == best[0] + 1);
  CHECK(now[2].metrics.final_slot == best[1] + 1);
  CHECK(now[0].metrics.reassigned_at == Approx(0.2).margin(1e-12));  // without a leader link: at once
  CHECK(now[2].metrics.reassigned_at == Approx(0.2).margin(1e-12));
  // Over the leader link: the first message sent at or after 0.2 s (0.2 s) arrives at 0.35 s.
  CHECK(delayed[0].metrics.reassigned_at == Approx(0.35).margin(1e-9));
  CHECK(delayed[2].metrics.reassigned_at == Approx(0.35).margin(1e-9));
  CHECK(delayed[0].metrics.final_slot == 2);
  CHECK(std::isnan(now[1].metrics.reassigned_at));
  CHECK(now[1].metrics.lost_at == Approx(0.2).margin(1e-12));
  // Each ends at its new slot; with `keep` each ends at its own (slots 1 and 3), never reassigned.
  CHECK((now[0].samples.back().state.position - slots[1]).norm() < 0.1);
  CHECK((now[2].samples.back().state.position - slots[0]).norm() < 0.1);
  CHECK(kept[0].metrics.final_slot == 1);
  CHECK(kept[2].metrics.final_slot == 3);
  CHECK(std::isnan(kept[0].metrics.reassigned_at));
  CHECK((kept[0].samples.back().state.position - slots[0]).norm() < 0.1);
}

TEST_CASE("a link going down stops its counters at `at`", "[network][closed_loop][faults]") {
  Scenario s = fromText(oneUav());
  withLeaderLink(s, link(10, 0));
  Scenario down = s;
  down.faults.push_back(fault(FaultType::link_down, 0, 0.5));
  const std::vector<UavRun> a = runScenario(s, RunOptions{}), b = runScenario(down, RunOptions{});
  CHECK(a[0].metrics.leader_link.sent == 10);
  CHECK(a[0].metrics.leader_link.received == 10);
  CHECK(b[0].metrics.leader_link.sent == 5);
  CHECK(b[0].metrics.leader_link.received == 5);
  // It keeps using the last message (sent at 0.4 s): by 0.99 s it is 0.59 s old.
  CHECK(b[0].metrics.leader_link.max_age == Approx(0.59).margin(1e-12));
  CHECK(a[0].metrics.leader_link.max_age == Approx(0.09).margin(1e-12));
}

TEST_CASE("a rotor at 60 % changes the run; at 100 % it is the run without the fault, to the bit", "[network][closed_loop][faults]") {
  std::vector<Warning> w;
  Scenario s = loadScenario(std::string(FORMATION_SOURCE_DIR) + "/config/realistic/scenario1.yaml", w);
  s.duration = 4.0;
  s.controllers = {"bsmc"};
  REQUIRE(s.plant.has_rotors);
  Scenario full = s, weak = s;
  FaultSpec f = fault(FaultType::rotor, 0, 2.0);
  f.rotor = 0;
  f.efficiency = 1.0;
  full.faults.push_back(f);
  f.efficiency = 0.6;
  weak.faults.push_back(f);
  const std::vector<UavRun> a = runScenario(s, RunOptions{}), b = runScenario(full, RunOptions{}), c = runScenario(weak, RunOptions{});
  CHECK(summaryCsv(a) == summaryCsv(b));
  CHECK(phasesCsv(s, a) == phasesCsv(s, b));
  CHECK(c[0].metrics.rmse != a[0].metrics.rmse);
  CHECK(c[0].metrics.max_settled > a[0].metrics.max_settled);
  for (std::size_t i = 1; i < a.size(); ++i) CHECK(c[i].metrics.rmse == a[i].metrics.rmse);  // only UAV 1's rotor
}

TEST_CASE("a neighbour pair first met late has the stream it would have had from the start", "[network][closed_loop]") {
  // UAVs 1 and 3 start 1.2 m apart, beyond the 0.7 m range, and come within it as the schedule
  // moves UAV 3: without coupling their links are made when first in range, with a complete graph
  // of gain 0 at the start. The counts, the ages and the run are the same to the bit.
  Scenario lazy = fromText(threeUavs("[[0, 0, 2], [0.6, 0, 2], [1.2, 0, 2]]", "3.0", "[bsmc]") +
                           "  schedule:\n    - {start: 0.5, transition: 1.0, offsets: [[0, 0, 0], [0.6, 0, 0], [0.3, 0.4, 0]]}\n");
  lazy.has_network = true;
  lazy.network.has_neighbours = true;
  lazy.network.neighbours = link(20, 0.02, 0.3, 0.01);
  lazy.network.neighbours.range = 0.7;
  Scenario upfront = lazy;
  upfront.has_coupling = true;  // gains 0: no correction, only the graph's pairs made at the start
  const LeaderTrajectory<double> leader = lazy.leader.build();
  const FormationSchedule<double> schedule = lazy.formationSchedule();
  CHECK(FormationNetwork(lazy, leader, schedule).pairCount() == 0);
  CHECK(FormationNetwork(upfront, leader, schedule).pairCount() == 6);
  const std::vector<UavRun> a = runScenario(lazy, RunOptions{}), b = runScenario(upfront, RunOptions{});
  CHECK(networkCsv(a) == networkCsv(b));
  CHECK(summaryCsv(a) == summaryCsv(b));
  CHECK(formationCsv(a) == formationCsv(b));
  CHECK(a[0].metrics.neighbour_link.received > 0);
  CHECK(a[0].metrics.neighbour_link.lost > 20);  // UAV 3's messages beyond range before they met
}

TEST_CASE("neighbour links past the memory limit are refused before the run", "[network][closed_loop]") {
  // 2000 UAVs, an unlimited range and no coupling: every one of the 3,998,000 pairs would be kept.
  Scenario s = fromText(oneUav());
  s.offsets.assign(2000, V3::Zero());
  for (std::size_t i = 0; i < 2000; ++i) s.offsets[i] = V3(static_cast<double>(i), 0, 0);
  s.initial_positions = s.offsets;
  s.initial_yaws.assign(2000, 0.0);
  s.has_network = true;
  s.network.has_neighbours = true;
  const LeaderTrajectory<double> leader = s.leader.build();
  const FormationSchedule<double> schedule = s.formationSchedule();
  CHECK_THROWS_WITH(FormationNetwork(s, leader, schedule),
                    Catch::Matchers::StartsWith("network.neighbours: 3998000 links between the UAVs would need ") &&
                        Catch::Matchers::Contains("more than the limit of 1024 MiB"));
  s.network.neighbours.range = 5.0;  // finite: the pairs within range, made as they are met
  CHECK(FormationNetwork(s, leader, schedule).pairCount() == 0);
}

TEST_CASE("with network.neighbours the safety filter avoids what each UAV heard of the others", "[network][closed_loop][safety]") {
  // The head-on pair of the safety filter's tests: over an exact link (every step, no delay,
  // exact sensors) the filter sees what it sees without a network, to the bit; when every
  // message is lost it sees no one and never acts.
  const std::string pair =
      "name: pair\nduration: 8.0\ndt: 0.01\nattitude_substeps: 10\noutput_dt: 0.01\ncontrollers: [bsmc, smc]\n"
      "leader: {type: hover, position: [0, 0, 2]}\n"
      "formation:\n  offsets: [[-3, 0, 0], [3, 0, 0]]\n  initial_positions: [[-3, 0, 2], [3, 0, 2]]\n"
      "  schedule:\n    - {start: 1.0, transition: 5.0, offsets: [[3, 0, 0], [-3, 0, 0]]}\n"
      "safety:\n  filter: {min_separation: 0.6, tie_break_angle: 0.05}\n";
  const Scenario plain = fromText(pair);
  Scenario exact = plain;
  exact.has_network = true;
  exact.network.has_neighbours = true;
  exact.network.neighbours = link(100, 0);
  Scenario deaf = exact;
  deaf.network.neighbours.loss = 1.0;
  const std::vector<UavRun> a = runScenario(plain, RunOptions{}), b = runScenario(exact, RunOptions{}),
                            c = runScenario(deaf, RunOptions{});
  CHECK(summaryCsv(a) == summaryCsv(b));
  CHECK(safetyCsv(a) == safetyCsv(b));
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO(a[k].controller << " UAV " << a[k].uav);
    CHECK(a[k].metrics.safety_active_time > 0);
    CHECK(c[k].metrics.safety_active_time == 0);
    CHECK(c[k].metrics.min_separation < 0.6);
    CHECK(b[k].metrics.neighbour_link.received == 800);
  }
}
