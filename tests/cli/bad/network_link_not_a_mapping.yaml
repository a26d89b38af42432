# expect: 12:11 network.leader: expected a mapping of {rate, latency, jitter, loss, range, origin, burst}
# A link is a mapping of its keys.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  leader: 50
