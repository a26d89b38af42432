# expect: 6:33 vehicle.max_tilt: expected a number in (0, pi/2) rad
# A tilt limit beyond 90 degrees.
name: bad
duration: 3.0
dt: 0.01
vehicle: {mass: 0.68, max_tilt: 2.0}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
