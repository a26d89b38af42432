# expect: 14:11 faults[2].uav: UAV 2 is lost twice (faults[0] loses it already)
# A UAV is lost once.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 2, at: 1.0, type: lost}
  - {uav: 1, at: 1.5, type: link_down}
  - {uav: 2, at: 2.0, type: lost}
