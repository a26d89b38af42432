# expect: 7:9 vehicle.mass: expected a number > 0
# Out of range: zero mass.
name: bad
duration: 3.0
dt: 0.01
vehicle:
  mass: 0
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
