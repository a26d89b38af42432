# expect: 12:28 plant.downwash.rotor_radius: expected a number in (0, 10] m whose disk area 4 pi rotor_radius^2 is > 0, got 5e-324
# A rotor radius inside (0, 10] m whose disk area underflows to 0: named at the key, with its value.
name: bad
duration: 3.0
dt: 0.01
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
leader: {type: hover, position: [0, 0, 5], yaw: 0}
formation:
  offsets: [[0, 0, 1], [0, 0, 0]]
  initial_positions: [[0, 0, 6], [0, 0, 5]]
controllers: [bsmc]
plant:
  downwash: {rotor_radius: 5e-324}
