# expect: 10:5 unknown key 'gains.rbf_robust.learning_rate'
# Unknown key in the robust RBF block (its rate is a bandwidth).
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  rbf_robust:
    learning_rate: 0.1
