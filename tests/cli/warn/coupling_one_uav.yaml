# expect: 14:5 warning: formation.coupling: one UAV: it has no neighbours to keep its place from
# status: 0
# A lone UAV has no neighbours to keep its place from.
name: warn_coupling_one_uav
duration: 1.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 2]]
  coupling:
    gain: 0.5
