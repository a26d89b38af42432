# expect: 7:27 plant.rotors.configuration: unknown value 'h'
# An unknown rotor layout.
name: bad
duration: 3.0
dt: 0.01
plant:
  rotors: {configuration: h, thrust_coefficient: 1e-5, torque_coefficient: 1e-7, max_thrust: 5}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
