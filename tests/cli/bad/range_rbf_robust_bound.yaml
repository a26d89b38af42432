# expect: 10:12 gains.rbf_robust.bound: expected 'auto', a number > 0 or [x, y, z] each > 0 (m/s^2)
# A bound that is not positive.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  rbf_robust:
    bound: [1, 0, 2]
