# What the virtual leader's radio link costs each controller, on the realistic plant
# (config/realistic/figure8_4ms_network.yaml: figure8_4ms.yaml with a leader link; a 2 m/s
# figure-8 flown by three UAVs in a 4 m/s mean wind with moderate Dryden turbulence; rigid-body
# attitude, RotorS Hummingbird rotors with lag, drag, a 15 % heavier true vehicle, noisy
# sensors 10 ms old, the saturation-aware inner loop).
# Every UAV receives the leader's state over its own link (network.leader: 50 Hz, the default
# rate; no jitter; independent losses), late by network.leader.latency and lost with probability
# network.leader.loss, and fills the gaps between messages with network.prediction (hold: the
# last message as it is; extrapolate: at constant acceleration). No neighbour link and no
# coupling: each UAV flies on what it hears of the leader alone, so the shape error
# (formation.csv) is the part of the network's cost that the UAVs do not share (each loses its
# own messages), apart from the tracking error (runs.csv).
# 5 latencies x 5 losses x 2 predictions x 4 runs = 200 runs of 3 controllers; each run has its
# own scenario seed (its own turbulence, sensor noise and link draws). Every controller at its
# defaults; nothing tuned. The step budget counts 5.4e6 steps (`--max-steps 1` prints it); 72 s
# wall time with --traces on a shared 2-core machine at a load of 15, 26 s at a load of 8.
# docs/network.md "What the network does to each controller":
#   formation_sim batch config/batch/network_latency_loss.yaml --traces --format npy
#   /usr/bin/python3 scripts/plot_network.py results/network_latency_loss --out docs/figures
name: network_latency_loss
scenario: ../realistic/figure8_4ms_network.yaml
seed: 27
controllers: [bsmc, rbf_bsmc_robust, bsmc_dob]
grid:
  network.prediction: [hold, extrapolate]
  network.leader.latency: [0, 0.1, 0.2, 0.3, 0.5]
  network.leader.loss: [0, 0.1, 0.2, 0.3, 0.5]
monte_carlo:
  runs: 4
