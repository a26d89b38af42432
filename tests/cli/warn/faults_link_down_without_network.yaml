# expect: 14:29 warning: faults[0].type: a link_down fault with no network and no formation.coupling: the UAV's radio carries nothing to take down
# status: 0
# A radio taken down that carries nothing: no network, no coupling.
name: warn_faults_link_down_without_network
duration: 1.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 2, at: 0.5, type: link_down}
