# expect: 13:29 formation.coupling.graph.edges[1]: the edge between UAVs 2 and 1 is listed twice (edges[0]; an edge goes both ways)
# An edge goes both ways: [2, 1] is [1, 2].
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
    graph: {edges: [[1, 2], [2, 1]]}
