# expect: 9:29 gains.position.c1: expected a number > 0
# Out of range: a negative gain.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  position: {lambda: 3, c1: -1}
