# expect: 5:3: grid.gains.rbf.alpha: not a key of the scenario: unknown key 'gains.rbf.alpha'
scenario: tiny_scenario.yaml
grid:
  gains.rbf.a: [0.1, 0.2]
  gains.rbf.alpha: [1, 2]
