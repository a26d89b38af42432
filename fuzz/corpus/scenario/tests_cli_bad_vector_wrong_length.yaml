# expect: 6:33 leader.position: expected a list of 3 numbers [x, y, z], got 2 values
# A 3-vector with 2 values.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [1, 2]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
