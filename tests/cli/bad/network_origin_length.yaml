# expect: 12:32 network.leader.origin: expected a list of 3 numbers [x, y, z], got 2 values
# The ground station is a point [x, y, z].
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  leader: {range: 100, origin: [0, 0]}
