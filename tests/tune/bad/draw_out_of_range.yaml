# expect: 13:29: monte_carlo.draws.gains.position.epsilon: run 2 draws -0.0259300606872
# The mean is valid, but with this stddev some run draws a negative gain (checked before any flight).
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo:
  runs: 4
  seed: 3
  draws:
    gains.position.epsilon: {normal: [0.05, 0.2]}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
