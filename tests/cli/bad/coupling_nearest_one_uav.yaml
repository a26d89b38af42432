# expect: 13:22 formation.coupling.graph.nearest: a formation of one UAV has no neighbours to be nearest
# A lone UAV has no nearest neighbour.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 2]]
  coupling:
    gain: 0.5
    graph: {nearest: 1}
