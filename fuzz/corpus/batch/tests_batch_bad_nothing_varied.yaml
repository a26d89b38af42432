# expect: 2:1: the batch varies nothing
scenario: tiny_scenario.yaml
seed: 4
