# expect: 14:5 missing required key 'faults[0].rotor'
# A rotor fault names its rotor.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
plant:
  rotors: {configuration: plus, thrust_coefficient: 8.54858e-06, torque_coefficient: 1.3677728e-07, max_speed: 838.0}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
faults:
  - {uav: 1, at: 1.0, type: rotor, efficiency: 0.6}
