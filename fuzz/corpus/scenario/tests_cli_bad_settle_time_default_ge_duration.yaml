# expect: 4:11 duration: must exceed settle_time (default 2.0 s)
# A duration below the default settle_time (2 s), settle_time not given: reported at duration.
name: bad
duration: 1.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
