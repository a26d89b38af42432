# expect: 9:25 safety.filter.alpha[1]: expected a number > 0, got -1.0
# The barrier's class-K gains are positive.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {alpha: [4.0, -1.0]}
