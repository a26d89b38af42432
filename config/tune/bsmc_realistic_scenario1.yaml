# bsmc retuned for the realistic plant (config/realistic/scenario1.yaml: rigid-body attitude,
# rotors, drag, sensors, a 15 % heavier vehicle than its model, 45 deg tilt limit) over the
# draws of config/batch/realistic_mc_scenario1.yaml. Searched: the position loop's five gains.
# docs/tuning.md has the result.
name: bsmc_realistic_scenario1
scenario: ../realistic/scenario1.yaml
controller: bsmc
parameters:
  gains.position.c1: {min: 0.2, max: 20, scale: log}
  gains.position.c2: {min: 0.2, max: 20, scale: log}
  gains.position.lambda: {min: 0.3, max: 10, scale: log}
  gains.position.gamma: {min: 0.3, max: 10, scale: log}
  gains.position.epsilon: {min: 0.005, max: 1.0, scale: log}
objective: {metric: rmse_settled, statistic: p95, diverged: 10.0}
constraints: {saturated_fraction: 0.05}
monte_carlo:
  runs: 8
  seed: 1
  draws:
    plant.mass: {uniform: [0.58, 0.88]}
  wind_scale: {uniform: [0.5, 1.25]}
  initial_position_jitter: {normal: 0.3}
validation: {runs: 100, seed: 2}
search: {global: crs2, local: bobyqa, evaluations: 200}
