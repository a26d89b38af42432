# expect: 13:18 faults[1].at: expected a time in [0, duration) = [0, 3.0) s, got 3.0
# A fault at the end of the run does nothing: times are in [0, duration).
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 1, at: 1.0, type: lost}
  - {uav: 2, at: 3.0, type: link_down}
