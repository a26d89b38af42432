# expect: 8:11 leader.points: expected at least 2 waypoints, got 1
# A waypoint path needs at least 2 points.
name: bad
duration: 3.0
dt: 0.01
leader:
  type: waypoints
  points: [[0, 0, 1]]
  speed: 1.0
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
