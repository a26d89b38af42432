# The bridge inspection of bridge_inspection.yaml flown over a radio network (docs/network.md):
# every UAV receives the virtual leader's state from the ground station over its own link, at
# 50 Hz, 100 ms late, each message lost with probability 0.1 (independently); between messages
# it extrapolates the last one at constant acceleration. The UAVs send their measured states to
# each other at 20 Hz, 20 ms late, 10 % lost, and each corrects its reference toward its desired
# offsets from what it last heard of the other two (formation.coupling: consensus on the offset
# errors, gain 0.3 per neighbour, the correction at most 0.5 m; no velocity correction).
# Everything else is bridge_inspection.yaml's, value for value. The variants of docs/network.md,
# without a copy of the file:
#   formation_sim config/missions/bridge_inspection_network.yaml                       # as written
#   ... --set formation.coupling.gain=0 --set name=bridge_network_uncoupled            # no correction
#   ... --set 'network.leader={rate: 50, latency: 0.1, burst: {p_enter: 0.01, p_leave: 0.08, loss: 0.9}}'
#       (a Gilbert-Elliott burst channel: the same 10 % of messages lost in the long run, in
#       bursts of 12.5 messages on average, 0.25 s)
#
# The paper's third experiment (its section "Validation with software-in-the-loop tests"),
# reproduced as closely as its text allows: three Hummingbirds take off from the paper's start
# positions on the ground, inspect the five columns of a scaled bridge in a vertical formation,
# then change to the paper's triangular formation to sweep the side and the deck.
#
# Bridge (scene.boxes; drawn by scripts/plot_results.py): five square columns 1.0 m x 1.0 m,
# 6.0 m tall, centres at x = -8, -4, 0, 4, 8 (4 m apart), y = 0; a deck 21 m long (x -10.5 to
# 10.5), 3 m wide (y -1.5 to 1.5), 0.6 m thick (z 6.0 to 6.6). Every run's clearance to each box
# (the vehicle a sphere of vehicle.radius, by default arm_length + 0.1 m rotor = 0.27 m) is
# measured at every substep (clearance.csv); safety.min_clearance warns below 0.3 m. The boxes
# are not solid here (a vehicle may fly through them); bridge_inspection_solid.yaml is this
# mission with scene.solid: true, where touching one ends the run.
#
# Path (planned here; the paper's planner, its ref. Bui2024, is not published). Leader
# waypoints at 1.5 m/s peak, rest to rest, yaw 0, times from the minimum-jerk legs
# (1.875 x length / speed each; the formation changes are anchored to the path with
# at_waypoint, so they move with it when a waypoint is edited):
#   0     - 3.75 s   take-off: the reference climbs from the ground (the UAVs start exactly on
#                    their references, in a "line" at the paper's positions) to 3 m
#   3.75  - 18.14 s  to the first column; line -> vertical from 5 s over 10 s
#   18.14 - 113.14 s stage 1: each column circled on a 3 m square (1 m from its faces, 15 s),
#                    4 m along the south side to the next (5 s); vertical formation, UAVs at
#                    1.5, 3 and 4.5 m (1.5 m under the deck)
#   113.2 - 118.2 s  vertical -> triangular (the paper's Delta = [2,0,0], [0,0,2], [0,0,-2])
#                    while moving out to the side sweep
#   119.0 - 147.8 s  stage 2a: the side, 2 m out from the deck edge (y = -3.5), UAVs at 2.5,
#                    4.5 and 6.5 m: columns and deck edge
#   147.8 - 158.4 s  climb at y = -3.5 to 9.5 m, then in over the deck end
#   158.4 - 187.2 s  stage 2b: the deck top, the lowest UAV 0.9 m above it; hold to 190 s
#
# Plant: the physical plant: rigid-body attitude, four rotors ("+", RotorS's
# Hummingbird: thrust 8.54858e-6 N/(rad/s)^2, moment 1.367773e-7 N m/(rad/s)^2, 838 rad/s, i.e.
# about 6 N per rotor; 12.5 ms motor lag), linear drag [0.1, 0.1, 0.15] N s/m, a true vehicle
# 10 % heavier (0.75 kg) with 7 % more inertia than the controllers' Table 1 model, a 0.6 rad
# tilt limit, sensor noise (2 mm, 1 cm/s, 1 mrad, 5 mrad/s) and a 10 ms delay, the inner loop at
# 500 Hz; wind: a 0.58 m/s mean breeze plus light MIL-F-8785C Dryden turbulence (as air
# velocity, at 5 m, for 1.5 m/s airspeed). The same values as tests/cli/physical/physical_plant.yaml.
# Controllers: the paper's four with Table 2 gains, then the robust RBF-BSMC and BSMC
# with a disturbance observer (their defaults, derived from the vehicle and the loop rates);
# every controller flies the saturation-aware inner loop (gains.attitude.design: robust), so
# the comparison is one of position loops.
name: bridge_inspection_network
description: "The paper's SIL bridge inspection (sec. Validation) as bridge_inspection.yaml, flown over a network: the leader's state at 50 Hz, 100 ms late, 10 % lost, extrapolated; the UAVs' states to each other at 20 Hz, 20 ms late, 10 % lost; formation keeping from neighbours (consensus coupling, complete graph). Physical plant (rigid body, rotors with lag, drag, mass mismatch, tilt limit, noisy delayed sensors), light Dryden turbulence."
duration: 190.0
dt: 0.01
attitude_substeps: 5
output_dt: 0.05
settle_time: 5.0
vehicle: {mass: 0.68, gravity: 9.81, inertia: [0.007, 0.007, 0.012], arm_length: 0.17, max_tilt: 0.6}
plant:
  attitude_coupling: actual
  rotational: rigid_body
  rotors: {configuration: plus, thrust_coefficient: 8.54858e-06, torque_coefficient: 1.367773e-07,
           max_speed: 838, time_constant: 0.0125}
  drag: [0.1, 0.1, 0.15]
  mass: 0.75
  inertia: [0.0075, 0.0075, 0.013]
  ground: true
  ground_crash_speed: 1.0
sensors: {position_noise: 0.002, velocity_noise: 0.01, euler_noise: 0.001, rate_noise: 0.005, delay: 0.01}
leader:
  type: waypoints
  speed: 1.5
  yaw: 0.0
  points:
    - [0, -8, 0]
    - [0, -8, 3]
    - [-9.5, -1.5, 3]
    - [-9.5, 1.5, 3]
    - [-6.5, 1.5, 3]
    - [-6.5, -1.5, 3]
    - [-9.5, -1.5, 3]
    - [-5.5, -1.5, 3]
    - [-5.5, 1.5, 3]
    - [-2.5, 1.5, 3]
    - [-2.5, -1.5, 3]
    - [-5.5, -1.5, 3]
    - [-1.5, -1.5, 3]
    - [-1.5, 1.5, 3]
    - [1.5, 1.5, 3]
    - [1.5, -1.5, 3]
    - [-1.5, -1.5, 3]
    - [2.5, -1.5, 3]
    - [2.5, 1.5, 3]
    - [5.5, 1.5, 3]
    - [5.5, -1.5, 3]
    - [2.5, -1.5, 3]
    - [6.5, -1.5, 3]
    - [6.5, 1.5, 3]
    - [9.5, 1.5, 3]
    - [9.5, -1.5, 3]
    - [6.5, -1.5, 3]
    - [10.5, -3.5, 4.5]
    - [-12.5, -3.5, 4.5]
    - [-12.5, -3.5, 9.5]
    - [-12.5, 0, 9.5]
    - [10.5, 0, 9.5]
formation:
  name: line
  coupling: {gain: 0.3, velocity_gain: 0, max_correction: 0.5, graph: complete}
  offsets: [[-8, 0, 0], [-4, 0, 0], [4, 0, 0]]
  initial_positions: [[-8, -8, 0], [-4, -8, 0], [4, -8, 0]]
  schedule:
    # 1.25 s after the take-off reaches 3 m (leader.points[1], at 3.75 s): from 5 s.
    - name: vertical
      at_waypoint: 1
      delay: 1.25
      transition: 10.0
      offsets: [[0, 0, 0], [0, 0, 1.5], [0, 0, -1.5]]
    # Just after the last column's square closes (leader.points[26], at 113.1386 s): the delay
    # makes the start 113.2 s exactly, the time this file gave by hand before.
    - name: triangular
      at_waypoint: 26
      delay: 0.06141945847334
      transition: 5.0
      offsets: [[2, 0, 0], [0, 0, 2], [0, 0, -2]]
safety: {min_separation: 1.0, min_clearance: 0.3}
wind:
  - {type: constant, kind: velocity, amplitude: [0.5, 0.3, 0.0]}
  - {type: dryden, intensity: light, altitude: 5, airspeed: 1.5}
scene:
  boxes:
    - {name: column_1, min: [-8.5, -0.5, 0.0], max: [-7.5, 0.5, 6.0]}
    - {name: column_2, min: [-4.5, -0.5, 0.0], max: [-3.5, 0.5, 6.0]}
    - {name: column_3, min: [-0.5, -0.5, 0.0], max: [0.5, 0.5, 6.0]}
    - {name: column_4, min: [3.5, -0.5, 0.0], max: [4.5, 0.5, 6.0]}
    - {name: column_5, min: [7.5, -0.5, 0.0], max: [8.5, 0.5, 6.0]}
    - {name: deck, min: [-10.5, -1.5, 6.0], max: [10.5, 1.5, 6.6]}
controllers: [rbf_bsmc, bsmc, smc, mpc, rbf_bsmc_robust, bsmc_dob]
gains:
  attitude: {design: robust}
network:
  leader: {rate: 50, latency: 0.1, loss: 0.1}
  neighbours: {rate: 20, latency: 0.02, loss: 0.1}
  prediction: extrapolate
