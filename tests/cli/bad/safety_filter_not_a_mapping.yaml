# expect: 9:11 safety.filter: expected a mapping
# The filter's keys form a mapping.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: cbf
