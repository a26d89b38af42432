# expect: 5:5 dt: expected a number > 0
# Out of range: dt = 0.
name: bad
duration: 3.0
dt: 0
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
