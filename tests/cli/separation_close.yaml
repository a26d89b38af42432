# Two UAVs held 0.4 m apart with safety.min_separation 0.5 m: one warning per controller at t = 0
# (used by the separation case of cli_tests.sh).
name: separation_close
duration: 1.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc, smc]
plant: {attitude_coupling: commanded}
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[0.2, 0, 0], [-0.2, 0, 0]]
  initial_positions: [[0.2, 0, 2], [-0.2, 0, 2]]
safety: {min_separation: 0.5}
