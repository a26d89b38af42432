# expect: 13:21 formation.coupling.graph.edges[0]: expected an edge [i, j] of two UAVs (from 1)
# An edge is [i, j].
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
    graph: {edges: [[1, 2, 3]]}
