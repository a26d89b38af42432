# A base scenario for the batch tests: one series wind component of 100 N (series_wind.csv).
name: series_wind_base
duration: 2.0
settle_time: 0.5
dt: 0.01
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
leader: {type: hover, position: [0, 0, 5], yaw: 0}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 5]]
controllers: [bsmc]
wind:
  - {type: series, file: series_wind.csv, kind: force}
