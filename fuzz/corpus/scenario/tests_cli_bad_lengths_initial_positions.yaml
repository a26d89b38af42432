# expect: 9:22 formation.initial_positions: 1 positions for 2 offsets
# List lengths that disagree: 2 offsets, 1 initial position.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[0, 0, 0.5]]
