# expect: 7:3: parameters.gains.rbf.neurons: not a numeric key of rbf_bsmc; expected
# gains.rbf.neurons is an integer (the network's size), not a searched number.
scenario: ../offset_scenario.yaml
controller: rbf_bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.rbf.neurons: {min: 10, max: 60}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
