# expect: 5:1: YAML syntax:
scenario: tiny_scenario.yaml
grid:
  gains.rbf.a: [0.1, 0.2
