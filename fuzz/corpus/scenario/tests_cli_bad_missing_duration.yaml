# expect: 3:1 missing required key 'duration'
# Missing required top-level key (reported at the start of the mapping).
name: bad
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
