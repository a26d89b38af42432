# expect: 12:32 network.neighbours.loss: expected a number in [0, 1], got 1.5
# A loss is a probability.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  neighbours: {rate: 20, loss: 1.5}
