# expect: 12:47 faults[0].efficiency: only with type: rotor (this fault is lost)
# rotor and efficiency belong to a rotor fault.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 1, at: 1.0, type: lost, efficiency: 0.5}
