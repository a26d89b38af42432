#pragma once
// What a run costs, estimated before it runs, and the budget it must fit (INTERFACES.md
// "Limits"): the steps weighted by their cost, the bytes of every output file. Above the runner
// and the writers (it flies pilot runs and sizes the files they write); the command line, the
// batch command and the Python module's run and fly check it before anything is flown.

#include <string>

#include "run.hpp"
#include "scenario.hpp"

namespace formation::sim {

/// Parses "csv" or "npy"; false for anything else.
bool parseTraceFormat(const std::string& text, TraceFormat& format);

/// "csv" or "npy": the trace files' extension.
const char* traceFormatName(TraceFormat format);

/// What a run costs, estimated before it runs (INTERFACES.md "Limits").
struct ResourceEstimate {
  long long runs = 0;          ///< controllers x UAVs
  long long steps = 0;         ///< position-loop steps of all runs
  long long samples = 0;       ///< output samples of all runs (rows of each trace file)
  long long trace_memory = 0;  ///< bytes the samples take when kept in memory (keep_traces)
  long long output_bytes = 0;  ///< bytes of the trace files (errors, disturbance, states): about,
                               ///< for csv; for npy exact (at most, when a run diverges); with
                               ///< plant.downwash, downwash.csv's bytes at most on top; plus
                               ///< clearance_bytes
  long long clearance_bytes = 0;  ///< at most the bytes of clearance.csv (0 without scene.boxes)
  TraceFormat format = TraceFormat::csv;  ///< of the trace files counted in output_bytes
  /// Position-loop steps weighted by their worst-case cost (the budget --max-steps counts these):
  /// 1 per step, an mpc step mpcStepWeight(gains.mpc) (its QP's iteration cap x horizon^3),
  /// plus box_work, pair_work, safety_work and message_work.
  long double work = 0;
  long double mpc_weight = 1;   ///< mpcStepWeight of the scenario's mpc (when it runs mpc)
  long double box_work = 0;     ///< scene.boxes: boxWork(s), in steps (part of work)
  long double pair_work = 0;    ///< plant.downwash: pairWork(s), in steps (part of work)
  long double safety_work = 0;  ///< safety.filter: safetyWork(s), in steps (part of work)
  long double messages =
      0;  ///< network: networkMessages(s), the messages of every link of every run
  long double message_work = 0;    ///< network: messageWork(s), in steps (part of work)
  bool separation = false;         ///< separation.csv counted in output_bytes
  long long separation_bytes = 0;  ///< its estimate (part of output_bytes)
};
/// The csv estimate's pilot flights: at most this many attitude substeps in all (mpc steps at
/// their worst-case cost; see csvTraceBytes).
constexpr double kPilotSubsteps = 40000;
ResourceEstimate estimateResources(const Scenario& s, TraceFormat format = TraceFormat::csv,
                                   bool separation = false, double pilot_substeps = kPilotSubsteps);

/// The bytes of the csv trace files of a run of `s` (errors, disturbance, states; and
/// separation.csv when `separation`, its part also in `separation_bytes`): the row prefixes, the
/// time column, the references and a force-only wind formatted exactly (at up to 256 sample
/// times); the columns that follow the flight from a pilot flight of each controller (up to 3
/// UAVs, 128 samples, `pilot_substeps` substeps in all): 1 character for a column that stays
/// exactly 0 there, else the average width measured on config/, or the pilot's own widths
/// where the pilot is the whole run.
long long csvTraceBytes(const Scenario& s, bool separation, long long& separation_bytes,
                        double pilot_substeps = kPilotSubsteps);

/// The worst-case cost of one mpc step in ordinary position-loop steps: 1 + 3 axes x
/// max_iterations x (horizon^3 / 3 + 4 horizon^2) / 2000 (a box-QP iteration is a Cholesky of
/// the free set and a few gradient and line-search products, qp_box.hpp; an ordinary step is
/// about 2000 such operations). 321 for the defaults (horizon 20, 50 iterations).
long double mpcStepWeight(const MpcPositionController<double>::Params& p);

/// What the budget counts of a controller, from its traits (formation/registry.hpp): whether it
/// has a disturbance estimate (the estimate's columns of the csv traces), the worst-case cost of
/// one step with the scenario's gains (mpc: mpcStepWeight; 1 for a closed-form law) and its
/// shares of the csv estimate's pilot flight. The closed-form values for a name of no controller.
struct ControllerCost {
  bool has_estimator = false;
  long double step_weight = 1;
  long double pilot_budget = 1;
};
ControllerCost controllerCost(const Scenario& s, const std::string& controller);

/// What a box of scene.boxes costs, in position-loop steps, at each substep of each UAV (its
/// clearance is measured there: clearance.hpp): 3.0 ns of CPU against 0.32 us for a step, rounded
/// up (docs/cli.md "What the step budget counts" says how it was measured).
constexpr long double kBoxSubstepSteps = 0.01L;
/// What a pair of UAVs of a controller costs with plant.downwash, in position-loop steps, at each
/// substep (the wake of each on the other: downwash.hpp's DownwashField): 11 ns (100 UAVs) to
/// 14 ns (1000 UAVs) against 0.32 us, rounded up.
constexpr long double kPairSubstepSteps = 0.05L;

/// What the safety filter (safety.filter) costs, in position-loop steps, at each step of each
/// UAV: its QP (bench/bench_safety_filter.cpp: 0.06 us with no row to 0.9 us with 32 feasible
/// rows, against 0.32 us for a step; up to 32 rows are kept), rounded up; and each other UAV
/// of the controller (a distance against the horizon, in the lockstep flight) and each box
/// (its closest point) looked at per step, as a box's substep.
constexpr long double kSafetyStepSteps = 3.0L;
constexpr long double kSafetyNeighbourSteps = 0.01L;

/// What a message of a network link costs, in position-loop steps (its channel step: three draws,
/// a slot of the ring, the receiver's look at it), as the safety filter's look at a neighbour.
constexpr long double kMessageSteps = 0.01L;

/// The messages the links of `network:` send in a run of `s`, every controller: per controller
/// the leader link's rate x duration x UAVs and the neighbours link's rate x duration x UAVs x
/// (UAVs - 1) (each ordered pair of UAVs a channel), a rate above the step's counted as one
/// message a step (0 without a network).
long double networkMessages(const Scenario& s);

/// The network's work of one run of `s` in steps: networkMessages(s) x kMessageSteps.
long double messageWork(const Scenario& s);

/// The safety filter's work of one run of `s` in steps: controllers x steps x UAVs x
/// (kSafetyStepSteps + (UAVs - 1 + boxes) x kSafetyNeighbourSteps) (0 without safety.filter).
long double safetyWork(const Scenario& s);

/// The boxes' work of one run of `s` in steps: controllers x UAVs x steps x attitude_substeps x
/// boxes x kBoxSubstepSteps (0 without scene.boxes).
long double boxWork(const Scenario& s);

/// The downwash's work of one run of `s` in steps: controllers x steps x attitude_substeps x
/// UAVs (UAVs - 1) / 2 pairs x kPairSubstepSteps (0 without plant.downwash).
long double pairWork(const Scenario& s);

/// The weighted position-loop steps of one run of `s` (every controller of s.controllers and UAV):
/// the steps (an mpc step at mpcStepWeight), boxWork, pairWork, safetyWork and messageWork.
long double scenarioWork(const Scenario& s);

/// The parts of `e.work` beyond one per step, for a message: "each mpc step counted as 321
/// (gains.mpc: ...)", "scene.boxes: ...", "plant.downwash: ..." joined by "; " (empty when the
/// work is the steps).
std::string workParts(const Scenario& s, const ResourceEstimate& e);

/// The rows of every series file of `s` (the leader's and each wind component's): what loading
/// its scenario parses again (a batch with key draws loads each run's scenario twice).
long long seriesRows(const Scenario& s);

/// The budget a run must fit unless the user raises it (formation_sim --max-output, --max-steps).
struct ResourceBudget {
  long long max_output_bytes = 2LL << 30;  ///< trace files: 2 GiB
  long long max_steps = 10000000000LL;     ///< position-loop steps of all runs: 1e10
};

/// Throws InputError at the scenario's `duration` when the estimate is past the budget; the
/// message gives the estimate, the limit and the option that raises it.
void checkBudget(const Scenario& s, const ResourceEstimate& e, const ResourceBudget& b);

/// "1.5 GiB", "640 KiB", "12 bytes".
std::string byteText(long long bytes);

/// Parses a size: digits with an optional K, M, G or T (powers of 1024; "2G", "512M", "100000").
bool parseByteSize(const std::string& text, long long& bytes);

}  // namespace formation::sim
