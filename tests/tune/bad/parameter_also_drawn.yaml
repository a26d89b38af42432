# expect: 12:5: monte_carlo.draws.gains.position.c1: also a searched parameter (parame
# A searched parameter cannot be drawn by the Monte Carlo too.
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo:
  runs: 2
  draws:
    gains.position.c1: {uniform: [1, 2]}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
