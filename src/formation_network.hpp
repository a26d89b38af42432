#pragma once
// What each UAV of a formation flown together knows, when and from whom (docs/network.md "In a
// run"): the leader link (network.leader), the neighbour links (network.neighbours), the
// coupling of the references (formation.coupling), the faults (faults:) and closing ranks
// after a loss (formation.on_loss). The lockstep runner (flyTogether, simulation.cpp) calls it
// at fixed places of each step; without a network, coupling or faults it is off and every
// reference is today's exact followerReference(leader(t), offset(i, t)).
//
// Storage: the leader links, the schedule of sends, the assignment's solver and every per-UAV
// scratch array are sized at construction; a step allocates nothing, except that a neighbour
// pair first found within range (network.neighbours without a fixed coupling graph) gets its
// link then: its stream is seeded from its identity and advanced by the messages its sender
// sent before (counted as sent beyond range), so that it is the stream it would have been had
// it existed from the start.

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "run.hpp"
#include "scenario.hpp"

namespace formation::sim {

/// The most memory the neighbour links of one controller's formation may take [bytes]: a run
/// that would need more is refused before it starts (or, for pairs met during the run, when
/// the pairs met pass it), with a message, rather than failing to allocate.
constexpr double kMaxNeighbourLinkBytes = 1024.0 * 1024.0 * 1024.0;

class FormationNetwork {
 public:
  using Neighbour = NeighbourState<double>;
  using NeighbourLink = LinkData<Neighbour>;

  FormationNetwork(const Scenario& s, const LeaderTrajectory<double>& leader,
                   const FormationSchedule<double>& schedule)
      : s_(s), leader_(leader), schedule_(schedule), n_(s.uavCount()), on_(s.hasNetworkOutputs()) {
    flown_.resize(n_);
    if (!on_) return;
    const std::size_t n = n_;
    slot_.resize(n);
    for (std::size_t i = 0; i < n; ++i) slot_[i] = static_cast<int>(i);
    pending_.assign(n, -1);
    down_.assign(n, 0);
    lost_at_.assign(n, std::numeric_limits<double>::quiet_NaN());
    reassigned_at_.assign(n, std::numeric_limits<double>::quiet_NaN());
    fault_done_.assign(s.faults.size(), 0);
    plan_.resize(n);
    leader_known_.assign(n, 0);
    leader_held_.resize(n);
    leader_base_.resize(n);
    held_t_.assign(n, 0.0);
    position_.resize(n);
    off_.resize(n);
    offv_.resize(n);
    heard_.resize(n);
    exact_last_.resize(n);
    exact_last_t_.assign(n, 0.0);
    shape_sum_.assign(n, 0.0);
    shape_count_.assign(n, 0);
    shape_max_.assign(n, 0.0);
    remaining_.resize(n);
    remaining_uav_.resize(n);
    slots_.resize(n);
    slot_of_.resize(n);
    if (!s.faults.empty() && s.on_loss == OnLoss::close_ranks)
      solver_ = AssignmentSolver(static_cast<int>(n));
    const NetworkSpec& net = s.network;
    if (s.has_network && net.has_leader) {
      leader_links_.reserve(n);
      for (std::size_t i = 0; i < n; ++i)
        leader_links_.push_back(makeLinkData<LeaderSample<double>>(
            net.leader, s.dt, linkSeed(s.seed, LinkKind::leader, 0, i)));
    }
    if (s.has_coupling) {
      adjacency_ = makeAdjacency<double>(s.coupling.graph, static_cast<int>(n), s.offsets.data());
      by_positions_ = s.coupling.graph.kind == GraphKind::nearest &&
                      s.coupling.graph.by == NearestBy::positions;
    }
    if (neighbours()) {
      next_slot_.assign(n, 0);
      sends_.assign(n, 0);
      due_.assign(n, 0);
      tx_.resize(n);
      rx_.resize(n);
      // The pairs kept: a fixed coupling graph's, made now; otherwise (no coupling, a graph
      // rebuilt from the positions, or the safety filter, which looks at whoever is near) the
      // pairs found within range at a send time, found with the grid (every pair when the
      // range is unlimited, made now).
      by_range_ = !s.has_coupling || by_positions_ || s.has_safety_filter;
      const bool unlimited = !std::isfinite(net.neighbours.range);
      double upfront = 0;
      if (by_range_ && unlimited)
        upfront = static_cast<double>(n) * static_cast<double>(n > 0 ? n - 1 : 0);
      else if (s.has_coupling && !by_positions_)
        upfront = static_cast<double>(adjacency_.entries);
      checkMemory(upfront);
      if (by_range_ && unlimited) {
        for (std::size_t j = 0; j < n; ++j)
          for (std::size_t i = 0; i < n; ++i)
            if (i != j) makePair(static_cast<int>(j), static_cast<int>(i));
      } else if (s.has_coupling && !by_positions_) {
        for (int i = 0; i < adjacency_.n; ++i)
          for (const int* j = adjacency_.begin(i); j != adjacency_.end(i); ++j) makePair(*j, i);
      }
      if (by_range_ && !unlimited) {
        grid_ = SpatialGrid<double>(n);
        grid_point_.resize(n);
        grid_uav_.resize(n);
        grid_rank_.resize(n);
      }
    }
  }

  bool on() const { return on_; }
  bool neighbours() const { return s_.has_network && s_.network.has_neighbours; }
  bool leaderLink() const { return s_.has_network && s_.network.has_leader; }

  /// The bytes one neighbour pair takes (its link, its ring, its index entries).
  static double pairBytes(const LinkModel& m, double dt) {
    return static_cast<double>(sizeof(NeighbourLink) + sizeof(PairLink) + 4 * sizeof(int) + 64) +
           static_cast<double>(linkCapacity(m, dt)) *
               static_cast<double>(sizeof(InFlight<Neighbour>));
  }

  /// The step at t begins: the faults due (lost: its `flying` flag cleared; rotor:
  /// `on_rotor(i, rotor, efficiency)`; link_down), the assignment after a loss, the leader
  /// link's sends and receipts, and each UAV's reference: flown(i), plan(i). `flying`: the UAVs
  /// still flying; `positions(i)`: UAV i's true position.
  template <class Positions, class OnRotor>
  void beginStep(double t, std::vector<char>& flying, Positions&& positions, OnRotor&& on_rotor) {
    const LeaderSample<double> exact = evaluate(leader_, t);
    if (!on_) {
      for (std::size_t i = 0; i < n_; ++i)
        if (flying[i]) flown_[i] = followerReference(exact, schedule_.offset(i, t));
      return;
    }
    for (std::size_t i = 0; i < n_; ++i) position_[i] = positions(i);
    bool loss = false;
    for (std::size_t f = 0; f < s_.faults.size(); ++f) {
      const FaultSpec& fs = s_.faults[f];
      if (fault_done_[f] || t + 1e-9 * s_.dt < fs.at) continue;
      fault_done_[f] = 1;
      if (!flying[fs.uav]) continue;
      switch (fs.type) {
        case FaultType::link_down:
          down_[fs.uav] = 1;
          break;
        case FaultType::lost:
          flying[fs.uav] = 0;
          lost_at_[fs.uav] = t;
          loss = true;
          break;
        case FaultType::rotor:
          on_rotor(fs.uav, fs.rotor, fs.efficiency);
          break;
      }
    }
    if (loss && s_.on_loss == OnLoss::close_ranks) closeRanksAt(t, exact, flying);
    const bool link = leaderLink();
    for (std::size_t i = 0; i < n_; ++i) {
      if (!flying[i]) continue;
      if (link) {
        LinkData<LeaderSample<double>>& d = leader_links_[i];
        const LinkModel& m = s_.network.leader;
        if (!down_[i]) {
          if (sendDue(m, d, t)) send(m, d, t, exact, leaderDistance(m, position_[i]));
          receive(d, t);
          if (pending_[i] >= 0 && d.rx.valid && d.rx.sent + link_time_tolerance >= announced_)
            adopt(i, t);
        }
        leader_known_[i] = recordUse(d, t);
        if (leader_known_[i]) leader_held_[i] = heard(d.rx, t, s_.network.prediction);
      } else {
        if (pending_[i] >= 0) adopt(i, t);  // instantly without a leader link
        if (!down_[i]) {  // the exact leader, until its radio goes down: then the last one, held
          leader_base_[i] = exact;
          held_t_[i] = t;
        }
        leader_held_[i] =
            down_[i] ? predictLeader(leader_base_[i], t - held_t_[i], prediction()) : exact;
        leader_known_[i] = 1;
      }
      plan_[i] = followerReference(exact, schedule_.offset(static_cast<std::size_t>(slot_[i]), t));
      if (leader_known_[i]) {
        flown_[i] = followerReference(leader_held_[i],
                                      schedule_.offset(static_cast<std::size_t>(slot_[i]), t));
      } else {  // before its first message: a hover at its start
        flown_[i] = FollowerReference<double>{};
        flown_[i].translation.position = s_.initial_positions[i];
        flown_[i].yaw = s_.initial_yaws[i];
      }
    }
    exact_ = exact;
  }

  /// The reference UAV i flies this step (before the coupling's correction).
  FollowerReference<double>& flown(std::size_t i) { return flown_[i]; }
  /// The plan: the exact leader and the UAV's slot (what its tracking error is measured against).
  const FollowerReference<double>& plan(std::size_t i) const { return on_ ? plan_[i] : flown_[i]; }

  /// The neighbour links' sends and receipts at t, after every flying UAV's measurement:
  /// `measured(j)` its measured state (position, velocity).
  template <class Measured>
  void exchange(double t, const std::vector<char>& flying, Measured&& measured) {
    if (!on_) return;
    if (!neighbours()) {  // exact and instantaneous, a UAV whose radio is down held where it was
      for (std::size_t j = 0; j < n_; ++j)
        if (flying[j] && !down_[j]) {
          exact_last_[j].position = measured(j).position;
          exact_last_[j].velocity = measured(j).velocity;
          exact_last_t_[j] = t;
        }
      return;
    }
    const LinkModel& m = s_.network.neighbours;
    bool any = false;
    for (std::size_t j = 0; j < n_; ++j) {
      due_[j] = flying[j] && !down_[j] &&
                t + link_time_tolerance >= static_cast<double>(next_slot_[j]) / m.rate;
      any = any || due_[j];
    }
    const bool gridded = any && by_range_ && grid_.capacity() > 0;
    if (gridded) {  // the flying UAVs' positions (a diverged one's may not be finite)
      std::size_t g = 0;
      for (std::size_t j = 0; j < n_; ++j) {
        grid_rank_[j] = g;
        if (!flying[j]) continue;
        grid_point_[g] = position_[j];
        grid_uav_[g++] = j;
      }
      if (!grid_.build(grid_point_.data(), g, m.range))
        throw std::runtime_error("network.neighbours: UAV " +
                                 std::to_string(grid_uav_[std::min(grid_.firstBad(), g - 1)] + 1) +
                                 "'s position is too far from the origin for the range grid");
    }
    for (std::size_t j = 0; j < n_; ++j) {
      if (!due_[j]) continue;
      if (gridded)
        grid_.forEachNeighbour(grid_rank_[j], [&](std::size_t g) {
          const std::size_t i = grid_uav_[g];
          if (flying[i] &&
              index_.find(key(static_cast<int>(j), static_cast<int>(i))) == index_.end())
            makePair(static_cast<int>(j), static_cast<int>(i));
        });
      if (by_positions_ && adjacency_.n > 0)
        for (const int* i = adjacency_.begin(static_cast<int>(j));
             i != adjacency_.end(static_cast<int>(j)); ++i)
          if (flying[*i] && index_.find(key(static_cast<int>(j), *i)) == index_.end())
            makePair(static_cast<int>(j), *i);
      Neighbour msg;
      msg.position = measured(j).position;
      msg.velocity = measured(j).velocity;
      for (const int p : tx_[j]) {
        PairLink& pl = pairs_[static_cast<std::size_t>(p)];
        if (!flying[pl.receiver] || down_[pl.receiver])
          continue;  // its radio down: nothing more to it
        send(m, pl.link, t, msg, (position_[j] - position_[pl.receiver]).norm());
      }
      ++sends_[j];
      next_slot_[j] = static_cast<long>(std::floor((t + link_time_tolerance) * m.rate)) + 1;
    }
    for (PairLink& pl : pairs_) {
      if (!flying[pl.receiver] || !flying[pl.sender]) continue;
      if (!down_[pl.receiver]) receive(pl.link, t);
      recordUse(pl.link, t);
    }
  }

  /// What UAV i heard of UAV j at t (nullptr: nothing, or j no longer flying).
  template <class Measured> const Neighbour* heardOf(std::size_t i, std::size_t j, double t,
                                                     const std::vector<char>& flying,
                                                     Measured&& measured) {
    if (!flying[j]) return nullptr;
    if (neighbours()) {
      const auto it = index_.find(key(static_cast<int>(j), static_cast<int>(i)));
      if (it == index_.end()) return nullptr;
      const PairLink& pl = pairs_[static_cast<std::size_t>(it->second)];
      if (!pl.link.rx.valid) return nullptr;
      heard_[j] = heard(pl.link.rx, t, prediction());
      return &heard_[j];
    }
    if (down_[i]) return nullptr;  // its radio down: it hears no one
    if (down_[j]) {
      heard_[j] = predictNeighbour(exact_last_[j], t - exact_last_t_[j], prediction());
      return &heard_[j];
    }
    heard_[j].position = measured(j).position;
    heard_[j].velocity = measured(j).velocity;
    return &heard_[j];
  }

  /// formation.coupling: UAV i's flown reference corrected toward its desired offsets from what
  /// it heard of its neighbours (couplingCorrection); Delta from the leader it knows and each
  /// neighbour's slot. Nothing before it knows the leader.
  template <class Measured>
  void couple(std::size_t i, double t, const std::vector<char>& flying, Measured&& measured) {
    if (!on_ || !s_.has_coupling || !leader_known_[i]) return;
    const LeaderSample<double>& L = leader_held_[i];
    const auto fill = [&](std::size_t j) {
      const FollowerReference<double> r =
          followerReference(L, schedule_.offset(static_cast<std::size_t>(slot_[j]), t));
      off_[j] = r.translation.position - L.position;
      offv_[j] = r.translation.velocity - L.velocity;
    };
    fill(i);
    const int ii = static_cast<int>(i);
    for (const int* j = adjacency_.begin(ii); j != adjacency_.end(ii); ++j)
      fill(static_cast<std::size_t>(*j));
    const CouplingCorrection<double> c = couplingCorrection(
        s_.coupling.params, adjacency_, ii, measured(i), off_.data(), offv_.data(),
        [&](int j) { return heardOf(i, static_cast<std::size_t>(j), t, flying, measured); });
    flown_[i].translation.position += c.position;
    flown_[i].translation.velocity += c.velocity;
  }

  /// Rebuilds a `nearest` graph by positions from the measured positions (once a step).
  template <class Measured>
  void rebuildGraph(const std::vector<char>& flying, Measured&& measured) {
    if (!on_ || !by_positions_) return;
    for (std::size_t j = 0; j < n_; ++j)
      off_[j] = flying[j] ? V3(measured(j).position) : V3::Constant(1e300);
    buildNearest(adjacency_, off_.data());
  }

  /// The neighbours the safety filter of UAV i sees with network.neighbours: what it heard of each
  /// sender still flying; f(position, velocity) for each.
  template <class F>
  void forEachHeard(std::size_t i, double t, const std::vector<char>& flying, F&& f) {
    for (const int p : rx_[i]) {
      const PairLink& pl = pairs_[static_cast<std::size_t>(p)];
      if (!flying[pl.sender] || !pl.link.rx.valid) continue;
      const Neighbour h = heard(pl.link.rx, t, prediction());
      f(h.position, h.velocity);
    }
  }

  /// The shape error at an output sample t: for each flying UAV i, over its flying partners j,
  /// |(p_j - p_i) - (Delta_j - Delta_i)| with the true positions and the plan's offsets.
  void sampleShape(const std::vector<char>& flying) {
    if (!on_) return;
    for (std::size_t j = 0; j < n_; ++j)
      if (flying[j]) off_[j] = position_[j] - (plan_[j].translation.position - exact_.position);
    for (std::size_t i = 0; i < n_; ++i) {
      if (!flying[i]) continue;
      for (std::size_t j = 0; j < n_; ++j) {
        if (j == i || !flying[j]) continue;
        const double e2 = (off_[j] - off_[i]).squaredNorm();
        shape_sum_[i] += e2;
        ++shape_count_[i];
        shape_max_[i] = std::max(shape_max_[i], std::sqrt(e2));
      }
    }
  }

  /// UAV i's network, shape and fault figures into its run's metrics.
  void finish(std::size_t i, Metrics& m) const {
    if (!on_) return;
    if (leaderLink()) {
      m.leader_link.present = true;
      m.leader_link.add(leader_links_[i].counters);
    }
    if (neighbours()) {
      m.neighbour_link.present = true;
      for (const int p : rx_[i])
        m.neighbour_link.add(pairs_[static_cast<std::size_t>(p)].link.counters);
    }
    if (shape_count_[i] > 0) {
      m.shape_rmse = std::sqrt(shape_sum_[i] / static_cast<double>(shape_count_[i]));
      m.shape_max = shape_max_[i];
    }
    m.lost_at = lost_at_[i];
    m.reassigned_at = reassigned_at_[i];
    m.final_slot = slot_[i] + 1;
  }

  std::size_t pairCount() const { return pairs_.size(); }

 private:
  struct PairLink {
    int sender = 0, receiver = 0;
    NeighbourLink link;
  };

  Prediction prediction() const {
    return s_.has_network ? s_.network.prediction : Prediction::hold;
  }
  static std::uint64_t key(int sender, int receiver) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(sender)) << 32) |
           static_cast<std::uint32_t>(receiver);
  }

  void checkMemory(double pairs) const {
    const double bytes = pairs * pairBytes(s_.network.neighbours, s_.dt);
    if (bytes <= kMaxNeighbourLinkBytes) return;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0f", std::ceil(bytes / (1024.0 * 1024.0)));
    throw std::runtime_error(
        std::string("network.neighbours: ") + std::to_string(static_cast<long long>(pairs)) +
        " links between the UAVs would need " + buf + " MiB, more than the limit of 1024 MiB: " +
        "give the link a finite range, a sparser formation.coupling.graph, or fewer UAVs");
  }

  // The link from `sender` to `receiver`, its stream advanced by the messages the sender has
  // sent so far (each sent beyond range: the pair was not within range at any of them).
  void makePair(int sender, int receiver) {
    checkMemory(static_cast<double>(pairs_.size() + 1));
    const LinkModel& m = s_.network.neighbours;
    PairLink pl;
    pl.sender = sender;
    pl.receiver = receiver;
    pl.link = makeLinkData<Neighbour>(
        m, s_.dt,
        linkSeed(s_.seed, LinkKind::neighbour, static_cast<std::uint64_t>(sender),
                 static_cast<std::uint64_t>(receiver)));
    const Neighbour none;
    for (long k = 0; k < sends_[static_cast<std::size_t>(sender)]; ++k)
      send(m, pl.link, 0.0, none, std::numeric_limits<double>::infinity());
    pl.link.next_slot = next_slot_[static_cast<std::size_t>(sender)];
    const int p = static_cast<int>(pairs_.size());
    pairs_.push_back(std::move(pl));
    index_.emplace(key(sender, receiver), p);
    tx_[static_cast<std::size_t>(sender)].push_back(p);
    rx_[static_cast<std::size_t>(receiver)].push_back(p);
  }

  // The ground station's assignment after a loss at t: the m UAVs still flying (their true
  // positions) to the formation's first m slots (the plan's positions at t; the slots in the
  // order of formation.offsets, the last ones left empty), announced.
  void closeRanksAt(double t, const LeaderSample<double>& exact, const std::vector<char>& flying) {
    int m = 0;
    for (std::size_t i = 0; i < n_; ++i)
      if (flying[i]) {
        remaining_[static_cast<std::size_t>(m)] = position_[i];
        remaining_uav_[static_cast<std::size_t>(m)] = static_cast<int>(i);
        ++m;
      }
    for (int k = 0; k < m; ++k)
      slots_[static_cast<std::size_t>(k)] =
          followerReference(exact, schedule_.offset(static_cast<std::size_t>(k), t))
              .translation.position;
    const AssignmentResult r = closeRanks(solver_, remaining_.data(), m, slots_.data(), m,
                                          slot_of_.data(), s_.close_ranks_cost);
    if (!r.ok) return;  // (not reached: as many slots as UAVs, finite positions)
    for (int k = 0; k < m; ++k)
      pending_[static_cast<std::size_t>(remaining_uav_[static_cast<std::size_t>(k)])] =
          slot_of_[static_cast<std::size_t>(k)];
    announced_ = t;
  }

  void adopt(std::size_t i, double t) {
    if (pending_[i] != slot_[i]) {
      slot_[i] = pending_[i];
      reassigned_at_[i] = t;
    }
    pending_[i] = -1;
  }

  const Scenario& s_;
  const LeaderTrajectory<double>& leader_;
  const FormationSchedule<double>& schedule_;
  const std::size_t n_;
  const bool on_;
  std::vector<int> slot_, pending_;
  double announced_ = 0;
  std::vector<char> down_, fault_done_, leader_known_;
  std::vector<double> lost_at_, reassigned_at_;
  std::vector<FollowerReference<double>> flown_, plan_;
  std::vector<LeaderSample<double>> leader_held_, leader_base_;
  std::vector<double> held_t_;
  LeaderSample<double> exact_;
  std::vector<V3> position_, off_, offv_;
  std::vector<Neighbour> heard_, exact_last_;
  std::vector<double> exact_last_t_;
  std::vector<double> shape_sum_, shape_max_;
  std::vector<long> shape_count_;
  std::vector<V3> remaining_, slots_;
  std::vector<int> remaining_uav_, slot_of_;
  AssignmentSolver solver_;
  std::vector<LinkData<LeaderSample<double>>> leader_links_;
  Adjacency adjacency_;
  bool by_positions_ = false, by_range_ = false;
  std::vector<long> next_slot_, sends_;
  std::vector<char> due_;
  std::vector<PairLink> pairs_;
  std::unordered_map<std::uint64_t, int> index_;
  std::vector<std::vector<int>> tx_, rx_;
  SpatialGrid<double> grid_;
  std::vector<V3> grid_point_;
  std::vector<std::size_t> grid_uav_, grid_rank_;
};

}  // namespace formation::sim
