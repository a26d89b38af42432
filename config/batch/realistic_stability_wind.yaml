# Wind scale x inner-loop rate on the realistic plant (config/realistic/scenario1.yaml) for the
# paper's controller, the robust one, the observer baseline and plain BSMC, every value at its
# default: the file's winds (the paper's Scenario 1 shapes x 0.15: up to about 2.3 N upward and
# 2.7 N sideways on a 0.78 kg vehicle at scale 1) multiplied by a factor drawn in U[0, 3] (at 3
# the upward force is about 6.9 N against a 7.65 N weight: outside the 45 deg tilt envelope from
# about scale 1.4 on), 24 draws per inner-loop rate; the heatmap bins the drawn scale.
# 7 x 24 = 168 runs.
#   formation_sim batch config/batch/realistic_stability_wind.yaml
name: realistic_stability_wind
scenario: ../realistic/scenario1.yaml
seed: 7
scenario_seed: 1
controllers: [rbf_bsmc, rbf_bsmc_robust, bsmc_dob, bsmc]
grid:
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
monte_carlo:
  runs: 24
  wind_scale: {uniform: [0.0, 3.0]}
