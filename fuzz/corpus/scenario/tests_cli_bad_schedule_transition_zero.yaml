# expect: 11:32 formation.schedule[0].transition: expected a number > 0, got 0
# A jump (no transition) would make the reference velocity infinite.
name: bad
duration: 6.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
  schedule:
    - {start: 3.0, transition: 0, offsets: [[0, 1, 0], [0, -1, 0]]}
