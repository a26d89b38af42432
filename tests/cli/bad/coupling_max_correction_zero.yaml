# expect: 13:21 formation.coupling.max_correction: expected a number > 0 (.inf: none), got 0
# A clip of 0 is no correction; leave the gain at 0 for that.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
  coupling:
    gain: 0.5
    max_correction: 0
