# expect: 4:16: grid.gains.rbf.a: expected a non-empty list
scenario: tiny_scenario.yaml
grid:
  gains.rbf.a: []
