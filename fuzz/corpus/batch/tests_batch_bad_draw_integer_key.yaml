# expect: 6:24: monte_carlo.draws.gains.rbf.neurons: the draws are real numbers
scenario: tiny_scenario.yaml
monte_carlo:
  runs: 4
  draws:
    gains.rbf.neurons: {uniform: [10, 50]}
