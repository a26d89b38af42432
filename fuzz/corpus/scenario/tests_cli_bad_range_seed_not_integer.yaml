# expect: 6:7 seed: expected an integer
# Wrong type: a fractional seed.
name: bad
duration: 3.0
dt: 0.01
seed: 1.5
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
