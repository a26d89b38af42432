# expect: 5:5 dt: expected a number, got 'fast'
# Wrong type: a string where a number is expected.
name: bad
duration: 3.0
dt: "fast"
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
