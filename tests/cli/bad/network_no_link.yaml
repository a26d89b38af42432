# expect: 12:3 network: expected a leader link, a neighbours link or both (network.leader, network.neighbours)
# A network has a leader link, a neighbours link or both.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  prediction: hold
