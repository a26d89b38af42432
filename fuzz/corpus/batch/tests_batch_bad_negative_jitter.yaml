# expect: 5:37: monte_carlo.initial_position_jitter.normal: expected a sigma >= 0
scenario: tiny_scenario.yaml
monte_carlo:
  runs: 2
  initial_position_jitter: {normal: -0.5}
