# expect: 6:29 plant.ground_crash_speed: has no effect without plant.ground: true
# A crash speed for a ground that is not there.
name: bad
duration: 6.0
dt: 0.01
plant: {ground_crash_speed: 2.0}
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
