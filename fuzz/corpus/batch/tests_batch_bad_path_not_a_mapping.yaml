# expect: 4:3: grid.duration.seconds: not a key of the scenario: 'duration' is a single value
scenario: tiny_scenario.yaml
grid:
  duration.seconds: [1, 2]
