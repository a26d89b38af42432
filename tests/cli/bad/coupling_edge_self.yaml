# expect: 13:29 formation.coupling.graph.edges[1]: an edge from UAV 2 to itself
# An edge joins two different UAVs.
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
    graph: {edges: [[1, 2], [2, 2]]}
