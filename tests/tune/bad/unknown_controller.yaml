# expect: 4:13: controller: unknown value 'pid'; expected one of: rbf_bsmc, bsmc, smc,
# Not a controller of this build.
scenario: ../offset_scenario.yaml
controller: pid
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
