# expect: 4:3: grid.seed: 'seed' cannot be varied
scenario: tiny_scenario.yaml
grid:
  seed: [1, 2, 3]
