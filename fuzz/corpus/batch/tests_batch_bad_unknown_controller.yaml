# expect: 3:25: controllers[1]: unknown controller 'bsmcc' (did you mean 'bsmc'?)
scenario: tiny_scenario.yaml
controllers: [rbf_bsmc, bsmcc]
grid:
  gains.rbf.a: [0.1, 0.2]
