# diverges: bsmc/2 smc/2
# reason: crashed into the ground at
# plant.ground: UAV 2's reference is 5 m below the ground: it flies into it much faster than
# plant.ground_crash_speed, a crash reported as a divergence. UAV 1 stays up.
name: diverge_ground
duration: 3.0
dt: 0.01
output_dt: 0.05
settle_time: 0.5
controllers: [bsmc, smc]
plant: {attitude_coupling: commanded, ground: true}
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[1, 0, 0], [-1, 0, -7]]
  initial_positions: [[1, 0, 2], [-1, 0, 2]]
