# expect: 6:14 settle_time: must be below duration
# settle_time at or after the end leaves no settled samples.
name: bad
duration: 3.0
dt: 0.01
settle_time: 3.0
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
