# expect: 9:30 safety.filter.max_acceleration: expected a finite number, got '.inf'
# The acceleration box must be finite.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {max_acceleration: .inf}
