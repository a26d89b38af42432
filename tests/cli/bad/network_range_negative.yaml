# expect: 12:23 network.neighbours.range: expected a number > 0 (.inf: none), got -5
# A range is > 0 (.inf: none).
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  neighbours: {range: -5}
