# expect: 7:3: parameters.gains.rbf_robust.bound: not a numeric key of rbf_bsmc_robus
# gains.rbf_robust.bound is a 3-vector (one bound per axis), not a searched number.
scenario: ../offset_scenario.yaml
controller: rbf_bsmc_robust
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.rbf_robust.bound: {min: 1, max: 10}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
