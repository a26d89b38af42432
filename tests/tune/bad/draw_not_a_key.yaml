# expect: 12:5: monte_carlo.draws.gains.position.c9: not a key of the scenario: unknow
# A Monte Carlo draw of a key the scenario does not have (the batch loader's check, reported here).
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo:
  runs: 2
  draws:
    gains.position.c9: {uniform: [1, 2]}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
