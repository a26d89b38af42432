# expect: 10:29: validation.seed: equal to monte_carlo.seed (1): the validation's draws
# The held-out draws would be the search's own.
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 1}
search: {global: crs2, local: bobyqa, evaluations: 10}
