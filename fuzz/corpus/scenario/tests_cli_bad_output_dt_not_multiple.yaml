# expect: 6:12 output_dt: expected a whole multiple of dt
# output_dt must be a whole multiple of dt.
name: bad
duration: 3.0
dt: 0.01
output_dt: 0.015
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
