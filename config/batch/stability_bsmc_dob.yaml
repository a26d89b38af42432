# Stability region of bsmc_dob (BSMC with the extended-state observer) on
# config/robust/gusts.yaml: observer bandwidth (rad/s) x inner-loop rate, as
# stability_rbf_bsmc_robust.yaml. 7 x 11 = 77 runs.
#   formation_sim batch config/batch/stability_bsmc_dob.yaml
name: stability_bsmc_dob
scenario: ../robust/gusts.yaml
seed: 1
scenario_seed: 1
controllers: [bsmc_dob]
grid:
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
  gains.dob.bandwidth: [0.25, 0.5, 1, 2, 4, 8, 16, 32, 64, 128, 256]
