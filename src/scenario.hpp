#pragma once
// Scenario files (INTERFACES.md "Scenario file"): the in-memory scenario, its strict loader
// and its echo. Program-side code: the library in include/ knows nothing of YAML.

#include <cstdint>
#include <stdexcept>
#include <optional>
#include <string>
#include <vector>

#include <formation/formation.hpp>

#include "diagnostics.hpp"
#include "text.hpp"

namespace YAML {
class Node;
}

namespace formation::sim {

using V3 = Vec3<double>;

/// The largest scenario seed: 2^63 - 1 (the echo writes it as a signed 64-bit integer).
constexpr long long kMaxScenarioSeed = 9223372036854775807LL;

enum class LeaderType { spiral, harmonic, waypoints, hover, series };

/// The leader as written in the file (kept for the echo) and as built.
struct LeaderSpec {
  LeaderType type = LeaderType::spiral;
  SpiralTrajectory<double> spiral;
  HarmonicTrajectory<double> harmonic;
  std::vector<V3> waypoints;
  double speed = 1.0;
  double turn_rate = 1.0;
  YawMode<double> yaw;  // harmonic, waypoints and series (without a yaw column)
  HoverTrajectory<double> hover;
  SeriesTrajectory<double> series;  ///< series: the spline, shared by every copy
  std::string series_file;          ///< series: the file, absolute (for the echo)
  bool series_yaw = false;          ///< series: the file has a yaw column

  LeaderTrajectory<double> build() const;
};

/// `leader` (type: waypoints): the keys of LeaderSpec (formation/fields.hpp). The points (a
/// list, at least 2) and the yaw (heading or a number) are read and written by hand beside the
/// table (scenario.cpp); the echo writes yaw last.
constexpr auto fields(Tag<LeaderSpec>) {
  using S = LeaderSpec;
  return std::make_tuple(
      field("points", &S::waypoints, "m", "the waypoints, at least 2")
          .expecting("a list of [x, y, z]")
          .byHand()
          .requiredKey(),
      field("speed", &S::speed, rules::positive, "m/s", "the peak speed of each leg").requiredKey(),
      field("yaw", &S::yaw, "rad", "heading: face each leg, turning in place; a number: that angle")
          .expecting("heading or a number")
          .byHand()
          .echoAfter("turn_rate"),
      field("turn_rate", &S::turn_rate, rules::positive, "rad/s",
            "the peak rate of each turn in place"));
}

/// A named formation change (formation.schedule entry); the library's FormationChange plus a name.
struct ScheduleEntry {
  FormationChange<double> change;
  std::string name;  ///< default "formation_K" (K from 1)
  /// at_waypoint: change.start is the time the leader reaches leader.points[at_waypoint], plus
  /// `delay` [s]; -1: change.start was given as `start`.
  long long at_waypoint = -1;
  double delay = 0;
};

/// A phase of the run for phases.csv: [start, end) [s].
struct PhaseSpec {
  std::string name;
  std::string kind;  ///< takeoff | approach | formation | transition
  double start = 0, end = 0;
};

/// A box of the scene (scene.boxes): drawn by scripts/plot_results.py; every run's clearance
/// to it is measured (clearance.csv), and with scene.solid touching it is a crash.
struct SceneBox {
  std::string name;
  V3 min = V3::Zero(), max = V3::Zero();
};

/// `network:` (INTERFACES.md "Network, coupling and faults"): the links a UAV hears the leader and its neighbours
/// over (include/formation/network.hpp). A link not given is exact and instantaneous: the
/// receiver reads the sender's state of this very step, as without a network.
struct NetworkSpec {
  bool has_leader = false;      ///< network.leader given
  LinkModel leader;             ///< used when has_leader (range from leader.origin)
  bool has_neighbours = false;  ///< network.neighbours given
  LinkModel neighbours;         ///< used when has_neighbours (range between the two UAVs)
  Prediction prediction = Prediction::hold;  ///< network.prediction: hold | extrapolate
};

/// `formation.coupling` (include/formation/coupling.hpp): each UAV's reference corrected toward
/// its desired offsets from what it last heard of its neighbours.
struct CouplingSpec {
  CouplingParams<double> params;
  GraphSpec graph;  ///< 0-based UAV indices (the file's are 1-based)
};

enum class FaultType { link_down, lost, rotor };

/// One entry of `faults:` ({uav, at, type} and, for `rotor`, {rotor, efficiency}).
struct FaultSpec {
  FaultType type = FaultType::lost;
  std::size_t uav = 0;    ///< 0-based (the file's `uav` is 1-based)
  double at = 0;          ///< [s] from then on
  int rotor = 0;          ///< type rotor: 0-based (the file's `rotor` is 1 to 4)
  double efficiency = 1;  ///< type rotor: the fraction of its thrust that rotor gives, in [0, 1]
};

/// `formation.on_loss`: what the others do when a UAV is lost.
enum class OnLoss {
  keep,         ///< every UAV keeps its slot; the lost UAV's slot stays empty
  close_ranks,  ///< the remaining UAVs reassigned to the slots for the least total travel
};

/// The default vehicle.radius beyond vehicle.arm_length [m]: the Hummingbird's rotor radius
/// (RotorS, rotors_description/urdf/hummingbird.xacro: radius_rotor 0.1).
constexpr double kDefaultRotorRadius = 0.1;

/// At most this many scene.boxes (INTERFACES.md "Limits"): each is checked at every substep of
/// every run.
constexpr std::size_t kMaxSceneBoxes = 10000;

struct Scenario {
  std::string file;  ///< where it was loaded from (for messages)
  std::string name;
  std::string description;
  double duration = 0;
  double dt = 0;
  double output_dt = 0;
  std::uint64_t seed = 1;
  double settle_time = 2.0;
  double divergence_limit = 1000.0;
  QuadrotorParams<double> vehicle;
  PlantOptions<double>
      plant;  ///< with attitude_substeps and integrator (the file's top-level keys)
  LeaderSpec leader;
  std::vector<V3> offsets;
  std::string formation_name =
      "formation_0";                    ///< formation.name: the name of `offsets` in phases.csv
  std::vector<ScheduleEntry> schedule;  ///< formation.schedule (empty: fixed offsets)
  GroundParams<double> ground;          ///< plant.ground, plant.ground_crash_speed
  bool has_downwash = false;         ///< plant.downwash: the UAVs of a controller fly in lockstep
  DownwashParams<double> downwash;   ///< used when has_downwash (include/formation/downwash.hpp)
  double safety_min_separation = 0;  ///< safety.min_separation [m]; 0: no check
  double safety_min_clearance = 0;   ///< safety.min_clearance [m]; 0: no check
  bool has_safety_filter = false;    ///< safety.filter: every controller's command is filtered
  SafetyModel<double>
      safety_filter;              ///< used when has_safety_filter (vehicle_radius: vehicleRadius())
  bool has_network = false;       ///< `network:` given
  NetworkSpec network;            ///< used when has_network
  bool has_coupling = false;      ///< formation.coupling given
  CouplingSpec coupling;          ///< used when has_coupling
  std::vector<FaultSpec> faults;  ///< `faults:`, in the file's order
  OnLoss on_loss = OnLoss::keep;  ///< formation.on_loss
  /// formation.close_ranks_cost: distance (the least total travel) | squared_distance
  AssignmentCost close_ranks_cost = AssignmentCost::distance;
  std::vector<SceneBox> scene;  ///< scene.boxes
  bool scene_solid = false;     ///< scene.solid: touching a box is a crash
  /// vehicle.radius [m] as given; < 0: not given (vehicleRadius() derives it).
  double vehicle_radius = -1;
  std::vector<V3> initial_positions;
  std::vector<double> initial_yaws;
  std::vector<WindComponent<double>> wind;
  SensorParams<double> sensors;  ///< `sensors:` (default: exact, no delay)
  std::vector<std::string> controllers;
  BsmcPositionGains<double> position_gains;
  AttitudeGains<double> attitude_gains;
  RbfParams<double> rbf;
  RobustRbfParams<double>
      rbf_robust;  ///< derived values left at "derive" (simulation.cpp derives them)
  ObserverParams<double> dob;
  SmcPositionController<double>::Params smc;
  MpcPositionController<double>::Params mpc;

  /// Every file the scenario read besides itself (its series files), in reading order: the
  /// absolute path and the FNV-1a 64 digest of the bytes read (fnv1a64Hex). A batch's identity
  /// covers them, so that shards or a resume never mix runs of two versions of a file.
  struct InputFile {
    std::string path, digest;
  };
  std::vector<InputFile> input_files;

  int duration_line = 1,
      duration_column = 1;  ///< where `duration` is in the file (for budget messages)

  std::size_t uavCount() const { return offsets.size(); }
  /// The UAVs of a controller fly together, step by step (plant.downwash: each other's wakes;
  /// safety.filter: each other's states; a network, coupling or faults: each other's messages),
  /// one job per controller.
  bool flownTogether() const { return has_downwash || has_safety_filter || hasNetworkOutputs(); }
  /// A network, coupling or faults: network.csv and formation.csv are written.
  bool hasNetworkOutputs() const { return has_network || has_coupling || !faults.empty(); }
  /// The radius of the sphere whose clearance to the boxes is measured [m]: vehicle.radius,
  /// default vehicle.arm_length + kDefaultRotorRadius (the rotor discs' reach).
  double vehicleRadius() const {
    return vehicle_radius >= 0 ? vehicle_radius : vehicle.arm_length + kDefaultRotorRadius;
  }
  long steps() const;         ///< number of position-loop steps
  long outputStride() const;  ///< output_dt / dt
  /// The substep h = dt / attitude_substeps [s] (substepOf, quadrotor.hpp).
  double substep() const { return substepOf(dt, plant.attitude_substeps); }
  FormationSchedule<double> formationSchedule() const;  ///< offsets + schedule, for the library
  /// The phases of phases.csv: the initial one ([0, settle_time): takeoff with plant.ground,
  /// approach without), then each formation and each transition, clipped to the run.
  std::vector<PhaseSpec> phases() const;
};

/// The rule of `seed`: 0 to kMaxScenarioSeed.
inline constexpr IntegerRule kScenarioSeedRule{0, kMaxScenarioSeed,
                                               "an integer from 0 to 9223372036854775807"};

/// The scenario file's top-level keys (formation/fields.hpp), in the file's order; the sections
/// (vehicle, plant, ...) follow them. Read and written by hand beside the table (scenario.cpp,
/// scenario_echo.cpp): name and description (text), attitude_substeps and integrator
/// (PlantOptions' members: rules::attitude_substeps, rk4 or euler), and the rules that tie the
/// times together (dt <= duration, duration and output_dt whole multiples of dt, settle_time
/// below duration). output_dt's default is dt.
constexpr auto fields(Tag<Scenario>) {
  using S = Scenario;
  return std::make_tuple(
      field("name", &S::name, "", "names the output folder")
          .expecting("letters, digits, '_' or '-'")
          .byHand()
          .requiredKey(),
      field("description", &S::description, "", "free text").expecting("a string").byHand(),
      field("duration", &S::duration, rules::positive, "s",
            "the run's length, a whole multiple of dt")
          .requiredKey(),
      field("dt", &S::dt, rules::positive, "s", "the position loop's step").requiredKey(),
      field("attitude_substeps", &S::plant, "", "attitude loop and plant at dt / attitude_substeps")
          .expecting("an integer from 1 to 10000")
          .byHand(),
      field("output_dt", &S::output_dt, rules::positive, "s",
            "the traces' step, a whole multiple of dt; default dt"),
      field("seed", &S::seed, kScenarioSeedRule, "", "the seed of every random draw"),
      field("settle_time", &S::settle_time, rules::nonnegative, "s",
            "the first phase; the metrics start after it"),
      field("divergence_limit", &S::divergence_limit, rules::positive, "m",
            "a position error beyond it is a divergence"),
      field("integrator", &S::plant, "", "the plant's fixed-step integrator")
          .expecting("rk4 or euler")
          .byHand());
}

/// The default controller set, in order (a scenario that names no controllers runs these):
/// the paper's four. The controllers added later run only when named.
const std::vector<std::string>& knownControllers();

/// Every controller this build knows (AllControllers, include/formation/registry.hpp): the
/// default set, then rbf_bsmc_robust and bsmc_dob (and a test build's controllers).
const std::vector<std::string>& allControllers();

/// Loads and validates a scenario file. Throws InputError; appends warnings.
Scenario loadScenario(const std::string& path, std::vector<Warning>& warnings);

/// Loads a scenario from YAML text (`file` names it in messages).
Scenario loadScenarioFromString(const std::string& text, const std::string& file,
                                std::vector<Warning>& warnings);

/// Loads a scenario from an already parsed YAML document (the batch runner edits the base
/// scenario's tree, then validates it with the same strict rules). `file` names it in messages.
Scenario loadScenarioFromNode(const YAML::Node& root, const std::string& file,
                              std::vector<Warning>& warnings);

/// Validates a comma-separated controller list; throws UsageError `OPTION: WHAT` (`option`:
/// "--controllers", or "controllers" for the Python module's argument).
std::vector<std::string> parseControllerList(const std::string& list, const std::string& option);

/// The scenario as YAML, every default filled in, numbers in shortest round-trip form.
std::string scenarioToYaml(const Scenario& s);

/// A library validation error (formation/validate.hpp) as `KEY: expected WHAT, got VALUE`,
/// numbers in shortest round-trip form ("" when e.ok()).
std::string paramErrorMessage(const ParamError& e);

/// Every library check of a loaded scenario's parameters and what is derived from them
/// (formation/validate.hpp: step, vehicle, plant, ground, wind, the wind's drag, sensors, gains,
/// each controller's model), the first error or ok. The loader reports it at the key; whatever
/// changes a scenario after loading (a batch's wind_scale or jitter) goes through the same list,
/// so that a check added here holds for both.
ParamError validateScenarioParams(const Scenario& s);

/// A start touching a box (clearance <= 0) with scene.solid: UAV index, box index, clearance.
struct StartContact {
  std::size_t uav = 0, box = 0;
  double clearance = 0;
};
/// The first such start (UAV by UAV, box by box), or none: the loader refuses it at
/// formation.initial_positions, the batch a jittered start at monte_carlo.initial_position_jitter.
std::optional<StartContact> startTouchingBox(const Scenario& s);
/// "UAV 3 starts touching the box pillar (clearance -0.5 m with vehicle.radius 0.3 m) with scene.solid: true".
std::string startContactMessage(const Scenario& s, const StartContact& c);

/// Controller C's parameters from the scenario's gains: its registry traits' assembly
/// (ControllerTraits<C>::params, include/formation/registry.hpp).
template <class C> typename C::Params controllerParams(const Scenario& s, ControllerTag<C> = {}) {
  return ControllerTraits<C>::params(s);
}

/// The closed-loop model runUav flies with controller C (vehicle, plant, gains, dt, ...): one
/// place for it, shared with the Python module's library hooks; defaults derived.
template <class C> UavModel<C> uavModelFor(const Scenario& s) {
  UavModel<C> model;
  model.vehicle = s.vehicle;
  model.plant = s.plant;
  model.attitude = s.attitude_gains;
  model.position = controllerParams(s, ControllerTag<C>{});
  model.dt = s.dt;
  model.ground = s.ground;
  model.sensors = s.sensors;
  model.air = Wind<double>{s.wind}.airPart();
  model.has_safety = s.has_safety_filter;
  model.safety = s.safety_filter;
  deriveDefaults(model);  // the robust RBF's and the observer's "derive" values
  return model;
}

}  // namespace formation::sim
