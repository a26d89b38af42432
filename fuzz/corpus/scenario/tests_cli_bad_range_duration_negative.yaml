# expect: 4:11 duration: expected a number > 0
# Out of range: a negative duration.
name: bad
duration: -1
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
