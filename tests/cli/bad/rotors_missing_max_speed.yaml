# expect: 7:11 missing required key 'plant.rotors.max_speed'
# Rotors without a limit.
name: bad
duration: 3.0
dt: 0.01
plant:
  rotors: {configuration: x, thrust_coefficient: 1e-5, torque_coefficient: 1e-7}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
