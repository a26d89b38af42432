# expect: 5:16: monte_carlo.wind_scale: unknown distribution 'gauss'
scenario: tiny_scenario.yaml
monte_carlo:
  runs: 3
  wind_scale: {gauss: [1.0, 0.1]}
