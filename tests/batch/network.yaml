# The network batch: 2 leader latencies x 3 Monte Carlo draws of network_scenario.yaml, whose
# links draw from the scenario seed per link: its shards merge into the single-machine run.
name: network
scenario: network_scenario.yaml
seed: 11
controllers: [bsmc, smc]
grid:
  network.leader.latency: [0.02, 0.1]
monte_carlo:
  runs: 3
  initial_position_jitter: {uniform: 0.05}
