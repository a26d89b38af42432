# expect: 14:15 warning: network.neighbours: one UAV: it has no neighbours to hear
# status: 0
# A lone UAV hears no neighbours.
name: warn_network_neighbours_one_uav
duration: 1.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 2]]
network:
  neighbours: {rate: 20}
