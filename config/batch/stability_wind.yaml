# Wind scale x inner-loop rate on config/robust/gusts.yaml for the paper's controller, the
# robust one, the observer baseline and plain BSMC, every value at its default: the gusts'
# amplitudes (1.5 N peak horizontal on a 0.68 kg vehicle at scale 1) multiplied by a factor
# drawn in U[0, 4] (at 4 the peak horizontal gust is 6.4 N, about the weight), 24 draws per inner-loop
# rate; the heatmap bins the drawn scale. 7 x 24 = 168 runs.
#   formation_sim batch config/batch/stability_wind.yaml
name: stability_wind
scenario: ../robust/gusts.yaml
seed: 7
scenario_seed: 1
controllers: [rbf_bsmc, rbf_bsmc_robust, bsmc_dob, bsmc]
grid:
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
monte_carlo:
  runs: 24
  wind_scale: {uniform: [0.0, 4.0]}
