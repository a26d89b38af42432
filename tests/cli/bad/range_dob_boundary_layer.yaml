# expect: 10:21 gains.dob.boundary_layer: expected a number > 0 or 'auto'
# A zero boundary layer for the observer baseline.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  dob:
    boundary_layer: 0
