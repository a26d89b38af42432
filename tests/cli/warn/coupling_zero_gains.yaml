# expect: 14:5 warning: formation.coupling: gain and velocity_gain are both 0: the coupling corrects nothing
# status: 0
# A coupling whose gains are both 0 corrects nothing.
name: warn_coupling_zero_gains
duration: 1.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
  coupling:
    graph: ring
