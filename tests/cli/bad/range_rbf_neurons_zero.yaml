# expect: 10:14 gains.rbf.neurons: expected an integer from 1 to 100000, got 0
# Out of range: no neurons.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  rbf:
    neurons: 0
