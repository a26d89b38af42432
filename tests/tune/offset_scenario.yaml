# The tune tests' scenario: one UAV holding a hover point against a constant wind, the paper's
# plant (commanded coupling: the position loop sees U + D exactly). With BSMC (no estimate) and
# D above c1 the error settles at e = (D - c1) / (c2 (gamma + lambda)) on the wind's axis
# (include/formation/bsmc_position.hpp): 2 m/s^2 of wind, lambda 3, gamma 2.
name: tune_offset
duration: 8.0
dt: 0.01
seed: 1
settle_time: 6.0
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
plant: {attitude_coupling: commanded}
leader: {type: hover, position: [0, 0, 5]}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 5]]
wind:
  - {type: step, start: 0.0, amplitude: [2, 0, 0]}
gains:
  position: {lambda: 3, gamma: 2, c1: 0.5, c2: 1, epsilon: 0.05}
controllers: [bsmc]
