# expect: 10:17 formation.initial_yaws: 3 yaws for 2 offsets
# List lengths that disagree: 2 UAVs, 3 initial yaws.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 0.5], [-1, 0, 0.5]]
  initial_yaws: [0, 0, 0]
