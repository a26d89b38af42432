# expect: 9:29 safety.filter.tie_break_angle: expected a number in (-pi/4, pi/4) rad, got 1.0
# The tie-break rotates the pairwise rows by less than pi/4.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {tie_break_angle: 1.0}
