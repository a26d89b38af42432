# expect: 8:12 vehicle.inertia: expected a list of 3 numbers
# Wrong type: a number where a 3-vector is expected.
name: bad
duration: 3.0
dt: 0.01
vehicle:
  mass: 1.0
  inertia: 5
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
