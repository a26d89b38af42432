# expect: 6:28: parameters.gains.position.c1: the scenario refuses -1: gains.position.
# c1 must be > 0: the range's low end is refused by the scenario's own rule.
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: -1, max: 2}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
