# expect: 9:42 safety.filter.horizon: expected a number > min_separation (0.6 m), got 0.6
# A horizon at the separation makes no constraint before the vehicles touch it.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {min_separation: 0.6, horizon: 0.6}
