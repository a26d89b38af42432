# expect: 5:5 dt: expected a finite number
# Non-finite number.
name: bad
duration: 3.0
dt: .nan
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
