# diverges: bsmc/1 smc/1 bsmc/2 smc/2
# A 300 N gust at t = 1 s against a 2 m divergence_limit: every controller and UAV diverges.
name: diverge_wind
duration: 3.0
dt: 0.01
output_dt: 0.05
settle_time: 0.5
divergence_limit: 2.0
controllers: [bsmc, smc]
plant: {attitude_coupling: commanded}
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
wind:
  - {type: step, start: 1.0, amplitude: [300, 0, 0]}
