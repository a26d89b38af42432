# expect-rows: controllers=4 uavs=3 samples=80
# Take-off from the ground (plant.ground) and two formation changes (formation.schedule):
# line -> triangle -> column, every controller, 3 UAVs; output every 5th step.
name: schedule_takeoff
duration: 4.0
dt: 0.01
output_dt: 0.05
settle_time: 1.0
plant: {attitude_coupling: commanded, ground: true, ground_crash_speed: 2.0}
leader: {type: hover, position: [0, 0, 1.5]}
formation:
  name: line
  offsets: [[-1.5, 0, 0], [0, 0, 0], [1.5, 0, 0]]
  initial_positions: [[-1.5, 0, 0], [0, 0, 0], [1.5, 0, 0]]
  schedule:
    - {name: triangle, start: 1.5, transition: 1.0, offsets: [[-1, -1, 0], [0, 1, 0], [1, -1, 0]]}
    - {name: column, start: 2.8, transition: 0.8, offsets: [[0, 0, -1], [0, 0, 0], [0, 0, 1]]}
safety: {min_separation: 0.5}
