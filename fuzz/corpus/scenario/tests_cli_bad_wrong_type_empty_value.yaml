# expect: 7:3 vehicle.mass: expected a number
# Wrong type: an empty value ('mass:' and nothing); reported at the key, not at the next line.
name: bad
duration: 3.0
dt: 0.01
vehicle:
  mass:
  gravity: 9.81
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
