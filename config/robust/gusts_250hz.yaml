name: robust_gusts_250hz
description: >-
  config/gusts.yaml (three Table 1 Hummingbirds, m = 0.68 kg, on a 1 m/s waypoint path through
  full- and half-wavelength 1-cosine gusts and a rectangle, every one within the vehicle's
  authority; actual coupling at 250 Hz, the slowest inner loop inside the envelope (position loop at 125 Hz); thrust limited to twice the weight) with the
  saturation-aware inner loop (gains.attitude.design: robust, its gains and torque authority
  derived from the 4 ms substep, thrust_limits and arm_length) shared by every controller, and
  all six controllers named explicitly (the default set stays the paper's four, so files that
  name none keep their rows). rbf_bsmc_robust and bsmc_dob take every value from their defaults
  (attitude bandwidth 0.1/h = 25 rad/s, estimator bandwidth 5 rad/s, boundary layer 0.47 m/s, bound g): nothing is tuned for
  this file. Not from the paper.
duration: 40.0
dt: 0.008
attitude_substeps: 2
seed: 1
settle_time: 5.0
vehicle:
  mass: 0.68
  gravity: 9.81
  inertia: [0.007, 0.007, 0.012]
  arm_length: 0.17
plant:
  attitude_coupling: actual
  thrust_limits: [0.0, 13.34]
leader:
  type: waypoints
  points: [[0, 0, 3], [10, 0, 3], [10, 8, 4], [0, 8, 4]]
  speed: 1.0
  turn_rate: 0.5
  yaw: heading
formation:
  offsets: [[-1.5, 0, 0], [0, 1.5, 0], [0, -1.5, 0]]
  initial_positions: [[-1.5, 0, 3], [0, 1.5, 3], [0, -1.5, 3]]
wind:
  - {type: one_minus_cosine, start: 8.0, duration: 3.0, amplitude: [1.5, -1.0, 0.5], wavelength: full}
  - {type: one_minus_cosine, start: 18.0, duration: 4.0, amplitude: [-1.0, 1.5, -0.5], wavelength: half}
  - {type: rectangle, start: 28.0, duration: 6.0, amplitude: [0.8, 0.8, 0.3]}
controllers: [rbf_bsmc, bsmc, smc, mpc, rbf_bsmc_robust, bsmc_dob]
gains:
  attitude: {design: robust}
