# expect: 12:27 unknown key 'network.neighbours.origin'
# The neighbours' range is between the two UAVs: no origin.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  neighbours: {range: 10, origin: [0, 0, 0]}
