# The paper's RBF-BSMC, its algorithm unchanged, retuned for the real loop: Scenario 2 with the
# attitude loop really closed (config/physical/scenario2.yaml), where the published gains
# diverge. The objective is the mean (a diverged UAV counts as 10 m), which still ranks
# settings of which some runs diverge. Searched: the position loop's four gains, the RBF network's learning rate and
# leakage, and the attitude loop's four gains. docs/tuning.md has the result.
name: rbf_bsmc_physical_scenario2
scenario: ../physical/scenario2.yaml
controller: rbf_bsmc
parameters:
  gains.position.c1: {min: 0.05, max: 20, scale: log}
  gains.position.c2: {min: 0.1, max: 20, scale: log}
  gains.position.lambda: {min: 0.1, max: 10, scale: log}
  gains.position.gamma: {min: 0.1, max: 10, scale: log}
  gains.rbf.a: {min: 1.0e-4, max: 1.0, scale: log}
  gains.rbf.eta: {min: 0.0, max: 1.0}
  gains.attitude.lambda: {min: 0.2, max: 100, scale: log}
  gains.attitude.gamma: {min: 0.2, max: 100, scale: log}
  gains.attitude.c1: {min: 0.05, max: 50, scale: log}
  gains.attitude.c2: {min: 1, max: 100, scale: log}
objective: {metric: rmse_settled, statistic: mean, diverged: 10.0}
constraints: {saturated_fraction: 0.05}
monte_carlo:
  runs: 8
  seed: 1
  wind_scale: {uniform: [0.8, 1.2]}
  initial_position_jitter: {normal: 0.2}
validation: {runs: 100, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 600}
