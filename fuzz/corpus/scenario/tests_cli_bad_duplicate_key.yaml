# expect: 6:1 duplicate key 'dt'
# The same key twice in one mapping.
name: bad
duration: 3.0
dt: 0.01
dt: 0.02
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
