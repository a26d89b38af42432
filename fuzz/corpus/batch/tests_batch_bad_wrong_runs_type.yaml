# expect: 4:9: monte_carlo.runs: expected an integer from 1 to 100000000, got 'many'
scenario: tiny_scenario.yaml
monte_carlo:
  runs: many
