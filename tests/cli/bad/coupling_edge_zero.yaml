# expect: 15:12 formation.coupling.graph.edges[0][0]: expected an integer from 1 to 3 (a UAV of formation.offsets), got 0
# UAVs are numbered from 1.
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
    graph:
      edges:
        - [0, 1]
