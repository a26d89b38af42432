# Stability region of rbf_bsmc_robust on config/robust/gusts.yaml: estimator bandwidth (rad/s)
# x inner-loop rate (attitude substeps of the 10 ms step: 1 = 100 Hz ... 20 = 2 kHz). Every
# other value is the default (derived). The rule (estimator.hpp) picks min(w_att / 5, 0.1 / dt):
# 2 rad/s at 100 Hz, 4 at 200 Hz, 6 from 300 Hz up. 7 x 11 = 77 runs.
#   formation_sim batch config/batch/stability_rbf_bsmc_robust.yaml
name: stability_rbf_bsmc_robust
scenario: ../robust/gusts.yaml
seed: 1
scenario_seed: 1
controllers: [rbf_bsmc_robust]
grid:
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
  gains.rbf_robust.bandwidth: [0.25, 0.5, 1, 2, 4, 8, 16, 32, 64, 128, 256]
