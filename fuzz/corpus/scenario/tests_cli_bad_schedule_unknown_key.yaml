# expect: 11:54 unknown key 'formation.schedule[0].duration'; expected one of: start, offsets, transition, name
# A misspelt key in a schedule entry.
name: bad
duration: 6.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
  schedule:
    - {start: 3.0, offsets: [[0, 1, 0], [0, -1, 0]], duration: 1.0}
