# command: batch
# file: comma.yaml
# expect: 3:1 YAML syntax: unexpected ','
# A lone comma as the base scenario.
scenario: comma.yaml
monte_carlo: {runs: 2}
