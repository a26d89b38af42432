name: scenario1
description: >-
  Paper Scenario 1 as the published figures were made (docs/authors_code.md): the authors'
  code values (m = 1.0 kg, Ix = Iy = 0.01, Iz = 0.02 kg m^2; RBF a = 0.2, b = 20*sqrt(2) in the
  paper's form, beta = 0.3), the ideal inner loop of their Simulink model (commanded
  attitude coupling), the spiral leader of eq. 30 and the wind their model builds: steps of
  [10,15,5] N at 5 s, [5,-5,6] N at 10 s, [-4,-9,-5] N at 15 s, plus two sines.
duration: 20.0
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
  type: spiral
  center: [0, 0, 5]
  radius: 5.0
  period: 20.0
  climb_rate: 0.5
  phase: 0.0
  yaw_offset: 1.5707963267948966
formation:
  offsets: [[2, 0, 0], [0, 0, 2], [0, 0, -2]]
  initial_positions: [[3, 2, 4], [2, 1, 4], [0, 0, 4]]
wind:
  - {type: step, start: 5.0, amplitude: [10, 15, 5]}
  - {type: step, start: 10.0, amplitude: [5, -5, 6]}
  - {type: step, start: 15.0, amplitude: [-4, -9, -5]}
  - {type: sine, amplitude: [4, -3, 3], angular_frequency: 1.0471975511965976, phase: 0.0}
  - {type: sine, amplitude: [-3, 2, 1], angular_frequency: 2.0943951023931953, phase: 0.0}
gains:
  position: {lambda: 3, gamma: 2, c1: 2, c2: 2, epsilon: 0.05}
  attitude: {lambda: 5, gamma: 5, c1: 2, c2: 2, epsilon: 0.05}
  rbf: {neurons: 50, a: 0.2, b: 28.284271247461902, eta: 0.2, beta: 0.3, center_range: 15, initial_weights: uniform}
  # The paper's model lets every controller command any U (thrust may go negative); its wind
  # needs up to ~32 m/s^2 (22 N on 0.68 kg). The MPC's box is opened to the same authority so
  # that the comparison is of control laws, not of actuator limits. The library default
  # (a real quadrotor's box) is used in config/gusts.yaml.
  mpc: {u_min: [-40, -40, -40], u_max: [40, 40, 40]}
