# expect: 12:29 faults[0].type: unknown value 'crash'
# The faults are link_down, lost and rotor.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 1, at: 1.0, type: crash}
