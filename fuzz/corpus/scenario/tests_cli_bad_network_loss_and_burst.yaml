# expect: 14:12 network.leader: give loss (independent losses) or burst (a Gilbert-Elliott channel), not both
# Independent losses or a burst channel, not both.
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
    loss: 0.05
    burst: {p_enter: 0.01, p_leave: 0.2}
