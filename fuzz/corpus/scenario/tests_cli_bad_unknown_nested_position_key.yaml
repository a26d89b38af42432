# expect: 9:14 unknown key 'gains.position.lamda' (did you mean 'lambda'?)
# Unknown nested key, close to a known one.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  position: {lamda: 3, gamma: 2}
