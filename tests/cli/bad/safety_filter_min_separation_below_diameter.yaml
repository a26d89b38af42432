# expect: 9:28 safety.filter.min_separation: expected a number >= 2 * vehicle.radius (0.54 m), got 0.4
# Two vehicle spheres of radius 0.27 m (arm_length + 0.1) overlap at 0.4 m between centres.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {min_separation: 0.4}
