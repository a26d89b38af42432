# The baseline of rbf_bsmc_physical_scenario2.yaml: bsmc at its defaults, flown on the
# same held-out draws (one evaluation, the start: no search). docs/tuning.md has the result.
name: bsmc_physical_scenario2
scenario: ../physical/scenario2.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.5, max: 20, scale: log}
  gains.position.c2: {min: 0.5, max: 20, scale: log}
  gains.position.lambda: {min: 0.5, max: 10, scale: log}
  gains.position.gamma: {min: 0.5, max: 10, scale: log}
  gains.attitude.lambda: {min: 1, max: 50, scale: log}
  gains.attitude.c2: {min: 1, max: 50, scale: log}
objective: {metric: rmse_settled, statistic: mean, diverged: 10.0}
constraints: {saturated_fraction: 0.05}
monte_carlo:
  runs: 8
  seed: 1
  wind_scale: {uniform: [0.8, 1.2]}
  initial_position_jitter: {normal: 0.2}
validation: {runs: 100, seed: 2}
search: {global: none, local: none, evaluations: 1}
