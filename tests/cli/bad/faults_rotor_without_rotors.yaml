# expect: 12:29 faults[0].type: a rotor fault needs plant.rotors (the rotors whose thrust it cuts); set plant.rotors
# A rotor fault cuts a rotor's thrust: the plant needs its rotors.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 1, at: 1.0, type: rotor, rotor: 2, efficiency: 0.6}
