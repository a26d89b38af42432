# expect: 10:11 gains.rbf.beta: expected a number in [0, 1)
# Out of range: momentum of 1.5.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  rbf:
    beta: 1.5
