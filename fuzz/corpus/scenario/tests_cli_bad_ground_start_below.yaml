# expect: 10:22 formation.initial_positions: a start below the ground (z = -0.5 m)
# With the ground on, a UAV cannot start under it.
name: bad
duration: 6.0
dt: 0.01
plant: {ground: true}
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 0], [-1, 0, -0.5]]
