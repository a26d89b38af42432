# expect: 8:5: monte_carlo.draws.gains.rbf.a: 'gains.rbf.a' is varied twice
scenario: tiny_scenario.yaml
grid:
  gains.rbf.a: [0.1, 0.2]
monte_carlo:
  runs: 3
  draws:
    gains.rbf.a: {uniform: [0.1, 0.3]}
