#pragma once
/// \file network.hpp
/// A radio link between two parties of a formation (docs/network.md): the virtual leader's
/// state sent to a UAV, or a UAV's own measured state sent to another UAV. What the receiver
/// knows at a step is the last message that reached it, `age` seconds old, held or
/// extrapolated until the next one.
///
/// The channel, per message (times in seconds, the sender's clock = the receiver's):
///   - the sender sends at the step times t >= k / rate, k = 0, 1, 2, ... (one message a step at
///     most: a rate above the step's skips the slots it cannot send in); the message carries
///     its send time t and the sender's state at t;
///   - it is lost with probability `loss`, independently; or, with `burst`, through a
///     Gilbert-Elliott two-state channel: before each message the channel moves from good to
///     bad with probability p_enter and from bad to good with p_leave (one step of the chain
///     per message sent; it starts good); a message sent in the bad state is lost with
///     probability burst.loss, one sent in the good state arrives. In the long run the fraction
///     of messages lost is p_enter / (p_enter + p_leave) * burst.loss;
///   - beyond `range` (the distance between sender and receiver at the send time; for the
///     leader link the receiver's distance from `origin`) it is lost;
///   - otherwise it arrives latency + u * jitter after its send time, u uniform in [0, 1);
///   - the receiver takes, at each step t, the messages that arrived by t (in the order of their
///     arrival); one sent before the newest it already holds is dropped (stale), so a late
///     message never replaces a newer one.
/// In a step the sender sends first, then the receiver takes what has arrived: with latency 0,
/// no loss and a message every step, the receiver holds the sender's state of this very step.
///
/// Randomness: each link has its own stream, Random(linkSeed(seed, kind, sender, receiver)),
/// and every message takes exactly three draws from it whatever happens to it (the channel's
/// state, the loss, the jitter, in that order), so a link's draws depend on nothing but its
/// own identity and the number of messages sent: the same bits whatever the order in which the
/// links are advanced, the thread or the shard. linkSeed is part of the interface and does not
/// change (outputs depend on it).
///
/// Model/Data: LinkModel (constant) apart from LinkData<Msg> (the channel's state, its stream,
/// the messages in flight in a fixed-capacity ring, the receiver's last message, the
/// counters). makeLinkData sizes the ring once; sendDue, send, receive and recordUse allocate
/// nothing and throw nothing.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <tuple>
#include <vector>

#include "formation/random.hpp"
#include "formation/trajectory.hpp"
#include "formation/types.hpp"
#include "formation/validate.hpp"

namespace formation {

/// Which link: the number enters linkSeed (stable).
enum class LinkKind : std::uint64_t {
  leader = 1,     ///< the virtual leader's state to a UAV (sender 0 by convention)
  neighbour = 2,  ///< UAV `sender`'s measured state to UAV `receiver`
};

/// What a receiver does with its last message until the next one arrives.
enum class Prediction {
  hold,         ///< uses it as it is
  extrapolate,  ///< the leader's state at constant acceleration, a neighbour's at constant velocity
};

/// The Gilbert-Elliott channel's parameters (probabilities per message sent).
struct BurstChannel {
  double p_enter = 0;  ///< good -> bad
  double p_leave = 1;  ///< bad -> good
  double loss = 1;     ///< the probability that a message sent in the bad state is lost
  /// The long-run fraction of messages lost: p_enter / (p_enter + p_leave) * loss.
  double stationaryLoss() const {
    const double s = p_enter + p_leave;
    return s > 0 ? p_enter / s * loss : 0.0;
  }
};

/// One link's parameters. Defaults: 50 Hz, no delay, nothing lost, no range limit.
struct LinkModel {
  double rate = 50;    ///< [Hz] messages sent per second
  double latency = 0;  ///< [s] the fixed part of the delay
  double jitter = 0;   ///< [s] extra delay, uniform in [0, jitter)
  double loss = 0;  ///< the probability that a message is lost (independently); unused with burst
  bool has_burst = false;
  BurstChannel burst;  ///< the Gilbert-Elliott channel, used instead of `loss` when has_burst
  double range = std::numeric_limits<double>::infinity();  ///< [m] nothing arrives beyond it
  Vec3<double> origin = Vec3<double>::Zero();              ///< [m] the ground station (leader link)

  /// The longest delay a message can take [s].
  double maxDelay() const { return latency + jitter; }
  /// The long-run fraction of messages the channel loses (in range).
  double channelLoss() const { return has_burst ? burst.stationaryLoss() : loss; }
};

/// The most messages one link may hold in flight (validateLink refuses a link that needs more).
inline constexpr std::size_t max_link_capacity = 65536;

/// The ring's capacity for a link advanced every `step` seconds: floor(rate (latency + jitter +
/// 2 step)) + 2. A message stays in flight at most latency + jitter, and the send and the
/// delivery are each quantised to a step, so at most that many are in flight at once.
inline std::size_t linkCapacity(const LinkModel& m, double step) {
  const double n = std::floor(m.rate * (m.maxDelay() + 2 * step)) + 2;
  if (!(n < static_cast<double>(max_link_capacity) * 4)) return max_link_capacity * 4;
  return static_cast<std::size_t>(n);
}

/// The link's stream: a documented, stable hash of (scenario seed, kind, sender, receiver)
/// through deriveSeed (random.hpp): deriveSeed(deriveSeed(deriveSeed(seed ^ "network", kind),
/// sender), receiver), "network" the 7 bytes' ASCII codes 0x6E6574776F726B.
constexpr std::uint64_t linkSeed(std::uint64_t seed, LinkKind kind, std::uint64_t sender,
                                 std::uint64_t receiver) {
  std::uint64_t s = deriveSeed(seed ^ 0x6E6574776F726Bull, static_cast<std::uint64_t>(kind));
  s = deriveSeed(s, sender);
  return deriveSeed(s, receiver);
}

/// A neighbour's message: its measured position and velocity at the send time.
template <class Scalar> struct NeighbourState {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();  ///< [m]
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();  ///< [m/s]
};

/// The receiver's side: the last message taken, its send and arrival times.
template <class Msg> struct Received {
  bool valid = false;  ///< a message has been received
  Msg msg{};
  double sent = 0;     ///< [s] its send time
  double arrived = 0;  ///< [s] the time it arrived
  /// The age of the information at t: t - its send time [s] (valid only).
  double age(double t) const { return t - sent; }
};

/// A link's counters. Every message sent is received, lost or still in flight:
/// sent = received + lost + in flight, and lost = channel + out_of_range + stale + overflow.
struct LinkCounters {
  long sent = 0;          ///< messages sent
  long received = 0;      ///< messages taken by the receiver
  long lost = 0;          ///< messages that will never be taken (the sum of the four below)
  long channel = 0;       ///< lost by the channel (loss or burst)
  long out_of_range = 0;  ///< sent beyond range
  long stale = 0;         ///< arrived after a newer one (dropped)
  long overflow = 0;      ///< found the ring full (a capacity error: see SendResult::full)
  long uses = 0;          ///< recordUse calls with a message in hand
  long unheard = 0;       ///< recordUse calls before any message arrived
  double age_sum = 0;     ///< [s] the sum of the ages at the uses
  double max_age = 0;     ///< [s] the largest age at a use
  /// The mean age of the information used [s]; 0 before any use.
  double meanAge() const { return uses > 0 ? age_sum / static_cast<double>(uses) : 0.0; }
};

/// One message in flight.
template <class Msg> struct InFlight {
  Msg msg{};
  double sent = 0;     ///< [s]
  double arrival = 0;  ///< [s]
  bool taken = false;  ///< already delivered (its slot is freed when the older ones are)
};

/// The link's mutable state.
template <class Msg> struct LinkData {
  Random rng{1};
  bool bad = false;                 ///< the Gilbert-Elliott channel's state
  long next_slot = 0;               ///< k of the next send time k / rate
  std::vector<InFlight<Msg>> ring;  ///< fixed capacity, sized by makeLinkData
  std::size_t head = 0, count = 0;  ///< the ring's oldest slot and its number of slots in use
  Received<Msg> rx;                 ///< the receiver's last message
  LinkCounters counters;

  std::size_t capacity() const { return ring.size(); }
  /// Messages sent, not lost, not yet taken.
  long inFlight() const {
    long n = 0;
    for (std::size_t k = 0; k < count; ++k)
      if (!ring[(head + k) % ring.size()].taken) ++n;
    return n;
  }
};

/// A link's data for a link advanced every `step` seconds, its stream seeded with `seed` (use
/// linkSeed). `capacity` 0: linkCapacity(m, step); another value sizes the ring to it.
/// Allocates (the ring); nothing does afterwards.
template <class Msg> LinkData<Msg> makeLinkData(const LinkModel& m, double step, std::uint64_t seed,
                                                std::size_t capacity = 0) {
  LinkData<Msg> d;
  d.rng = Random(seed);
  d.ring.assign(capacity > 0 ? capacity : linkCapacity(m, step), InFlight<Msg>{});
  return d;
}

/// Time comparisons are made with this slack [s] (the step times are sums of rounded steps).
inline constexpr double link_time_tolerance = 1e-9;

/// Whether the sender sends at t (the first step at or after the next send time k / rate).
template <class Msg> bool sendDue(const LinkModel& m, const LinkData<Msg>& d, double t) {
  return t + link_time_tolerance >= static_cast<double>(d.next_slot) / m.rate;
}

/// What send() did with a message.
enum class SendResult {
  queued,        ///< in flight: it arrives at its arrival time
  lost,          ///< lost by the channel
  out_of_range,  ///< sent beyond range
  full,  ///< the ring was full: a capacity error (the ring smaller than linkCapacity); not queued, nothing overwritten
};

/// The distance of the leader link: the receiver's from the ground station [m].
template <class Scalar> double leaderDistance(const LinkModel& m, const Vec3<Scalar>& receiver) {
  return (receiver.template cast<double>() - m.origin).norm();
}

/// Sends `msg` at t, `distance` [m] between sender and receiver (leaderDistance for the leader
/// link); the caller calls it when sendDue. Three draws from the link's stream whatever happens.
template <class Msg>
SendResult send(const LinkModel& m, LinkData<Msg>& d, double t, const Msg& msg, double distance) {
  const double u_state = d.rng.uniform(), u_loss = d.rng.uniform(), u_jitter = d.rng.uniform();
  d.next_slot = static_cast<long>(std::floor((t + link_time_tolerance) * m.rate)) + 1;
  LinkCounters& c = d.counters;
  ++c.sent;
  bool lost;
  if (m.has_burst) {
    d.bad = d.bad ? !(u_state < m.burst.p_leave) : (u_state < m.burst.p_enter);
    lost = d.bad && u_loss < m.burst.loss;
  } else {
    lost = u_loss < m.loss;
  }
  if (!(distance <= m.range)) {
    ++c.out_of_range;
    ++c.lost;
    return SendResult::out_of_range;
  }
  if (lost) {
    ++c.channel;
    ++c.lost;
    return SendResult::lost;
  }
  if (d.count >= d.ring.size()) {
    ++c.overflow;
    ++c.lost;
    return SendResult::full;
  }
  InFlight<Msg>& slot = d.ring[(d.head + d.count) % d.ring.size()];
  slot.msg = msg;
  slot.sent = t;
  slot.arrival = t + m.latency + u_jitter * m.jitter;
  slot.taken = false;
  ++d.count;
  return SendResult::queued;
}

/// The receiver takes at t every message that has arrived (arrival <= t), in the order of their
/// arrival (then of their send times); a message sent before the one held is dropped (stale).
/// Returns the number taken.
template <class Msg> int receive(LinkData<Msg>& d, double t) {
  int taken = 0;
  const std::size_t cap = d.ring.size();
  for (;;) {
    std::size_t best = cap;
    for (std::size_t k = 0; k < d.count; ++k) {
      const std::size_t i = (d.head + k) % cap;
      const InFlight<Msg>& f = d.ring[i];
      if (f.taken || f.arrival > t + link_time_tolerance) continue;
      if (best == cap || f.arrival < d.ring[best].arrival ||
          (f.arrival == d.ring[best].arrival && f.sent < d.ring[best].sent))
        best = i;
    }
    if (best == cap) break;
    InFlight<Msg>& f = d.ring[best];
    f.taken = true;
    if (d.rx.valid && f.sent < d.rx.sent) {
      ++d.counters.stale;
      ++d.counters.lost;
    } else {
      d.rx.valid = true;
      d.rx.msg = f.msg;
      d.rx.sent = f.sent;
      d.rx.arrived = t;
      ++d.counters.received;
      ++taken;
    }
  }
  while (d.count > 0 && d.ring[d.head].taken) {
    d.head = (d.head + 1) % cap;
    --d.count;
  }
  return taken;
}

/// Counts the use of the information in hand at t for the age counters (call it once per step
/// at which the receiver uses the link). Returns whether a message is in hand.
template <class Msg> bool recordUse(LinkData<Msg>& d, double t) {
  LinkCounters& c = d.counters;
  if (!d.rx.valid) {
    ++c.unheard;
    return false;
  }
  const double age = d.rx.age(t);
  ++c.uses;
  c.age_sum += age;
  c.max_age = std::max(c.max_age, age);
  return true;
}

/// The leader's state `dt` [s] after the sample, by `p`: hold gives it as it is; extrapolate at
/// constant acceleration, p + v dt + a dt^2 / 2, v + a dt (and the yaw likewise at constant
/// yaw acceleration).
template <class Scalar> LeaderSample<Scalar> predictLeader(const LeaderSample<Scalar>& s,
                                                           NonDeducedT<Scalar> dt, Prediction p) {
  if (p == Prediction::hold) return s;
  LeaderSample<Scalar> out = s;
  const Scalar h2 = dt * dt / Scalar(2);
  out.position = s.position + dt * s.velocity + h2 * s.acceleration;
  out.velocity = s.velocity + dt * s.acceleration;
  out.yaw = s.yaw + dt * s.yaw_rate + h2 * s.yaw_acceleration;
  out.yaw_rate = s.yaw_rate + dt * s.yaw_acceleration;
  return out;
}

/// A neighbour's state `dt` [s] after its message, by `p`: hold, or at constant velocity p + v dt.
template <class Scalar> NeighbourState<Scalar> predictNeighbour(const NeighbourState<Scalar>& s,
                                                                NonDeducedT<Scalar> dt,
                                                                Prediction p) {
  if (p == Prediction::hold) return s;
  NeighbourState<Scalar> out = s;
  out.position = s.position + dt * s.velocity;
  return out;
}

/// What the receiver makes of its last message at t (valid only): predictLeader / predictNeighbour
/// over the message's age.
template <class Scalar>
LeaderSample<Scalar> heard(const Received<LeaderSample<Scalar>>& rx, double t, Prediction p) {
  return predictLeader(rx.msg, static_cast<Scalar>(rx.age(t)), p);
}
template <class Scalar>
NeighbourState<Scalar> heard(const Received<NeighbourState<Scalar>>& rx, double t, Prediction p) {
  return predictNeighbour(rx.msg, static_cast<Scalar>(rx.age(t)), p);
}

namespace rules {
inline bool isProbability(double v) { return v >= 0 && v <= 1; }
inline bool isRange(double v) { return v > 0; }  // +infinity: no limit
inline constexpr NumberRule probability{"in [0, 1]", &isProbability, "a probability in [0, 1]"};
}  // namespace rules

/// `network.leader.burst`, `network.neighbours.burst`: the keys of BurstChannel (fields.hpp).
constexpr auto fields(Tag<BurstChannel>) {
  using S = BurstChannel;
  return std::make_tuple(
      field("p_enter", &S::p_enter, rules::probability, "", "good -> bad, per message sent"),
      field("p_leave", &S::p_leave, rules::probability, "", "bad -> good, per message sent"),
      field("loss", &S::loss, rules::probability, "",
            "the probability that a message sent in the bad state is lost"));
}

/// `network.leader`, `network.neighbours`: the keys of LinkModel (fields.hpp), and `burst` (a
/// BurstChannel) beside them. `loss` is read by hand (one of it and `burst`), `origin` too (the
/// leader link's only).
constexpr auto fields(Tag<LinkModel>) {
  using S = LinkModel;
  return std::make_tuple(
      field("rate", &S::rate, rules::positive, "Hz",
            "messages sent per second (at most one a step)"),
      field("latency", &S::latency, rules::nonnegative, "s", "the fixed part of the delay"),
      field("jitter", &S::jitter, rules::nonnegative, "s", "extra delay, uniform in [0, jitter)"),
      field("loss", &S::loss, rules::probability, "",
            "the probability that a message is lost, independently (or burst)")
          .byHand(),
      field("range", &S::range, rules::positive_or_none, "m",
            "nothing arrives beyond it (leader: from origin; neighbours: between the two UAVs)"),
      field("origin", &S::origin, rules::finite, "m",
            "the ground station the leader link's range is from (leader only)")
          .byHand());
}

/// A link's parameters, `section` its key ("network.leader", "network.neighbours"): rate > 0,
/// latency and jitter >= 0, probabilities in [0, 1], range > 0 (infinity: none), origin finite,
/// and at most max_link_capacity messages in flight at the step `step`.
inline ParamError validateLink(const LinkModel& m, const char* section, double step) {
  if (!rules::isPositive(m.rate))
    return detail::paramError(section, "rate", "a number > 0 (Hz)", m.rate);
  if (!rules::isNonnegative(m.latency))
    return detail::paramError(section, "latency", "a number >= 0 (s)", m.latency);
  if (!rules::isNonnegative(m.jitter))
    return detail::paramError(section, "jitter", "a number >= 0 (s)", m.jitter);
  if (!rules::isProbability(m.loss))
    return detail::paramError(section, "loss", "a probability in [0, 1]", m.loss);
  if (m.has_burst) {
    if (!rules::isProbability(m.burst.p_enter))
      return detail::paramError(section, "burst.p_enter", "a probability in [0, 1]",
                                m.burst.p_enter);
    if (!rules::isProbability(m.burst.p_leave))
      return detail::paramError(section, "burst.p_leave", "a probability in [0, 1]",
                                m.burst.p_leave);
    if (!rules::isProbability(m.burst.loss))
      return detail::paramError(section, "burst.loss", "a probability in [0, 1]", m.burst.loss);
  }
  if (!rules::isRange(m.range))
    return detail::paramError(section, "range", "a number > 0 (m)", m.range);
  for (int k = 0; k < 3; ++k)
    if (!rules::isFinite(m.origin[k]))
      return detail::paramError(section, "origin", "3 finite numbers (m)", m.origin[k]);
  if (!(linkCapacity(m, step) <= max_link_capacity))
    return detail::paramError(section, "rate",
                              "a rate whose messages in flight, rate x (latency + jitter + 2 "
                              "steps) + 2, are at most 65536",
                              m.rate);
  return {};
}

}  // namespace formation
