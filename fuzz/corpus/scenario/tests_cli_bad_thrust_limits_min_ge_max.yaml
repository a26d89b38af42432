# expect: 7:18 plant.thrust_limits: expected min < max
# Thrust limits the wrong way round.
name: bad
duration: 3.0
dt: 0.01
plant:
  thrust_limits: [20, 5]
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
