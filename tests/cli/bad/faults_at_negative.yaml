# expect: 12:18 faults[0].at: expected a time in [0, duration) = [0, 3.0) s, got -1
# Times are from the start of the run.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 1, at: -1, type: lost}
