# expect: 7:9 leader.type: unknown value 'hoover' (did you mean 'hover'?)
# Unknown leader type.
name: bad
duration: 3.0
dt: 0.01
leader:
  type: hoover
  position: [0, 0, 1]
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
