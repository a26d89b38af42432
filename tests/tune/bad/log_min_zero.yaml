# expect: 6:28: parameters.gains.position.c1: a log scale needs min > 0, got 0
# A log scale cannot reach 0.
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0, max: 2, scale: log}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
