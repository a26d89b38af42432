# expect: 5:1: unknown key 'montecarlo' (did you mean 'monte_carlo'?)
scenario: tiny_scenario.yaml
grid:
  gains.rbf.a: [0.1, 0.2]
montecarlo:
  runs: 3
