name: gusts
description: >-
  Standard discrete gusts (full- and half-wavelength 1-cosine) and a rectangle, every one
  within the vehicle's authority (vertical force well below the weight), on the Table 1
  Hummingbird (m = 0.68 kg) holding a three-UAV formation on a waypoint path at 1 m/s with
  the attitude loop really closed at 1 kHz (actual coupling, 10 attitude substeps) and a
  thrust limit of twice the weight. Not from the paper: a check that the controllers handle
  gusts a real vehicle can fly through.
duration: 40.0
dt: 0.01
attitude_substeps: 10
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
