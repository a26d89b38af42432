# Benchmark scenario (bench/bench_closed_loop.cpp, BM_ScenarioFile): Scenario 1's vehicle,
# leader, formation and force wind with the real loop closed (actual coupling) on eq. 2, the
# ideal plant. physical_all.yaml is the same with every physical-plant feature on.
name: bench_ideal_actual
duration: 20.0
dt: 0.01
seed: 1
settle_time: 2.0
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
plant:
  attitude_coupling: actual
leader: {type: spiral, center: [0, 0, 5], radius: 5.0, period: 20.0, climb_rate: 0.5, phase: 0.0, yaw_offset: 1.5707963267948966}
formation:
  offsets: [[2, 0, 0], [0, 0, 2], [0, 0, -2]]
  initial_positions: [[3, 2, 4], [2, 1, 4], [0, 0, 4]]
wind:
  - {type: step, start: 5.0, amplitude: [1, 1.5, 0.5]}
  - {type: sine, amplitude: [0.4, -0.3, 0.3], angular_frequency: 1.0471975511965976, phase: 0.0}
controllers: [bsmc]
