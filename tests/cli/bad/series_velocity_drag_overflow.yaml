# expect: 14:5 wind[0].scale: expected a scale whose air velocity (scale x the largest sample) times plant.drag is a finite force, got 1.0
# A kind: velocity series of 1e308 m/s (finite) through plant.drag 2 N s/m: an infinite force.
name: bad
duration: 3.0
dt: 0.01
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
plant: {drag: [2, 2, 2]}
leader: {type: hover, position: [0, 0, 5], yaw: 0}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 5]]
controllers: [bsmc]
wind:
  - {type: series, file: series/velocity_1e308.csv, kind: velocity}
