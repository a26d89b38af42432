name: as_printed_scenario2
description: >-
  Paper Scenario 2 exactly as printed: Table 1 vehicle (m = 0.68 kg), Table 2 gains
  (RBF a = 0.1, b = 10; the code's beta = 0.3), the printed initial positions [2,0,9], [5,2,7],
  [-3,-2,8] (which do not match the paper's own error figure), commanded coupling, the authors'
  inspection path in the plotted frame (z + 3 m) and the rectangle wind of the paper's figure.
duration: 32.0
dt: 0.01
seed: 1
settle_time: 2.0
vehicle:
  mass: 0.68
  gravity: 9.81
  inertia: [0.007, 0.007, 0.012]
  arm_length: 0.17
plant:
  attitude_coupling: commanded
leader:
  type: harmonic
  offset: [0, -15, 4.5]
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
  initial_positions: [[2, 0, 9], [5, 2, 7], [-3, -2, 8]]
wind:
  - {type: rectangle, start: 10.0, duration: 10.0, amplitude: [10, 15, 5]}
  - {type: rectangle, start: 20.0, duration: 10.0, amplitude: [15, 22, 15]}
  - {type: step, start: 30.0, amplitude: [11, 13, 10]}
gains:
  position: {lambda: 3, gamma: 2, c1: 2, c2: 2, epsilon: 0.05}
  attitude: {lambda: 5, gamma: 5, c1: 2, c2: 2, epsilon: 0.05}
  rbf: {neurons: 50, a: 0.1, b: 10, eta: 0.2, beta: 0.3, center_range: 15, initial_weights: uniform}
  # The paper's model lets every controller command any U (thrust may go negative); its wind
  # needs up to ~32 m/s^2 (22 N on 0.68 kg). The MPC's box is opened to the same authority so
  # that the comparison is of control laws, not of actuator limits. The library default
  # (a real quadrotor's box) is used in config/gusts.yaml.
  mpc: {u_min: [-40, -40, -40], u_max: [40, 40, 40]}
