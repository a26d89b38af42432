# expect-rows: controllers=4 uavs=2 samples=13
# Harmonic leader, sine wind, 2 UAVs; output_dt does not divide the duration (2.5 s / 0.2 s):
# samples at t = 0, 0.2, ..., 2.4.
name: harmonic_sine
description: 'end-to-end: harmonic leader, sine wind; "quotes", back\slash, colon: and # hash'
duration: 2.5
dt: 0.01
output_dt: 0.2
settle_time: 1.0
seed: 7
plant:
  attitude_coupling: commanded
leader:
  type: harmonic
  offset: [0, 0, 3]
  x: [{amplitude: 2, angular_frequency: 0.5}]
  y: [{amplitude: 1, angular_frequency: 0.5, phase: 1.5707963267948966}, {amplitude: 0.2, angular_frequency: 2}]
  yaw: heading
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[3, 1, 3], [1, 1, 3]]
  initial_yaws: [0.1, -0.1]
wind:
  - {type: sine, amplitude: [1, -0.5, 0.5], angular_frequency: 1.0471975511965976, phase: 0.3}
