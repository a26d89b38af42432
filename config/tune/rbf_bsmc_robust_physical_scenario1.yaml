# rbf_bsmc_robust on Scenario 1 with the attitude loop really closed (config/physical/scenario1.yaml),
# tuned as rbf_bsmc_physical_scenario1.yaml tunes rbf_bsmc: the same ranges of the position and
# attitude loops' gains, plus the robust network's bandwidth; the same objective, draws and
# held-out draws. validation.csv's start column is the controller at its defaults.
# docs/tuning.md has the result.
name: rbf_bsmc_robust_physical_scenario1
scenario: ../physical/scenario1.yaml
controller: rbf_bsmc_robust
parameters:
  gains.position.c1: {min: 0.05, max: 20, scale: log}
  gains.position.c2: {min: 0.1, max: 20, scale: log}
  gains.position.lambda: {min: 0.1, max: 10, scale: log}
  gains.position.gamma: {min: 0.1, max: 10, scale: log}
  gains.rbf_robust.bandwidth: {min: 0.5, max: 30, scale: log}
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
