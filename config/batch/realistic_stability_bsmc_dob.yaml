# Stability region of bsmc_dob (BSMC with the extended-state observer) on the realistic plant
# (config/realistic/scenario1.yaml): observer bandwidth (rad/s) x inner-loop rate, as
# realistic_stability_rbf_bsmc_robust.yaml. 7 x 11 = 77 runs.
#   formation_sim batch config/batch/realistic_stability_bsmc_dob.yaml
name: realistic_stability_bsmc_dob
scenario: ../realistic/scenario1.yaml
seed: 1
scenario_seed: 1
controllers: [bsmc_dob]
grid:
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
  gains.dob.bandwidth: [0.25, 0.5, 1, 2, 4, 8, 16, 32, 64, 128, 256]
