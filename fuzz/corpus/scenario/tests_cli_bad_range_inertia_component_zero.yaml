# expect: 7:12 vehicle.inertia: expected 3 numbers > 0
# Out of range: one inertia component is 0 (reported at the list).
name: bad
duration: 3.0
dt: 0.01
vehicle:
  inertia: [0.01, 0, 0.02]
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
