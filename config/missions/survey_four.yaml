# A second mission, to show that nothing assumes three UAVs or two formations: four UAVs take
# off from the ground in a line abreast, fly a 14 m x 10 m survey rectangle with the leader
# facing its direction of travel (yaw: heading, in-place turns at the corners at 0.8 rad/s),
# change formation three times (line -> square -> diamond -> column), and land.
#
# Leader waypoints at 1.5 m/s peak, rest to rest; times from the minimum-jerk legs
# (1.875 x length / speed) and turns (1.875 x angle / turn_rate):
#   0     - 3.75 s   take-off to 3 m (the UAVs start on their references, on the ground)
#   3.75  - 21.25 s  east 14 m; line -> square from 6 s over 6 s
#   21.25 - 24.93 s  turn left 90 deg (the square turns with the leader)
#   24.93 - 37.43 s  north 10 m; square -> diamond from 27 s over 6 s
#   37.43 - 41.11 s  turn; 41.11 - 58.61 s west 14 m; diamond -> column from 44 s over 6 s
#   58.61 - 62.29 s  turn; 62.29 - 74.79 s south 10 m; 74.79 - 78.54 s landing; rest to 82 s
# Every transition keeps at least 1.6 m between any two references (straight blends of
# offsets chosen so that no two UAVs swap sides).
#
# Plant: as config/missions/bridge_inspection.yaml (paper eq. 2 with the simulated attitude,
# 500 Hz inner loop, thrust limited to twice the weight, the ground on, light force wind).
name: survey_four
description: "Four UAVs: take-off, line -> square -> diamond -> column around a survey rectangle (heading yaw), landing; paper plant with the simulated attitude, 500 Hz inner loop, thrust limits, light force wind."
duration: 82.0
dt: 0.01
attitude_substeps: 5
output_dt: 0.05
settle_time: 4.0
plant:
  attitude_coupling: actual
  thrust_limits: [0.0, 13.34]
  ground: true
  ground_crash_speed: 1.0
leader:
  type: waypoints
  speed: 1.5
  yaw: heading
  turn_rate: 0.8
  points: [[0, 0, 0], [0, 0, 3], [14, 0, 3], [14, 10, 3], [0, 10, 3], [0, 0, 3], [0, 0, 0]]
formation:
  name: line
  offsets: [[0, -3, 0], [0, -1, 0], [0, 1, 0], [0, 3, 0]]
  initial_positions: [[0, -3, 0], [0, -1, 0], [0, 1, 0], [0, 3, 0]]
  schedule:
    - name: square
      start: 6.0
      transition: 6.0
      offsets: [[-1.5, -1.5, 0], [1.5, -1.5, 0], [1.5, 1.5, 0], [-1.5, 1.5, 0]]
    - name: diamond
      start: 27.0
      transition: 6.0
      offsets: [[-2, 0, 0], [0, -2, 0], [2, 0, 0], [0, 2, 0]]
    - name: column
      start: 44.0
      transition: 6.0
      offsets: [[-4.5, 0, 0], [-1.5, 0, 0], [4.5, 0, 0], [1.5, 0, 0]]
safety: {min_separation: 1.0}
wind:
  - {type: constant, amplitude: [0.2, -0.3, 0.0]}
  - {type: sine, amplitude: [0.3, 0.3, 0.1], angular_frequency: 0.4}
  - {type: one_minus_cosine, start: 30.0, duration: 5.0, amplitude: [1.0, 0.8, 0.2]}
