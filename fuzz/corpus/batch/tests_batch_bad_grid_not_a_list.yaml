# expect: 4:16: grid.gains.rbf.a: expected a list of values
scenario: tiny_scenario.yaml
grid:
  gains.rbf.a: 0.1
