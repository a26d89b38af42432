# expect: 10:26 safety.min_separation: expected a number > 0, got -1
# A separation threshold must be a distance.
name: bad
duration: 6.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
safety: {min_separation: -1}
