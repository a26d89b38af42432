# The network batch's scenario: three UAVs hovering in a row, a lossy, jittered leader link, a
# lossy neighbour link of 1 m range, coupling on a ring, UAV 2 lost at 1 s and close_ranks.
name: network_tiny
duration: 2.0
dt: 0.01
seed: 3
settle_time: 0.5
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[0, 0, 0], [0.6, 0, 0], [1.2, 0, 0]]
  initial_positions: [[0, 0.1, 2], [0.6, 0, 2], [1.2, -0.1, 2]]
  coupling: {gain: 0.5, max_correction: 0.5, graph: ring}
  on_loss: close_ranks
network:
  leader: {rate: 20, latency: 0.03, jitter: 0.02, loss: 0.2}
  neighbours: {rate: 25, latency: 0.01, jitter: 0.01, loss: 0.3, range: 1.0}
  prediction: extrapolate
faults:
  - {uav: 2, at: 1.0, type: lost}
controllers: [bsmc]
