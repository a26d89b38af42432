# A scenario the figures were not designed on: five UAVs in a pentagon on a waypoint path,
# a sine wind plus a half-wavelength gust, two controllers. Used by the plot_results_unseen test.
name: five_uavs
description: "plot test: 5 UAVs, waypoints, sine + 1-cosine wind, rbf_bsmc and smc"
duration: 12.0
dt: 0.01
output_dt: 0.05
vehicle: {mass: 1.0, inertia: [0.01, 0.01, 0.02]}
plant: {attitude_coupling: commanded}
leader:
  type: waypoints
  points: [[0, 0, 3], [6, 0, 3], [6, 6, 5]]
  speed: 1.5
formation:
  offsets: [[2, 0, 0], [0.618, 1.902, 0], [-1.618, 1.176, 0], [-1.618, -1.176, 0], [0.618, -1.902, 0]]
  initial_positions: [[2.5, 0, 2], [0.5, 2.5, 2], [-2, 1, 2], [-2, -1.5, 2], [1, -2.5, 2]]
wind:
  - {type: sine, amplitude: [1.5, -1.0, 0.5], angular_frequency: 0.8}
  - {type: one_minus_cosine, start: 4.0, duration: 3.0, amplitude: [2, 1, 0.5], wavelength: half}
controllers: [rbf_bsmc, smc]
