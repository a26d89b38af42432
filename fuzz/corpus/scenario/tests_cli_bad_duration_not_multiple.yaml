# expect: 4:11 duration: expected a whole multiple of dt
# duration must be a whole number of steps.
name: bad
duration: 3.005
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
