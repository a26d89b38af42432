name: scenario2
description: >-
  Paper Scenario 2 as the published figures were made (docs/authors_code.md): the authors'
  code values (m = 1.0 kg, their inertia, default RBF values), commanded attitude coupling,
  the authors' harmonic inspection path (in their frame, 3 m below the plotted one) with
  heading yaw, the initial positions that reproduce their error figure, and the rectangle
  wind read off the paper's figure: [10,15,5] N on 10-20 s, [15,22,15] N on 20-30 s,
  [11,13,10] N from 30 s.
duration: 32.0
dt: 0.01
seed: 1
settle_time: 2.0
vehicle:
  mass: 1.0
  gravity: 9.81
  inertia: [0.01, 0.01, 0.02]
  arm_length: 0.17
plant:
  attitude_coupling: commanded
leader:
  type: harmonic
  offset: [0, -15, 1.5]
  x:
    - {amplitude: 10, angular_frequency: 0.05, phase: 0.0}
    - {amplitude: 2, angular_frequency: 0.025, phase: 1.5707963267948966}
  y:
    - {amplitude: 15, angular_frequency: 0.06666666666666667, phase: 1.5707963267948966}
    - {amplitude: -5, angular_frequency: 0.2, phase: 0.0}
  z:
    - {amplitude: 0.5, angular_frequency: 0.5, phase: 0.0}
    - {amplitude: 0.5, angular_frequency: 1.0, phase: 1.5707963267948966}
  yaw: heading
formation:
  offsets: [[2, 0, 0], [0, 0, 2], [0, 0, -2]]
  initial_positions: [[2, 0, 3], [5, 2, 1], [-3, -2, 2]]
wind:
  - {type: rectangle, start: 10.0, duration: 10.0, amplitude: [10, 15, 5]}
  - {type: rectangle, start: 20.0, duration: 10.0, amplitude: [15, 22, 15]}
  - {type: step, start: 30.0, amplitude: [11, 13, 10]}
gains:
  position: {lambda: 3, gamma: 2, c1: 2, c2: 2, epsilon: 0.05}
  attitude: {lambda: 5, gamma: 5, c1: 2, c2: 2, epsilon: 0.05}
  rbf: {neurons: 50, a: 0.2, b: 28.284271247461902, eta: 0.2, beta: 0.3, center_range: 15, initial_weights: uniform}
  # The paper's model lets every controller command any U (thrust may go negative); its wind
  # needs up to ~32 m/s^2 (22 N on 0.68 kg). The MPC's box is opened to the same authority so
  # that the comparison is of control laws, not of actuator limits. The library default
  # (a real quadrotor's box) is used in config/gusts.yaml.
  mpc: {u_min: [-40, -40, -40], u_max: [40, 40, 40]}
