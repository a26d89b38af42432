# expect: 11:46 formation.schedule[0].offsets: 3 offsets for 2 UAVs (formation.offsets); expected one per UAV
# A new formation with another number of UAVs.
name: bad
duration: 6.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 1], [-1, 0, 1]]
  schedule:
    - {start: 3.0, transition: 1.0, offsets: [[0, 1, 0], [0, -1, 0], [0, 0, 1]]}
