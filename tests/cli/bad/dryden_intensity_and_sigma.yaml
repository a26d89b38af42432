# expect: 10:75 wind[0]: give either intensity (with altitude) or sigma and length_scale
# Both forms of the Dryden parameters.
name: bad
duration: 3.0
dt: 0.01
plant: {drag: [0.1, 0.1, 0.1]}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
wind:
  - {type: dryden, intensity: moderate, altitude: 10, airspeed: 5, sigma: [1, 1, 1], length_scale: [10, 10, 10]}
