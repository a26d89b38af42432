# expect: 4:9: monte_carlo.runs: expected an integer from 1 to 100000000, got 0
scenario: tiny_scenario.yaml
monte_carlo:
  runs: 0
  wind_scale: {uniform: [0.5, 1.5]}
