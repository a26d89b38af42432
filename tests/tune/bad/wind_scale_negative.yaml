# expect: 11:15: monte_carlo.wind_scale.uniform: expected scales >= 0 (the wind's ampli
# A wind scale multiplies amplitudes: it cannot be negative (the batch loader's check).
scenario: ../offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo:
  runs: 2
  wind_scale: {uniform: [-1, 1]}
validation: {runs: 2, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 10}
