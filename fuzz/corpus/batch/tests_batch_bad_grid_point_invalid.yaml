# expect: 4:3: grid point 1 (duration = 1, settle_time = 1.5): settle_time: must be below duration
scenario: tiny_scenario.yaml
grid:
  duration: [1.0, 2.0]
  settle_time: [0.5, 1.5]
