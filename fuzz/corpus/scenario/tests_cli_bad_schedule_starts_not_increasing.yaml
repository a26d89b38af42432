# expect: 12:15 formation.schedule[1].start: 2.0 s is not after the previous start (3.0 s)
# Schedule starts that go backwards.
name: bad
duration: 6.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
  schedule:
    - {start: 3.0, transition: 1.0, offsets: [[0, 1, 0], [0, -1, 0]]}
    - {start: 2.0, transition: 1.0, offsets: [[1, 0, 0], [-1, 0, 0]]}
