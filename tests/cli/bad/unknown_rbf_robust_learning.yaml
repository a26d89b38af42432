# expect: 10:15 gains.rbf_robust.learning: unknown value
# Unknown learning signal.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  rbf_robust:
    learning: gradient
