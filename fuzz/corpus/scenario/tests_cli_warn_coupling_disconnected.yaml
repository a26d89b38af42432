# expect: 15:12 warning: formation.coupling.graph: the graph is not connected: its parts keep their shapes apart
# status: 0
# UAV 3 is in no edge: the graph has two parts.
name: warn_coupling_disconnected
duration: 1.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
  coupling:
    gain: 0.5
    graph: {edges: [[1, 2]]}
