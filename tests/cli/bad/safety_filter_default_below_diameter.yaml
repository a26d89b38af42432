# expect: 10:11 safety.filter.min_separation: the default 0.6 m is below 2 * vehicle.radius (0.8 m); give a min_separation of at least that
# With vehicle.radius 0.4 m the default min_separation (0.6 m) lets the spheres overlap.
name: bad
duration: 3.0
dt: 0.01
vehicle: {radius: 0.4}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {type: cbf}
