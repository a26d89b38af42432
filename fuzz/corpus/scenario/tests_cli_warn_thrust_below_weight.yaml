# expect: 9:18 warning: plant.thrust_limits: the maximum thrust 5.0 N is below the vehicle's weight
# status: 0
# Valid but questionable: the thrust cannot exceed 5 N, the weight is 6.67 N.
name: warn_thrust
duration: 3.0
dt: 0.01
controllers: [bsmc]
plant:
  thrust_limits: [0, 5]
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 1]]}
