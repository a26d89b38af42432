# Stability region of the paper's RBF-BSMC (rbf_bsmc) on the realistic plant
# (config/realistic/scenario1.yaml, with the saturation-aware inner loop every controller
# shares there): learning rate a x inner-loop rate x initial weights (the code's uniform
# [0, 1) and zero). 2 x 7 x 6 = 84 runs.
#   formation_sim batch config/batch/realistic_stability_rbf_bsmc.yaml
name: realistic_stability_rbf_bsmc
scenario: ../realistic/scenario1.yaml
seed: 1
scenario_seed: 1
controllers: [rbf_bsmc]
grid:
  gains.rbf.initial_weights: [uniform, zero]
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
  gains.rbf.a: [0.0125, 0.025, 0.05, 0.1, 0.2, 0.4]
