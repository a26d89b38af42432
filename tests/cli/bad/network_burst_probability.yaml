# expect: 13:37 network.leader.burst.p_leave: expected a number in [0, 1], got -0.2
# The burst channel's probabilities are in [0, 1].
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  leader:
    burst: {p_enter: 0.01, p_leave: -0.2}
