# command: batch
# file: comma.yaml
# expect: 3:1 YAML syntax: unexpected ','
# Row 1: a lone comma as the base scenario.
scenario: comma.yaml
monte_carlo: {runs: 2}
