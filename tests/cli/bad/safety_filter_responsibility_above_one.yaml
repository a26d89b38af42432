# expect: 9:28 safety.filter.responsibility: expected a number in (0, 1], got 1.5
# A vehicle takes at most the whole of a pair's condition.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {responsibility: 1.5}
