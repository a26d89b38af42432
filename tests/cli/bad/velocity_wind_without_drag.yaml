# expect: 10:5 wind[0]: an air-velocity component (kind: velocity) acts only through drag
# An air-velocity wind on a vehicle without drag: it would do nothing.
name: bad
duration: 3.0
dt: 0.01
plant: {attitude_coupling: actual}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
wind:
  - {type: constant, kind: velocity, amplitude: [3, 0, 0]}
