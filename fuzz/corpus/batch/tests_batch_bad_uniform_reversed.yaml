# expect: 5:25: monte_carlo.wind_scale.uniform: expected lo <= hi
scenario: tiny_scenario.yaml
monte_carlo:
  runs: 3
  wind_scale: {uniform: [1.5, 0.5]}
