# expect: 6:78 vehicle.arm_length: expected a number > 0 whose 2 arm_length^2 (the mixer divides by it) is > 0 and finite, got 5e-324
# An arm of 5e-324 m: 2 l^2 underflows to 0 and the rotors' mixer divides by it.
name: bad
duration: 3.0
dt: 0.01
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 5e-324}
plant:
  rotors: {configuration: plus, thrust_coefficient: 8.54858e-06, torque_coefficient: 1.3677728e-07, max_speed: 838.0}
leader: {type: hover, position: [0, 0, 5], yaw: 0}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 5]]
controllers: [bsmc]
