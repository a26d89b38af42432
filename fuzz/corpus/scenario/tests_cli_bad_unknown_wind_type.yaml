# expect: 10:12 wind[1].type: unknown value 'stepp' (did you mean 'step'?)
# Unknown wind type, close to a known one.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
wind:
  - {type: constant, amplitude: [1, 0, 0]}
  - {type: stepp, start: 1.0, amplitude: [1, 2, 3]}
