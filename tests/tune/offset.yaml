# A tune whose answer is known: BSMC against a constant 2 m/s^2 wind settles at
# e = (2 - c1) / (c2 (2 + 3)) while c1 < 2, least at the largest c1 and c2 of the ranges:
# c1 = 1.5, c2 = 3, e = 0.5 / 15 = 0.0333 m.
name: tune_offset
scenario: offset_scenario.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 1.5}
  gains.position.c2: {min: 0.5, max: 3.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
monte_carlo:
  runs: 3
  seed: 1
  initial_position_jitter: {normal: 0.05}
validation: {runs: 4, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 40}
