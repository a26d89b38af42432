// The radio link (include/formation/network.hpp, docs/network.md): which message a receiver holds
// at each step against a schedule worked out by hand, the losses, the Gilbert-Elliott channel's
// long-run loss rate, the stale drop under jitter, the range, the per-link streams, the ring's
// capacity, and the prediction of the held message.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <thread>
#include <vector>

#include <formation/network.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {

// A message that only says when it was made (the sender's step).
struct Stamp {
  int step = -1;
};

// Runs one link for `steps` steps of dt from t = 0 (send first, then receive, then count the
// use) and returns, per step, the step of the message in hand (-1: none).
std::vector<int> inHand(const LinkModel& m, LinkData<Stamp>& d, int steps, double dt, double distance = 0) {
  std::vector<int> out;
  for (int n = 0; n < steps; ++n) {
    const double t = n * dt;
    if (sendDue(m, d, t)) send(m, d, t, Stamp{n}, distance);
    receive(d, t);
    recordUse(d, t);
    out.push_back(d.rx.valid ? d.rx.msg.step : -1);
  }
  return out;
}

LinkModel link(double rate, double latency, double jitter = 0, double loss = 0) {
  LinkModel m;
  m.rate = rate;
  m.latency = latency;
  m.jitter = jitter;
  m.loss = loss;
  return m;
}

}  // namespace

TEST_CASE("network: 10 Hz, 40 ms, no jitter: the message in hand at each 10 ms step, by hand", "[network]") {
  const LinkModel m = link(10, 0.04);
  LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 1);
  const std::vector<int> got = inHand(m, d, 25, 0.01);
  // Sent at steps 0, 10, 20 (0, 0.1, 0.2 s); each arrives 0.04 s later, at steps 4, 14, 24.
  const std::vector<int> expected = {-1, -1, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                     10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 20};
  CHECK(got == expected);
  const LinkCounters& c = d.counters;
  CHECK(c.sent == 3);
  CHECK(c.received == 3);
  CHECK(c.lost == 0);
  CHECK(d.inFlight() == 0);
  CHECK(c.unheard == 4);
  CHECK(c.uses == 21);
  // Ages at the uses: 0.04 ... 0.13 twice (sum 0.85 each), then 0.04: 1.74 s over 21 uses.
  CHECK(c.max_age == Approx(0.13).margin(1e-12));
  CHECK(c.meanAge() == Approx(1.74 / 21).margin(1e-12));
  CHECK(d.rx.age(0.24) == Approx(0.04).margin(1e-12));
  // One step more: the fourth message (sent at step 30) is in flight at step 31.
  std::vector<int> more;
  for (int n = 25; n < 32; ++n) {
    const double t = n * 0.01;
    if (sendDue(m, d, t)) send(m, d, t, Stamp{n}, 0);
    receive(d, t);
  }
  CHECK(d.counters.sent == 4);
  CHECK(d.counters.received == 3);
  CHECK(d.inFlight() == 1);
  CHECK(d.counters.sent == d.counters.received + d.counters.lost + d.inFlight());
}

TEST_CASE("network: a rate that is not a multiple of the step sends at the first step after each slot", "[network]") {
  // 30 Hz at 10 ms: slots at 0, 33.3, 66.7, 100 ms -> sends at steps 0, 4, 7, 10; no latency.
  const LinkModel m = link(30, 0);
  LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 1);
  const std::vector<int> got = inHand(m, d, 12, 0.01);
  CHECK(got == std::vector<int>{0, 0, 0, 0, 4, 4, 4, 7, 7, 7, 10, 10});
  CHECK(d.counters.sent == 4);
}

TEST_CASE("network: latency 0, no loss, a message every step: the receiver holds this step's state", "[network]") {
  const LinkModel m = link(100, 0);
  LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 1);
  const std::vector<int> got = inHand(m, d, 50, 0.01);
  for (int n = 0; n < 50; ++n) CHECK(got[n] == n);
  CHECK(d.counters.max_age == 0.0);
  CHECK(d.counters.meanAge() == 0.0);
}

TEST_CASE("network: loss 1 loses every message, loss 0 none, loss 0.3 about 30 %", "[network]") {
  {
    LinkModel m = link(50, 0.02, 0, 1.0);
    LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 3);
    const std::vector<int> got = inHand(m, d, 1000, 0.01);
    CHECK(std::all_of(got.begin(), got.end(), [](int s) { return s == -1; }));
    CHECK(d.counters.sent == 500);
    CHECK(d.counters.lost == 500);
    CHECK(d.counters.channel == 500);
    CHECK(d.counters.received == 0);
    CHECK(d.counters.unheard == 1000);
  }
  {
    LinkModel m = link(50, 0.02, 0, 0.0);
    LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 3);
    inHand(m, d, 1000, 0.01);
    CHECK(d.counters.sent == 500);
    CHECK(d.counters.lost == 0);
    CHECK(d.counters.received == 499);  // the last one, sent at 9.98 s, arrives at 10.00 s
    CHECK(d.inFlight() == 1);
  }
  {
    // 20000 messages at p = 0.3: the count lost is binomial, sd sqrt(n p (1 - p)) = 64.8; 5 sd.
    LinkModel m = link(100, 0, 0, 0.3);
    LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 11);
    inHand(m, d, 20000, 0.01);
    const double n = 20000, sd = std::sqrt(n * 0.3 * 0.7);
    CHECK(d.counters.sent == 20000);
    CHECK(std::abs(static_cast<double>(d.counters.lost) - 0.3 * n) < 5 * sd);
    CHECK(d.counters.sent == d.counters.received + d.counters.lost + d.inFlight());
  }
}

TEST_CASE("network: the Gilbert-Elliott channel loses p_enter / (p_enter + p_leave) x loss in the long run, in bursts",
          "[network]") {
  LinkModel m = link(100, 0);
  m.has_burst = true;
  m.burst = BurstChannel{0.05, 0.2, 0.9};
  const double pi_bad = 0.05 / 0.25, expected = pi_bad * 0.9;  // 0.18
  CHECK(m.channelLoss() == Approx(0.18).epsilon(1e-12));
  LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 2024);
  const int n = 200000;
  long lost = 0, lost_after_lost = 0, after_lost = 0;
  bool prev_lost = false;
  for (int k = 0; k < n; ++k) {
    const double t = k * 0.01;
    REQUIRE(sendDue(m, d, t));
    const bool l = send(m, d, t, Stamp{k}, 0) == SendResult::lost;
    receive(d, t);
    lost += l;
    if (prev_lost) {
      ++after_lost;
      lost_after_lost += l;
    }
    prev_lost = l;
  }
  CHECK(d.counters.channel == lost);
  // The bound: the binomial variance of the loss draws plus that of the time spent in the bad
  // state, a two-state chain with correlation lambda = 1 - p_enter - p_leave per message
  // (variance of its mean pi (1 - pi) (1 + lambda) / (1 - lambda) / n); 5 sd.
  const double lambda = 1 - 0.05 - 0.2;
  const double var = (0.9 * 0.9 * pi_bad * (1 - pi_bad) * (1 + lambda) / (1 - lambda) + pi_bad * 0.9 * 0.1) / n;
  const double rate = static_cast<double>(lost) / n;
  CHECK(std::abs(rate - expected) < 5 * std::sqrt(var));
  // Bursts: after a loss the channel is still bad with probability 1 - p_leave, so the next
  // message is lost with about 0.8 x 0.9 = 0.72, four times the long-run rate.
  const double after = static_cast<double>(lost_after_lost) / static_cast<double>(after_lost);
  CHECK(after == Approx(0.72).margin(0.02));
}

TEST_CASE("network: under jitter a message older than the one held is dropped, and what is held matches a replay", "[network]") {
  // 10 Hz with 0.35 s of jitter: messages overtake each other.
  const LinkModel m = link(10, 0.05, 0.35);
  const std::uint64_t seed = linkSeed(7, LinkKind::neighbour, 1, 2);
  LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, seed);
  const int steps = 3000;
  const std::vector<int> got = inHand(m, d, steps, 0.01);
  // The replay: the same stream, three draws per message (state, loss, jitter), sends at every
  // tenth step; at step n the receiver holds the newest message that has arrived by n dt.
  Random rng(seed);
  std::vector<double> arrival;
  for (int n = 0; n < steps; n += 10) {
    rng.uniform();
    rng.uniform();
    arrival.push_back(n * 0.01 + 0.05 + rng.uniform() * 0.35);
  }
  long stale_expected = 0;
  for (std::size_t k = 0; k < arrival.size(); ++k) {
    if (arrival[k] > (steps - 1) * 0.01 + 1e-9) continue;
    bool overtaken = false;
    for (std::size_t j = k + 1; j < arrival.size(); ++j) overtaken |= arrival[j] < arrival[k];
    stale_expected += overtaken;
  }
  int mismatches = 0, newest_regressed = 0;
  for (int n = 0; n < steps; ++n) {
    int newest = -1;
    for (std::size_t k = 0; k < arrival.size(); ++k)
      if (arrival[k] <= n * 0.01 + 1e-9) newest = std::max(newest, static_cast<int>(k) * 10);
    mismatches += got[n] != newest;
    if (n > 0) newest_regressed += got[n] < got[n - 1];
  }
  CHECK(mismatches == 0);
  CHECK(newest_regressed == 0);
  CHECK(stale_expected > 20);  // the jitter reorders many of the 300 messages
  CHECK(d.counters.stale == stale_expected);
  CHECK(d.counters.overflow == 0);
  CHECK(d.counters.sent == 300);
  CHECK(d.counters.sent == d.counters.received + d.counters.lost + d.inFlight());
}

TEST_CASE("network: nothing arrives beyond range, and the leader link's range is from its origin", "[network]") {
  LinkModel m = link(100, 0);
  m.range = 10;
  LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 1);
  CHECK(send(m, d, 0.0, Stamp{0}, 9.99) == SendResult::queued);
  CHECK(send(m, d, 0.01, Stamp{1}, 10.0) == SendResult::queued);
  CHECK(send(m, d, 0.02, Stamp{2}, 10.01) == SendResult::out_of_range);
  receive(d, 0.02);
  CHECK(d.rx.msg.step == 1);
  CHECK(d.counters.out_of_range == 1);
  CHECK(d.counters.lost == 1);
  m.origin = V3(100, 0, 0);
  CHECK(leaderDistance(m, V3(103, 4, 0)) == Approx(5.0).epsilon(1e-15));
  CHECK(leaderDistance(m, Vec3<float>(100, 0, 12)) == Approx(12.0).epsilon(1e-15));
  // A link flown out of range from step 100 on: it keeps the message of step 99, ageing.
  LinkModel n = link(100, 0);
  n.range = 10;
  LinkData<Stamp> e = makeLinkData<Stamp>(n, 0.01, 1);
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.01;
    if (sendDue(n, e, t)) send(n, e, t, Stamp{k}, k < 100 ? 5.0 : 15.0);
    receive(e, t);
    recordUse(e, t);
  }
  CHECK(e.rx.msg.step == 99);
  CHECK(e.counters.out_of_range == 100);
  CHECK(e.counters.max_age == Approx(1.0).margin(1e-9));
}

TEST_CASE("network: each link's stream is its own: the same bits whatever the order the links are advanced in",
          "[network]") {
  LinkModel m = link(20, 0.03, 0.1, 0.2);
  auto run = [&](const std::vector<int>& order) {
    std::vector<LinkData<Stamp>> links;
    for (int r = 0; r < 5; ++r) links.push_back(makeLinkData<Stamp>(m, 0.01, linkSeed(99, LinkKind::neighbour, 0, r)));
    std::vector<std::vector<double>> trace(5);
    for (int n = 0; n < 2000; ++n) {
      const double t = n * 0.01;
      for (int r : order) {
        if (sendDue(m, links[r], t)) send(m, links[r], t, Stamp{n}, 0);
        receive(links[r], t);
        trace[r].push_back(links[r].rx.valid ? links[r].rx.sent + 1e3 * links[r].rx.arrived : -1);
      }
    }
    return trace;
  };
  const auto a = run({0, 1, 2, 3, 4}), b = run({4, 2, 0, 3, 1});
  CHECK(a == b);
  // Advanced alone, link 3 gives the same trace as among the others.
  const auto alone = run({3});
  CHECK(alone[3] == a[3]);
  // The streams differ between links (kind, sender and receiver all enter the seed).
  CHECK(a[0] != a[1]);
  CHECK(linkSeed(99, LinkKind::neighbour, 1, 2) != linkSeed(99, LinkKind::neighbour, 2, 1));
  CHECK(linkSeed(99, LinkKind::neighbour, 0, 2) != linkSeed(99, LinkKind::leader, 0, 2));
  CHECK(linkSeed(99, LinkKind::leader, 0, 2) != linkSeed(98, LinkKind::leader, 0, 2));
}

TEST_CASE("network: links advanced on two threads give the bits of one thread", "[network]") {
  LinkModel m = link(50, 0.02, 0.05);
  m.has_burst = true;
  m.burst = BurstChannel{0.05, 0.3, 0.8};
  const int links = 8, steps = 5000;
  auto make = [&] {
    std::vector<LinkData<Stamp>> v;
    for (int r = 0; r < links; ++r) v.push_back(makeLinkData<Stamp>(m, 0.01, linkSeed(5, LinkKind::neighbour, r % 3, r)));
    return v;
  };
  auto advance = [&](std::vector<LinkData<Stamp>>& v, std::vector<std::vector<int>>& trace, int first, int last) {
    for (int n = 0; n < steps; ++n)
      for (int r = first; r < last; ++r) {
        const double t = n * 0.01;
        if (sendDue(m, v[r], t)) send(m, v[r], t, Stamp{n}, 0);
        receive(v[r], t);
        trace[r].push_back(v[r].rx.valid ? v[r].rx.msg.step : -1);
      }
  };
  std::vector<LinkData<Stamp>> one = make(), two = make();
  std::vector<std::vector<int>> trace_one(links), trace_two(links);
  advance(one, trace_one, 0, links);
  std::thread a([&] { advance(two, trace_two, 0, links / 2); });
  std::thread b([&] { advance(two, trace_two, links / 2, links); });
  a.join();
  b.join();
  CHECK(trace_one == trace_two);
  for (int r = 0; r < links; ++r) {
    CHECK(one[r].counters.lost == two[r].counters.lost);
    CHECK(one[r].counters.lost > 0);
  }
}

TEST_CASE("network: linkSeed is stable (its values are part of the outputs)", "[network]") {
  // deriveSeed(deriveSeed(deriveSeed(seed ^ 0x6E6574776F726B, kind), sender), receiver).
  const std::uint64_t s = deriveSeed(deriveSeed(deriveSeed(1ull ^ 0x6E6574776F726Bull, 1), 0), 3);
  CHECK(linkSeed(1, LinkKind::leader, 0, 3) == s);
  static_assert(linkSeed(1, LinkKind::leader, 0, 3) == 0xdac35de4cd33a70full, "linkSeed changed");
}

TEST_CASE("network: the ring's capacity holds every message in flight, and a ring too small is a capacity error", "[network]") {
  // linkCapacity: floor(rate (latency + jitter + 2 step)) + 2 = floor(10 x 0.52) + 2 = 7.
  const LinkModel m = link(10, 0.3, 0.2);
  CHECK(linkCapacity(m, 0.01) == 7);
  {
    LinkData<Stamp> d = makeLinkData<Stamp>(m, 0.01, 5);
    std::size_t most = 0;
    for (int n = 0; n < 20000; ++n) {
      const double t = n * 0.01;
      if (sendDue(m, d, t)) REQUIRE(send(m, d, t, Stamp{n}, 0) == SendResult::queued);
      most = std::max(most, d.count);
      receive(d, t);
    }
    CHECK(d.counters.overflow == 0);
    CHECK(most <= d.capacity());
    CHECK(most >= 5);  // up to 0.5 s of 10 Hz messages in flight
  }
  {
    // A ring of 2 for messages that take 0.3 s at 10 Hz: the third send finds it full.
    LinkData<Stamp> d = makeLinkData<Stamp>(link(10, 0.3), 0.01, 5, 2);
    const LinkModel slow = link(10, 0.3);
    CHECK(send(slow, d, 0.0, Stamp{0}, 0) == SendResult::queued);
    CHECK(send(slow, d, 0.1, Stamp{10}, 0) == SendResult::queued);
    CHECK(send(slow, d, 0.2, Stamp{20}, 0) == SendResult::full);
    CHECK(d.counters.overflow == 1);
    CHECK(d.counters.lost == 1);
    // Nothing was overwritten: the first two arrive in order.
    receive(d, 0.3);
    CHECK(d.rx.msg.step == 0);
    receive(d, 0.4);
    CHECK(d.rx.msg.step == 10);
    CHECK(d.count == 0);
  }
}

TEST_CASE("network: a link's parameters are checked with their keys", "[network]") {
  char buf[256];
  auto message = [&](const LinkModel& m) {
    formatParamError(validateLink(m, "network.leader", 0.01), buf, sizeof buf);
    return std::string(buf);
  };
  CHECK(validateLink(LinkModel{}, "network.leader", 0.01).ok());
  LinkModel m;
  m.rate = 0;
  CHECK(message(m) == "network.leader.rate: expected a number > 0 (Hz), got 0");
  m = LinkModel{};
  m.loss = 1.5;
  CHECK(message(m) == "network.leader.loss: expected a probability in [0, 1], got 1.5");
  m = LinkModel{};
  m.has_burst = true;
  m.burst.p_leave = -0.1;
  CHECK(message(m) == "network.leader.burst.p_leave: expected a probability in [0, 1], got -0.10000000000000001");
  m = LinkModel{};
  m.jitter = std::nan("");
  CHECK(message(m) == "network.leader.jitter: expected a number >= 0 (s), got nan");
  m = LinkModel{};
  m.range = 0;
  CHECK(message(m) == "network.leader.range: expected a number > 0 (m), got 0");
  m = LinkModel{};
  m.rate = 1e4;
  m.latency = 10;  // 100,000 messages in flight
  CHECK(message(m).rfind("network.leader.rate: expected a rate whose messages in flight", 0) == 0);
}

TEST_CASE("network: extrapolation is exact for a leader at constant acceleration and a neighbour at constant velocity",
          "[network]") {
  LeaderSample<double> s;
  s.position = V3(1, 2, 3);
  s.velocity = V3(0.5, -1, 0.25);
  s.acceleration = V3(0.2, 0.1, -0.4);
  s.yaw = 0.3;
  s.yaw_rate = 0.1;
  s.yaw_acceleration = 0.02;
  const double dt = 0.25;
  const LeaderSample<double> e = predictLeader(s, dt, Prediction::extrapolate);
  CHECK((e.position - V3(1 + 0.125 + 0.00625, 2 - 0.25 + 0.003125, 3 + 0.0625 - 0.0125)).norm() < 1e-15);
  CHECK((e.velocity - V3(0.55, -0.975, 0.15)).norm() < 1e-15);
  CHECK(e.acceleration == s.acceleration);
  CHECK(e.yaw == Approx(0.3 + 0.025 + 0.000625).epsilon(1e-15));
  CHECK(e.yaw_rate == Approx(0.105).epsilon(1e-15));
  const LeaderSample<double> h = predictLeader(s, dt, Prediction::hold);
  CHECK(h.position == s.position);
  CHECK(h.velocity == s.velocity);
  // Through the link: a message 0.25 s old, extrapolated.
  Received<LeaderSample<double>> rx;
  rx.valid = true;
  rx.msg = s;
  rx.sent = 1.0;
  CHECK((heard(rx, 1.25, Prediction::extrapolate).position - e.position).norm() == 0.0);
  NeighbourState<float> n;
  n.position = Vec3<float>(1, 1, 1);
  n.velocity = Vec3<float>(2, 0, -1);
  const NeighbourState<float> p = predictNeighbour(n, 0.5f, Prediction::extrapolate);
  CHECK((p.position - Vec3<float>(2, 1, 0.5f)).norm() == 0.0f);
  CHECK(p.velocity == n.velocity);
  CHECK(predictNeighbour(n, 0.5f, Prediction::hold).position == n.position);
}
