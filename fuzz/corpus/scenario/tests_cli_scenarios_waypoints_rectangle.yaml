# expect-rows: controllers=4 uavs=1 samples=200
# Waypoints leader (heading yaw), constant wind plus a rectangle pulse, 1 UAV; euler integrator.
name: waypoints_rectangle
duration: 2.0
dt: 0.01
settle_time: 1.0
integrator: euler
plant:
  attitude_coupling: commanded
leader:
  type: waypoints
  points: [[0, 0, 2], [2, 0, 2], [2, 2, 3]]
  speed: 1.5
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 1.5]]
wind:
  - {type: constant, amplitude: [0.5, 0, 0]}
  - {type: rectangle, start: 0.5, duration: 1.0, amplitude: [1, 2, 0.5]}
controllers: [rbf_bsmc, bsmc, smc, mpc]
