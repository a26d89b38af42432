# expect: 13:29 formation.coupling.graph.by: unknown value 'distance'
# The nearest are measured on the offsets or the positions.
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
    graph: {nearest: 1, by: distance}
