#pragma once
// The scenario's network, coupling and faults (`network:`, `formation.coupling`, `faults:`,
// `formation.on_loss`; include/formation/network.hpp and coupling.hpp): their keys' reader,
// their library checks and their echo, called by the loader and the echo of scenario.cpp.
// Part of the scenario layer.

#include <ostream>
#include <vector>

#include "diagnostics.hpp"
#include "scenario.hpp"
#include "yaml_reader.hpp"

namespace formation::sim {

/// Reads `network`, `formation.coupling`, `faults` and `formation.on_loss` of the document
/// `root` into s (has_network, network, has_coupling, coupling, faults, on_loss), each key
/// checked at its place (FILE:LINE:COLUMN): the links' numbers by their field tables (rates > 0,
/// delays >= 0, probabilities in [0, 1], range > 0 or .inf), `loss` or `burst`, each link's
/// messages in flight at dt (validateLink); the graph's UAVs (1-based in the file) and K; each
/// fault's UAV, time (in [0, duration)) and type (`rotor` with rotor 1 to 4 and efficiency in
/// [0, 1], and plant.rotors). Call it once the UAVs, duration, dt and plant are read. Warnings:
/// a link or a coupling with nothing to act on, a disconnected graph, a link_down fault with no
/// network nor coupling, close_ranks with no UAV lost.
void readNetworkAndFaults(const YamlReader& r, const YAML::Node& root, Scenario& s,
                          std::vector<Warning>& warnings);

/// The library's checks of what readNetworkAndFaults read (validateLink at dt for each link,
/// validateGraph, validateCoupling): part of validateScenarioParams. The first error or ok.
ParamError validateNetworkParams(const Scenario& s);

/// The echo of `formation.coupling` and `formation.on_loss` (every key, defaults filled in),
/// under an already written `formation:`: coupling only with one, on_loss with a network,
/// coupling or faults or when not `keep`; nothing otherwise.
void echoCoupling(std::ostream& o, const Scenario& s);

/// The echo of `network:` and `faults:` (every key, defaults filled in) at the top level;
/// nothing without them.
void echoNetworkAndFaults(std::ostream& o, const Scenario& s);

/// The file's names of the enums ("link_down", "close_ranks", "extrapolate", ...).
const char* faultTypeName(FaultType t);
const char* onLossName(OnLoss o);
const char* predictionName(Prediction p);

}  // namespace formation::sim
