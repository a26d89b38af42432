# expect-rows: controllers=2 uavs=3 samples=60
# RBF-BSMC with the weights updated at every solver stage (gains.rbf.update: per_stage), beside BSMC.
name: rbf_per_stage
description: "end-to-end: spiral leader, step wind, RBF weights updated per solver stage"
duration: 3.0
dt: 0.01
output_dt: 0.05
settle_time: 1.0
plant:
  attitude_coupling: commanded
leader:
  type: spiral
  center: [0, 0, 5]
  radius: 5.0
  period: 20.0
  climb_rate: 0.5
  yaw_offset: 1.5707963267948966
formation:
  offsets: [[2, 0, 0], [0, 0, 2], [0, 0, -2]]
  initial_positions: [[7, 0.5, 4.5], [5, 0, 7], [5, 0, 3]]
wind:
  - {type: step, start: 1.0, amplitude: [2, 3, 1]}
  - {type: step, start: 2.0, amplitude: [-1, 1, -1]}
controllers: [rbf_bsmc, bsmc]
gains:
  rbf: {update: per_stage}
