# Every key of network, formation.coupling, faults and formation.on_loss, none at its default:
# the echoed scenario.yaml has each section and reloads to the same scenario.yaml.
name: network_keys
duration: 2.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
plant:
  rotors: {configuration: plus, thrust_coefficient: 8.54858e-06, torque_coefficient: 1.3677728e-07, max_speed: 838.0}
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
  coupling:
    gain: 0.5
    velocity_gain: 0.25
    max_correction: 1.5
    max_velocity_correction: 0.75
    graph: {edges: [[1, 2], [3, 2]]}
  on_loss: close_ranks
network:
  leader:
    rate: 40
    latency: 0.04
    jitter: 0.01
    burst: {p_enter: 0.01, p_leave: 0.2, loss: 0.9}
    range: 200
    origin: [1, 2, 3]
  neighbours:
    rate: 20
    latency: 0.02
    jitter: 0.005
    loss: 0.1
    range: .inf
  prediction: extrapolate
faults:
  - {uav: 2, at: 1.5, type: lost}
  - {uav: 1, at: 1.0, type: rotor, rotor: 3, efficiency: 0.6}
  - {uav: 3, at: 0.5, type: link_down}
