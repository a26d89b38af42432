# expect: 6:17 vehicle.mass: expected a finite number
# Non-finite number in a nested mapping.
name: bad
duration: 3.0
dt: 0.01
vehicle: {mass: .inf}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
