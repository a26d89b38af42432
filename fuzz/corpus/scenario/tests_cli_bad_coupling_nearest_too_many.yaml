# expect: 13:22 formation.coupling.graph.nearest: expected an integer from 1 to 2 (the number of UAVs - 1), got 3
# Three UAVs have at most 2 neighbours each.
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
    graph: {nearest: 3}
