# expect: 9:29 safety.filter.obstacle_margin: expected a number > 0, got 0
# A zero margin to the boxes leaves nothing for the attitude loop's lag.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {obstacle_margin: 0}
