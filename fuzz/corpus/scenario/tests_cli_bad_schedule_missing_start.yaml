# expect: 11:7 missing required key 'formation.schedule[0].start'
# Every change needs its start time.
name: bad
duration: 6.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
  schedule:
    - {transition: 1.0, offsets: [[0, 1, 0], [0, -1, 0]]}
