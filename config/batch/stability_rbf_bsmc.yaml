# Stability region of the paper's RBF-BSMC (rbf_bsmc) on the best plant this build has
# (config/robust/gusts.yaml: actual coupling, thrust limits, the saturation-aware inner loop):
# learning rate a x inner-loop rate (attitude substeps of the 10 ms step: 1 = 100 Hz ... 20 =
# 2 kHz) x initial weights (the code's uniform [0, 1) and zero). 7 x 6 x 2 = 84 runs.
#   formation_sim batch config/batch/stability_rbf_bsmc.yaml   -> results/stability_rbf_bsmc/
#   /usr/bin/python3 scripts/plot_stability.py results/stability_rbf_bsmc ...   (heatmaps)
name: stability_rbf_bsmc
scenario: ../robust/gusts.yaml
seed: 1
scenario_seed: 1
controllers: [rbf_bsmc]
grid:
  gains.rbf.initial_weights: [uniform, zero]
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
  gains.rbf.a: [0.0125, 0.025, 0.05, 0.1, 0.2, 0.4]
