# expect: 10:16 gains.rbf_robust.bandwidth: expected a number > 0 or 'auto'
# A negative estimator bandwidth.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  rbf_robust:
    bandwidth: -3
