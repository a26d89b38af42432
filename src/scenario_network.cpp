#include "scenario_network.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

#include <yaml-cpp/yaml.h>

namespace formation::sim {

const char* faultTypeName(FaultType t) {
  switch (t) {
    case FaultType::link_down:
      return "link_down";
    case FaultType::lost:
      return "lost";
    case FaultType::rotor:
      return "rotor";
  }
  return "?";
}

const char* onLossName(OnLoss o) { return o == OnLoss::close_ranks ? "close_ranks" : "keep"; }

const char* predictionName(Prediction p) {
  return p == Prediction::extrapolate ? "extrapolate" : "hold";
}

namespace {

/// A UAV as the file numbers it: an integer from 1 to `count` (formation.offsets), 0-based here.
std::size_t readUavNumber(const YamlReader& r, const YAML::Node& n, const std::string& key,
                          std::size_t count) {
  const std::string range =
      "an integer from 1 to " + std::to_string(count) + " (a UAV of formation.offsets)";
  if (!n.IsScalar()) r.fail(n, key + ": expected " + range);
  const std::string& text = n.Scalar();
  long long v = 0;
  const auto res = std::from_chars(text.data(), text.data() + text.size(), v);
  if (res.ec != std::errc() || res.ptr != text.data() + text.size() || v < 1 ||
      static_cast<unsigned long long>(v) > count)
    r.fail(n, key + ": expected " + range + ", got " + YamlReader::shortText(text));
  return static_cast<std::size_t>(v - 1);
}

/// A library error about a link or the coupling, at the node of its key (the section's when the
/// file does not give it).
/// The value as the file writes it when the key is there (as validateLoaded does).
[[noreturn]] void failAt(const YamlReader& r, const YAML::Node& section, const ParamError& e) {
  const YAML::Node own = section.IsMap() ? section[e.key] : YAML::Node();
  std::string message = paramErrorMessage(e);
  if (own && own.IsScalar())
    message =
        message.substr(0, message.rfind(", got ")) + ", got " + YamlReader::shortText(own.Scalar());
  r.fail(own ? own : section, message);
}

/// network.leader or network.neighbours: LinkModel's table, `loss` or `burst`, `origin` (leader).
LinkModel readLink(const YamlReader& r, const YAML::Node& n, const char* section, bool leader,
                   const Scenario& s, std::vector<Warning>& warnings) {
  const std::string path = section;
  if (!n.IsMap())
    r.fail(n, path + ": expected a mapping of {" + join(fieldKeys<LinkModel>({"burst"})) + "}");
  std::vector<std::string> keys = fieldKeys<LinkModel>({"burst"});
  if (!leader)
    keys.erase(
        std::find(keys.begin(), keys.end(), "origin"));  // the distance is between the two UAVs
  r.checkMap(n, path, keys);
  LinkModel m;
  readFields(r, n, path, m);
  if (n["loss"] && n["burst"])
    r.fail(
        n["burst"],
        path + ": give loss (independent losses) or burst (a Gilbert-Elliott channel), not both");
  readNamedField(r, n, path, m, "loss");
  if (const YAML::Node b = n["burst"]) {
    const std::string bpath = path + ".burst";
    if (!b.IsMap())
      r.fail(b, bpath + ": expected a mapping of {" + join(fieldKeys<BurstChannel>()) + "}");
    r.checkMap(b, bpath, fieldKeys<BurstChannel>());
    readFields(r, b, bpath, m.burst);
    m.has_burst = true;
  }
  if (leader && n["origin"]) m.origin = r.vec3(n["origin"], path + ".origin");
  if (const ParamError e = validateLink(m, section, s.dt))
    failAt(r, n, e);  // the messages in flight at dt
  if (m.rate * s.dt > 1 + 1e-9)
    r.warn(n["rate"],
           path + ".rate: " + formatDouble(m.rate) + " Hz is above the step rate 1 / dt = " +
               formatDouble(1 / s.dt) + " Hz: at most one message is sent a step",
           warnings);
  return m;
}

void readNetwork(const YamlReader& r, const YAML::Node& n, Scenario& s,
                 std::vector<Warning>& warnings) {
  r.checkMap(n, "network", {"leader", "neighbours", "prediction"});
  if (!n["leader"] && !n["neighbours"])
    r.fail(n,
           "network: expected a leader link, a neighbours link or both (network.leader, "
           "network.neighbours)");
  NetworkSpec net;
  if (const YAML::Node l = n["leader"]) {
    net.has_leader = true;
    net.leader = readLink(r, l, "network.leader", true, s, warnings);
  }
  if (const YAML::Node nb = n["neighbours"]) {
    net.has_neighbours = true;
    net.neighbours = readLink(r, nb, "network.neighbours", false, s, warnings);
    if (s.uavCount() < 2)
      r.warn(nb, "network.neighbours: one UAV: it has no neighbours to hear", warnings);
  }
  if (const YAML::Node p = n["prediction"])
    net.prediction = r.choice(p, "network.prediction", {"hold", "extrapolate"}) == "extrapolate"
                         ? Prediction::extrapolate
                         : Prediction::hold;
  s.has_network = true;
  s.network = net;
}

/// formation.coupling.graph.edges: [[i, j], ...], 1-based, two different UAVs each, each pair once.
std::vector<std::array<int, 2>> readEdges(const YamlReader& r, const YAML::Node& n,
                                          const std::string& key, std::size_t count) {
  if (!n.IsSequence() || n.size() == 0)
    r.fail(n, key + ": expected a non-empty list of edges [i, j] (UAVs from 1)");
  std::vector<std::array<int, 2>> out;
  for (std::size_t k = 0; k < n.size(); ++k) {
    const std::string ek = key + "[" + std::to_string(k) + "]";
    const YAML::Node e = n[k];
    if (!e.IsSequence() || e.size() != 2)
      r.fail(e, ek + ": expected an edge [i, j] of two UAVs (from 1)");
    std::array<int, 2> edge{};
    for (std::size_t q = 0; q < 2; ++q)
      edge[q] = static_cast<int>(readUavNumber(r, e[q], ek + "[" + std::to_string(q) + "]", count));
    if (edge[0] == edge[1])
      r.fail(e, ek + ": an edge from UAV " + std::to_string(edge[0] + 1) + " to itself");
    for (std::size_t p = 0; p < out.size(); ++p)
      if ((out[p][0] == edge[0] && out[p][1] == edge[1]) ||
          (out[p][0] == edge[1] && out[p][1] == edge[0]))
        r.fail(e, ek + ": the edge between UAVs " + std::to_string(edge[0] + 1) + " and " +
                      std::to_string(edge[1] + 1) + " is listed twice (edges[" + std::to_string(p) +
                      "]; an edge goes both ways)");
    out.push_back(edge);
  }
  return out;
}

/// formation.coupling.graph: complete | ring | {nearest: K, by: offsets | positions} | {edges: [...]}.
GraphSpec readGraph(const YamlReader& r, const YAML::Node& n, std::size_t count) {
  const std::string path = "formation.coupling.graph";
  const std::string forms = "complete, ring, {nearest: K} or {edges: [[i, j], ...]}";
  GraphSpec g;
  if (n.IsScalar()) {
    const std::string v = n.Scalar();
    if (v == "complete") return g;
    if (v == "ring") {
      g.kind = GraphKind::ring;
      return g;
    }
    r.fail(n, path + ": unknown value '" + YamlReader::shortText(v) + "'" +
                  didYouMean(v, {"complete", "ring", "nearest", "edges"}) + "; expected " + forms);
  }
  if (!n.IsMap()) r.fail(n, path + ": expected " + forms);
  r.checkMap(n, path, {"nearest", "by", "edges"});
  if (n["nearest"] && n["edges"]) r.fail(n["edges"], path + ": give nearest or edges, not both");
  if (n["edges"]) {
    if (n["by"])
      r.fail(n["by"], path + ".by: only with nearest (what the nearest are measured on)");
    g.kind = GraphKind::edges;
    g.edges = readEdges(r, n["edges"], path + ".edges", count);
    return g;
  }
  const YAML::Node k = n["nearest"];
  if (!k) r.fail(n, "missing required key '" + path + ".nearest' (or '" + path + ".edges')");
  g.kind = GraphKind::nearest;
  if (count < 2)
    r.fail(k, path + ".nearest: a formation of one UAV has no neighbours to be nearest");
  const long long most = static_cast<long long>(count) - 1;
  const long long v = r.checkedInteger<long long>(k, path + ".nearest", 1,
                                                  static_cast<std::uint64_t>(max_coupled_uavs));
  if (v > most)
    r.fail(k, path + ".nearest: expected an integer from 1 to " + std::to_string(most) +
                  " (the number of UAVs - 1), got " + YamlReader::shortText(k.Scalar()));
  g.nearest = static_cast<int>(v);
  if (const YAML::Node by = n["by"])
    g.by = r.choice(by, path + ".by", {"offsets", "positions"}) == "positions"
               ? NearestBy::positions
               : NearestBy::offsets;
  return g;
}

void readCoupling(const YamlReader& r, const YAML::Node& n, Scenario& s,
                  std::vector<Warning>& warnings) {
  const std::string path = "formation.coupling";
  if (!n.IsMap())
    r.fail(n, path + ": expected a mapping of {" +
                  join(fieldKeys<CouplingParams<double>>({"graph"})) + "}");
  r.checkMap(n, path, fieldKeys<CouplingParams<double>>({"graph"}));
  CouplingSpec c;
  readFields(r, n, path, c.params);
  if (const YAML::Node g = n["graph"]) c.graph = readGraph(r, g, s.uavCount());
  const int count = static_cast<int>(s.uavCount());
  if (const ParamError e = validateCoupling(c.params)) failAt(r, n, e);
  if (const ParamError e = validateGraph(c.graph, count)) failAt(r, n["graph"] ? n["graph"] : n, e);
  if (!(c.params.gain > 0) && !(c.params.velocity_gain > 0))
    r.warn(n, path + ": gain and velocity_gain are both 0: the coupling corrects nothing",
           warnings);
  if (count < 2) {
    r.warn(n, path + ": one UAV: it has no neighbours to keep its place from", warnings);
  } else if (c.graph.kind != GraphKind::nearest ||
             c.graph.by == NearestBy::offsets) {  // a fixed graph
    const Adjacency a = makeAdjacency<double>(c.graph, count, s.offsets.data());
    if (!a.isConnected())
      r.warn(n["graph"] ? n["graph"] : n,
             path + ".graph: the graph is not connected: its parts keep their shapes apart",
             warnings);
  }
  s.has_coupling = true;
  s.coupling = c;
}

/// faults: [{uav, at, type[, rotor, efficiency]}, ...].
void readFaults(const YamlReader& r, const YAML::Node& n, Scenario& s,
                std::vector<Warning>& warnings) {
  if (!n.IsSequence() || n.size() == 0)
    r.fail(n, "faults: expected a non-empty list of {uav, at, type}");
  std::vector<FaultSpec> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string key = "faults[" + std::to_string(i) + "]";
    const YAML::Node e = n[i];
    r.checkMap(e, key, {"uav", "at", "type", "rotor", "efficiency"});
    FaultSpec f;
    f.uav = readUavNumber(r, r.required(e, key, "uav"), key + ".uav", s.uavCount());
    const YAML::Node at = r.required(e, key, "at");
    f.at = r.number(at, key + ".at");
    if (!(f.at >= 0 && f.at < s.duration))
      r.fail(at, key + ".at: expected a time in [0, duration) = [0, " + formatDouble(s.duration) +
                     ") s, got " + YamlReader::shortText(at.Scalar()));
    const YAML::Node type = r.required(e, key, "type");
    const std::string t = r.choice(type, key + ".type", {"link_down", "lost", "rotor"});
    f.type = t == "rotor" ? FaultType::rotor : t == "lost" ? FaultType::lost : FaultType::link_down;
    if (f.type == FaultType::rotor) {
      if (!s.plant.has_rotors)
        r.fail(type, key +
                         ".type: a rotor fault needs plant.rotors (the rotors whose thrust it "
                         "cuts); set plant.rotors");
      f.rotor = r.checkedInteger<int>(r.required(e, key, "rotor"), key + ".rotor", 1, 4) - 1;
      const YAML::Node eff = r.required(e, key, "efficiency");
      f.efficiency =
          r.checked(eff, key + ".efficiency", r.number(eff, key + ".efficiency"),
                    rules::probability.range, [](double v) { return rules::isProbability(v); });
    } else {
      for (const char* k : {"rotor", "efficiency"})
        if (e[k]) r.fail(e[k], key + "." + k + ": only with type: rotor (this fault is " + t + ")");
    }
    if (f.type == FaultType::lost)
      for (std::size_t p = 0; p < out.size(); ++p)
        if (out[p].type == FaultType::lost && out[p].uav == f.uav)
          r.fail(e["uav"], key + ".uav: UAV " + std::to_string(f.uav + 1) +
                               " is lost twice (faults[" + std::to_string(p) +
                               "] loses it already)");
    if (f.type == FaultType::link_down && !s.has_network && !s.has_coupling)
      r.warn(type,
             key +
                 ".type: a link_down fault with no network and no formation.coupling: the UAV's "
                 "radio carries nothing to take down",
             warnings);
    out.push_back(f);
  }
  s.faults = std::move(out);
}

}  // namespace

void readNetworkAndFaults(const YamlReader& r, const YAML::Node& root, Scenario& s,
                          std::vector<Warning>& warnings) {
  if (const YAML::Node n = root["network"]) readNetwork(r, n, s, warnings);
  const YAML::Node f = root["formation"];
  if (const YAML::Node c = f["coupling"]) readCoupling(r, c, s, warnings);
  if (const YAML::Node faults = root["faults"]) readFaults(r, faults, s, warnings);
  if (const YAML::Node o = f["on_loss"]) {
    s.on_loss = r.choice(o, "formation.on_loss", {"keep", "close_ranks"}) == "close_ranks"
                    ? OnLoss::close_ranks
                    : OnLoss::keep;
    const bool lost = std::any_of(s.faults.begin(), s.faults.end(),
                                  [](const FaultSpec& x) { return x.type == FaultType::lost; });
    if (s.on_loss == OnLoss::close_ranks && !lost)
      r.warn(o,
             "formation.on_loss: close_ranks with no UAV lost (no fault of type lost): nothing to "
             "close",
             warnings);
  }
  if (const YAML::Node c = f["close_ranks_cost"]) {
    s.close_ranks_cost = r.choice(c, "formation.close_ranks_cost",
                                  {"distance", "squared_distance"}) == "squared_distance"
                             ? AssignmentCost::squared_distance
                             : AssignmentCost::distance;
    if (s.on_loss != OnLoss::close_ranks)
      r.warn(c, "formation.close_ranks_cost without formation.on_loss: close_ranks: unused",
             warnings);
  }
}

ParamError validateNetworkParams(const Scenario& s) {
  ParamError e;
  if (s.has_network && s.network.has_leader &&
      (e = validateLink(s.network.leader, "network.leader", s.dt)))
    return e;
  if (s.has_network && s.network.has_neighbours &&
      (e = validateLink(s.network.neighbours, "network.neighbours", s.dt)))
    return e;
  if (s.has_coupling) {
    if ((e = validateCoupling(s.coupling.params))) return e;
    if ((e = validateGraph(s.coupling.graph, static_cast<int>(s.uavCount())))) return e;
  }
  return e;
}

namespace {

std::string v3Text(const V3& v) {
  return "[" + formatDouble(v.x()) + ", " + formatDouble(v.y()) + ", " + formatDouble(v.z()) + "]";
}

void echoLink(std::ostream& o, const char* name, const LinkModel& m, bool leader) {
  o << "  " << name << ":\n"
    << blockFields(m, "    ", [&](const std::string& key) -> std::string {
         if (key == "loss") return m.has_burst ? std::string() : formatDouble(m.loss);
         return leader ? v3Text(m.origin) : std::string();  // origin
       });
  if (m.has_burst) o << "    burst: {" << flowFields(m.burst) << "}\n";
}

std::string graphText(const GraphSpec& g) {
  switch (g.kind) {
    case GraphKind::complete:
      return "complete";
    case GraphKind::ring:
      return "ring";
    case GraphKind::nearest:
      return "{nearest: " + std::to_string(g.nearest) +
             ", by: " + (g.by == NearestBy::positions ? "positions" : "offsets") + "}";
    case GraphKind::edges: {
      std::string t = "{edges: [";
      for (std::size_t k = 0; k < g.edges.size(); ++k)
        t += (k ? ", [" : "[") + std::to_string(g.edges[k][0] + 1) + ", " +
             std::to_string(g.edges[k][1] + 1) + "]";
      return t + "]}";
    }
  }
  return "complete";
}

}  // namespace

void echoCoupling(std::ostream& o, const Scenario& s) {
  if (s.has_coupling)
    o << "  coupling:\n"
      << blockFields(s.coupling.params, "    ") << "    graph: " << graphText(s.coupling.graph)
      << "\n";
  if (s.hasNetworkOutputs() || s.on_loss != OnLoss::keep)
    o << "  on_loss: " << onLossName(s.on_loss) << "\n";
  if (s.on_loss == OnLoss::close_ranks)
    o << "  close_ranks_cost: "
      << (s.close_ranks_cost == AssignmentCost::squared_distance ? "squared_distance" : "distance")
      << "\n";
}

void echoNetworkAndFaults(std::ostream& o, const Scenario& s) {
  if (s.has_network) {
    o << "network:\n";
    if (s.network.has_leader) echoLink(o, "leader", s.network.leader, true);
    if (s.network.has_neighbours) echoLink(o, "neighbours", s.network.neighbours, false);
    o << "  prediction: " << predictionName(s.network.prediction) << "\n";
  }
  if (!s.faults.empty()) {
    o << "faults:\n";
    for (const FaultSpec& f : s.faults) {
      o << "  - {uav: " << f.uav + 1 << ", at: " << formatDouble(f.at)
        << ", type: " << faultTypeName(f.type);
      if (f.type == FaultType::rotor)
        o << ", rotor: " << f.rotor + 1 << ", efficiency: " << formatDouble(f.efficiency);
      o << "}\n";
    }
  }
}

}  // namespace formation::sim
