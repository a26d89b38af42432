# Stability region of rbf_bsmc_robust on the realistic plant (config/realistic/scenario1.yaml:
# rigid body, RotorS rotors with a 12.5 ms lag, drag, 10 ms old noisy sensors, 15 % heavier
# vehicle, 45 deg tilt limit, the saturation-aware inner loop): estimator bandwidth (rad/s) x
# inner-loop rate (attitude substeps of the 10 ms step: 1 = 100 Hz ... 20 = 2 kHz). Every other
# value is the default (derived: the inner loop's w_att = min(30, 0.1/h, 0.35/(lag + h/2)), the
# estimator's min(w_att/5, 0.1/dt) = 2.0-3.0 rad/s here). 7 x 11 = 77 runs.
#   formation_sim batch config/batch/realistic_stability_rbf_bsmc_robust.yaml
name: realistic_stability_rbf_bsmc_robust
scenario: ../realistic/scenario1.yaml
seed: 1
scenario_seed: 1
controllers: [rbf_bsmc_robust]
grid:
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
  gains.rbf_robust.bandwidth: [0.25, 0.5, 1, 2, 4, 8, 16, 32, 64, 128, 256]
