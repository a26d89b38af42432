# expect: 11:31: search.local: unknown value 'lbfgs'; expected one of: bobyqa, nelderme
# NLopt's local algorithms here: bobyqa, neldermead, sbplx (or none).
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo: {runs: 2, seed: 1}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: lbfgs, evaluations: 10}
