# expect: 9:5 missing required key 'wind[0].amplitude'
# A wind component without its amplitude (reported at the component).
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
wind:
  - {type: sine, angular_frequency: 1.0}
