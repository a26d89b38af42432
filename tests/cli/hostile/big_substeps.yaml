# expect: 24:20 attitude_substeps: expected an integer from 1 to 10000, got 2147483648
# 2^31 substeps was cast to int: a negative count.
name: tiny
duration: 2.0
dt: 0.01
seed: 1
settle_time: 0.5
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
plant: {attitude_coupling: commanded}
leader:
  type: spiral
  center: [0, 0, 5]
  radius: 5.0
  period: 20.0
  climb_rate: 0.5
  yaw_offset: 1.5707963267948966
formation:
  offsets: [[2, 0, 0], [0, 0, 2]]
  initial_positions: [[3, 2, 4], [2, 1, 4]]
wind:
  - {type: step, start: 0.5, amplitude: [2, 3, 1]}
  - {type: sine, amplitude: [1, -1, 1], angular_frequency: 3.0}
controllers: [rbf_bsmc, bsmc, smc]
attitude_substeps: 2147483648
