# expect: 12:15 formation.schedule[1].start: 3.5 s is before the previous transition ends (3.0 + 1.0 = 4.0 s)
# A change that starts while the previous transition is still under way.
name: bad
duration: 6.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
  schedule:
    - {start: 3.0, transition: 1.0, offsets: [[0, 1, 0], [0, -1, 0]]}
    - {start: 3.5, transition: 1.0, offsets: [[1, 0, 0], [-1, 0, 0]]}
