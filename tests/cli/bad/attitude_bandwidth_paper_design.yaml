# expect: 9:32 gains.attitude.bandwidth: only the robust inner loop has a bandwidth (set design: robust)
# A bandwidth for the paper's attitude law, which has none.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  attitude: {c2: 3, bandwidth: 20}
