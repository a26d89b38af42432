# command: batch
# expect: 6:9 monte_carlo.runs: the batch takes 8e+10 steps
# 1e8 runs: hours of silent checking before the first run.
scenario: ../../batch/tiny_scenario.yaml
monte_carlo:
  runs: 100000000
  draws:
    gains.rbf.eta: {uniform: [0.1, 0.3]}
controllers: [rbf_bsmc, bsmc]
