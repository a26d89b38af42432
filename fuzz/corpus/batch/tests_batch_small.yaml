# The batch tests' batch: a 2 x 2 x 2 grid (a number, a word, a vector) x 3 Monte Carlo draws
# = 24 runs of tiny_scenario.yaml with two controllers.
name: small
scenario: tiny_scenario.yaml
seed: 7
controllers: [rbf_bsmc, bsmc]
grid:
  gains.rbf.a: [0.1, 0.2]
  plant.attitude_coupling: [commanded, actual]
  leader.center: [[0, 0, 5], [1, 0, 5]]
monte_carlo:
  runs: 3
  draws:
    gains.rbf.eta: {uniform: [0.1, 0.3]}
  wind_scale: {normal: [1.0, 0.2]}
  initial_position_jitter: {uniform: 0.25}
