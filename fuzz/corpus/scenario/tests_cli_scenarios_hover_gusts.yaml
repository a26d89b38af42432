# expect-rows: controllers=3 uavs=2 samples=40
# Hover leader, one-minus-cosine gusts (full and half wavelength), the simulated attitude
# (actual coupling), 2 attitude substeps, generous thrust limits; the baselines only.
name: hover_gusts
duration: 4.0
dt: 0.01
attitude_substeps: 2
output_dt: 0.1
settle_time: 2.0
divergence_limit: 50
plant:
  attitude_coupling: actual
  thrust_limits: [0, 40]
vehicle: {mass: 0.68, gravity: 9.81, inertia: [0.007, 0.007, 0.012], arm_length: 0.17}
leader:
  type: hover
  position: [0, 0, 2]
  yaw: 0.5
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1.5, 0, 1.8], [-1, 0.5, 2.2]]
wind:
  - {type: one_minus_cosine, start: 0.5, duration: 1.0, amplitude: [1, 0.5, 0.5], wavelength: full}
  - {type: one_minus_cosine, start: 2.0, duration: 1.0, amplitude: [-0.5, 1, 0], wavelength: half}
controllers: [bsmc, smc, mpc]
gains:
  smc: {lambda: 2, k_p: 5, k_s: 2, epsilon: 0.05}
  rbf: {neurons: 20, initial_weights: zero}
