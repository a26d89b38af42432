# expect: 13:42 unknown key 'network.leader.burst.p_loss'
# The bad state's loss is `loss`.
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
    burst: {p_enter: 0.01, p_leave: 0.2, p_loss: 0.9}
