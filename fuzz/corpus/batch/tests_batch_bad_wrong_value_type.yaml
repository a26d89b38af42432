# expect: 4:22: grid.gains.rbf.a: value 2 (fast): gains.rbf.a: expected a number, got 'fast'
scenario: tiny_scenario.yaml
grid:
  gains.rbf.a: [0.1, fast]
