# The interruption test's batch: 200 runs of 20 s (the grid sets the duration), long enough
# to be stopped part way on one thread.
name: slow
scenario: tiny_scenario.yaml
seed: 11
controllers: [rbf_bsmc, bsmc]
grid:
  duration: [20.0]
monte_carlo:
  runs: 200
  wind_scale: {uniform: [0.5, 1.5]}
  initial_position_jitter: {normal: 0.3}
