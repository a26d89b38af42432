# expect: 10:5 unknown key 'gains.rbf.learning_rate'
# Unknown nested key (the RBF learning rate is called 'a').
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  rbf:
    learning_rate: 0.1
