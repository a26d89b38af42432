name: scenario1_per_stage
description: >-
  config/scenario1.yaml (paper Scenario 1 as the published figures were made: the authors' code
  values, commanded attitude coupling, their wind) with one change: the RBF weights are updated
  at every stage of the solver, three times a step, as the authors' Simulink model runs its RBF
  block at each stage of its ode3 solver (gains.rbf.update: per_stage; docs/reproduction.md "9.
  The RBF update at every solver stage"). Only RBF-BSMC uses the RBF gains, so only it is flown.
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
controllers: [rbf_bsmc]
gains:
  position: {lambda: 3, gamma: 2, c1: 2, c2: 2, epsilon: 0.05}
  attitude: {lambda: 5, gamma: 5, c1: 2, c2: 2, epsilon: 0.05}
  rbf: {neurons: 50, a: 0.2, b: 28.284271247461902, eta: 0.2, beta: 0.3, center_range: 15, initial_weights: uniform,
        update: per_stage}
