# expect: 12:14 unknown key 'faults[0].time'
# A fault's time is `at`.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 1, time: 1.0, type: lost}
