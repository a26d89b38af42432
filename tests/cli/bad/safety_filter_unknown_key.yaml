# expect: 9:12 unknown key 'safety.filter.margin'; expected one of: min_separation, obstacle_margin, max_acceleration, horizon, tie_break_angle, responsibility, type, alpha
# The margin to the boxes is obstacle_margin.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {margin: 0.2}
