# expect: 7:3: parameters.gains.rbf.a: not a numeric key of bsmc; expected one of: ga
# gains.rbf.a is rbf_bsmc's learning rate; bsmc has no network.
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.rbf.a: {min: 0.01, max: 1}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
