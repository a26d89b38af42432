# expect: 12:3 warning: wind: the vertical wind reaches 8 N
# status: 0
# Valid but questionable: an upward wind of 8 N on a 0.68 kg vehicle (weight 6.67 N).
name: warn_wind
duration: 3.0
dt: 0.01
controllers: [bsmc]
plant: {attitude_coupling: commanded}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.8]]}
wind:
  - {type: step, start: 1.0, amplitude: [0, 0, 8]}
