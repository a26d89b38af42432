# expect: 4:11 duration: the run would write about
# 1e8 steps of 0.01 s per run, 6 runs: about 24 GB of traces held in memory, then abort or the OOM killer.
name: tiny
duration: 1000000.0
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
