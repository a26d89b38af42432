# expect: 8:18: monte_carlo.draws.gains.rbf.a: run 2 draws -0.1398
# The mean is valid, but with this stddev some run draws a negative learning rate.
scenario: tiny_scenario.yaml
seed: 3
monte_carlo:
  runs: 40
  draws:
    gains.rbf.a: {normal: [0.05, 0.5]}
