# A base scenario for the batch tests: a solid pillar beside a column of three UAVs.
name: solid_base
duration: 2.0
settle_time: 0.5
dt: 0.01
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
leader: {type: hover, position: [0, 0, 5], yaw: 0}
formation:
  offsets: [[0, 0, 1], [0, 0, 0], [0, 0, -1]]
  initial_positions: [[0, 0, 6], [0, 0, 5], [0, 0, 4]]
controllers: [bsmc]
scene:
  solid: true
  boxes:
    - {name: pillar, min: [3, -1, 0], max: [4, 1, 10]}
