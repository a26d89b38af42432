# expect: 9:19 safety.filter.alpha: expected a list of 2 numbers > 0 [alpha_1, alpha_2] (1/s)
# A second-order barrier takes two gains.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {alpha: [4.0]}
