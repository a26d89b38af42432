# expect: 11:18: search.global: unknown value 'cobyla'; expected one of: crs2, isres, e
# NLopt's global algorithms here: crs2, isres, esch, direct (or none).
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 2}
search: {global: cobyla, local: bobyqa, evaluations: 10}
